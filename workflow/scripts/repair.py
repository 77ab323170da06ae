"""Repair one specimen's mesh as `dnekit prep repair` does (rule repair)."""

from pathlib import Path

from dnekit import load_mesh
from dnekit.mesh.formats import ply
from dnekit.prep.repair import repair
from dnekit.study.jobs import workflow_job
from dnekit.writing import write_all_atomically

specimen = snakemake.wildcards.specimen
with workflow_job(snakemake, f"specimen {specimen}, repair") as log:
    mesh = load_mesh(snakemake.input[0], check_winding=False)
    repaired, report = repair(mesh)
    changes = "; ".join(report.changes()) or "nothing to repair"
    log.info("%s: %s", snakemake.input[0], changes)
    write_all_atomically(
        [
            (Path(snakemake.output.mesh), ply.encode(repaired)),
            (Path(snakemake.output.report), (changes + "\n").encode()),
        ]
    )
