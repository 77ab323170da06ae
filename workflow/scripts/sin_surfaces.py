"""The sin-surface experiments of one construction: re-triangulated surfaces and noisy
copies of one surface (rule sin_surfaces)."""

from dnekit.study.experiments import rows_table
from dnekit.study.experiments.perturbations import sin_surfaces
from dnekit.study.jobs import workflow_job
from dnekit.writing import write_csv

construction = snakemake.wildcards.construction
with workflow_job(snakemake, f"sin-surfaces, {construction}"):
    settings = snakemake.params.settings
    rows, affected = sin_surfaces(
        construction,
        settings["points"],
        settings["surfaces"],
        settings["noisy_copies"],
        settings["amplitude"],
        snakemake.params.seed,
        settings["bandwidths"],
        snakemake.params.distance,
    )
    write_csv(snakemake.output.metrics, rows_table(rows))
    write_csv(snakemake.output.affected, affected)
