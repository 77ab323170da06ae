"""The sin-surface experiments of one construction: re-triangulated surfaces and noisy
copies of one surface (rule sin_surfaces)."""

import pandas as pd

from dnekit import study

settings = snakemake.params.settings  # noqa: F821
rows, affected = study.sin_surfaces(
    snakemake.wildcards.construction, settings["points"], settings["surfaces"],  # noqa: F821
    settings["noisy_copies"], settings["amplitude"], snakemake.params.seed,  # noqa: F821
    settings["bandwidths"], snakemake.params.distance)  # noqa: F821
pd.DataFrame(rows, columns=study.METRIC_COLUMNS).to_csv(
    snakemake.output.metrics, index=False, float_format="%.17g")  # noqa: F821
affected.to_csv(snakemake.output.affected, index=False, float_format="%.17g")  # noqa: F821
