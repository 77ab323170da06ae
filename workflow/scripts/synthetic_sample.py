"""Write the synthetic sample (rule synthetic_sample)."""

from pathlib import Path

from dnekit.study.jobs import workflow_job
from dnekit.study.synthetic import DEFAULT_ROUGHNESS, Roughness, synthetic_sample

with workflow_job(snakemake, "synthetic sample"):
    settings = snakemake.params.roughness
    roughness = DEFAULT_ROUGHNESS if settings is None else Roughness(**settings)
    synthetic_sample(
        Path(snakemake.output.sheet).parent,
        snakemake.params.seed,
        snakemake.params.individuals,
        snakemake.params.faces,
        roughness,
    )
