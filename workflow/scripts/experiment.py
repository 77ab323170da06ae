"""Run one registered experiment on one specimen and write its tables (one rule per
experiment of `dnekit.study.experiments.EXPERIMENTS`; an unknown rule is an error)."""

from pathlib import Path

from dnekit import load_mesh
from dnekit.study.experiments import Context, lookup
from dnekit.study.jobs import workflow_job
from dnekit.writing import write_csv

specimen = snakemake.wildcards.specimen
with workflow_job(snakemake, f"specimen {specimen}, {snakemake.rule}") as log:
    experiment = lookup(snakemake.rule)
    mesh = load_mesh(snakemake.input.mesh)
    if experiment.donor_maps:
        from dnekit.prep.correspondence import read_donor_map as load_donor
    else:
        load_donor = load_mesh
    donors = {
        donor: load_donor(path)
        for donor, path in zip(snakemake.params.donor_ids, snakemake.input.donors, strict=True)
    }
    context = Context(
        distance=snakemake.params.distance,
        orient=snakemake.params.orient,
        seed=snakemake.params.seed,
        bandwidths=tuple(snakemake.params.bandwidths),
        donors=donors,
    )
    tables = experiment.run(mesh, specimen, snakemake.params.settings, context)
    # Each table whole or absent: a job killed while writing (scancel, out of memory)
    # leaves none.
    for name in experiment.outputs:
        write_csv(Path(getattr(snakemake.output, name)), tables[name])
        log.info("%s: %d rows", getattr(snakemake.output, name), len(tables[name]))
