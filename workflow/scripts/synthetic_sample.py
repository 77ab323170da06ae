"""Write the synthetic sample (rule synthetic_sample)."""

from pathlib import Path

from dnekit.synthetic import DEFAULT_ROUGHNESS, Roughness, synthetic_sample

settings = snakemake.params.roughness  # noqa: F821
roughness = DEFAULT_ROUGHNESS if settings is None else Roughness(**settings)
synthetic_sample(Path(snakemake.output.sheet).parent, snakemake.params.seed,  # noqa: F821
                 snakemake.params.individuals, snakemake.params.faces, roughness)  # noqa: F821
