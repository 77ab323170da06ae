"""Every specimen's check and the specimens left out (rule specimen_checks)."""

from pathlib import Path

import pandas as pd

from dnekit.study.jobs import workflow_job
from dnekit.study.sheet_check import (
    SpecimenProblems,
    check_specimens,
    excluded_table,
    problems_message,
    study_checks_table,
)
from dnekit.writing import write_all_atomically

with workflow_job(snakemake, "specimen checks") as log:
    specimens = pd.DataFrame(
        {"specimen_id": snakemake.params.specimens, "path": list(snakemake.input.meshes)}
    )
    checks = check_specimens(
        specimens,
        snakemake.params.experiments.get,
        snakemake.params.repair,
        Path("resources/checks/cache.tsv"),
    )
    # The sheet's specimens were checked before the study started; a problem here is one of
    # the workflow's own sample, which no setting can leave out.
    if (checks.problems != "").any():
        raise SpecimenProblems(problems_message(checks, "the study's specimens"))
    excluded = pd.read_csv(snakemake.input.excluded, sep="\t", dtype=str, keep_default_na=False)
    repairs = {Path(path).stem: Path(path).read_text().strip() for path in snakemake.input.repairs}
    table = study_checks_table(checks, excluded, repairs)
    write_all_atomically(
        [
            (Path(snakemake.output.checks), table.to_csv(index=False).encode()),
            (
                Path(snakemake.output.excluded),
                excluded_table(excluded).to_csv(index=False).encode(),
            ),
        ]
    )
    log.info("%d specimens checked, %d left out", len(checks), len(excluded))
