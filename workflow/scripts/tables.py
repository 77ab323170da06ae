"""Build every table and summary.md from the experiments' rows (rule tables)."""

from pathlib import Path

import pandas as pd
import yaml

from dnekit import provenance
from dnekit.study import claims, fold_sweep, summary, tables
from dnekit.study.experiments import EXPERIMENTS, METRIC_COLUMNS, QUALITY_COLUMNS
from dnekit.study.jobs import workflow_job
from dnekit.study.sheet import read_specimen_table
from dnekit.writing import write_all_atomically


def read_all(paths, columns=METRIC_COLUMNS) -> pd.DataFrame:
    """Every job's table, one after the other (an experiment that ran on no specimen: none,
    with `columns`)."""
    frames = [pd.read_csv(path) for path in paths]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=columns)


with workflow_job(snakemake, "tables") as log:
    inputs = snakemake.input
    specimens = read_specimen_table(inputs.specimens)
    # An experiment left out (run: false) adds no rows, and no empty table to the others.
    rows = [
        read_all(paths)
        for name, experiment in EXPERIMENTS.items()
        if experiment.metric_rows and (paths := getattr(inputs, name))
    ]
    metrics = tables.combine_rows([*rows, read_all(inputs.sin)], specimens)
    results = tables.study_tables(
        metrics,
        read_all(inputs.remeshing_transfers),
        read_all(inputs.affected),
        read_all(inputs.boundary_energy),
        snakemake.params.config["experiments"]["protocols"]["reference"],
        read_all(inputs.remeshing_quality_transfers, QUALITY_COLUMNS),
    )
    with open(inputs.paper_values) as stream:
        paper = yaml.safe_load(stream)
    table1 = results["table1_robustness_cv"].set_index("metric")
    tukey = results["table3_tukey"].set_index("diet_pair")
    teeth_cv = {
        experiment: cv[~cv.specimen_id.str.startswith(tables.SIN_PREFIX)]
        for experiment in claims.PAPER_PERTURBATIONS
        if (cv := results.get(f"supplementary_cv_{experiment}")) is not None
    }
    phylo_diet = pd.read_csv(inputs.phylo_diet) if hasattr(inputs, "phylo_diet") else None
    results["claims"] = claims.all_claims(
        teeth_cv,
        table1,
        results["table2_smoothing"],
        results["smoothing_series"],
        results["boundary_energy"],
        results["anova"],
        tukey,
        paper,
        phylo_diet,
    )
    ours = {
        "table1": table1,
        "table2": tables.table2_by_genus(results["table2_smoothing"], specimens),
        "table3": tukey,
    }
    beside, note = summary.published_tables(ours, paper, inputs.paper_values)
    diet = {
        name: pd.read_csv(getattr(inputs, name))
        for name in ("chosen", "accuracy", "by_metric", "predictions")
    }
    published = paper["table1"]
    contrast = fold_sweep.paper_contrast(
        results["remeshing_quality"],
        published["dne"]["remeshing_teeth"],
        published[tables.REFERENCE_LABEL]["remeshing_teeth"],
    )
    page = summary.summary_markdown(
        results,
        results["claims"],
        beside,
        note,
        specimens,
        snakemake.params.config,
        diet,
        provenance.provenance(snakemake.params.config_hash),
        pd.read_csv(inputs.excluded, dtype=str, keep_default_na=False),
        contrast,
        phylo_diet,
    )
    out = {Path(path).name: Path(path) for path in snakemake.output}
    files = [(out["summary.md"], page.encode())]
    for name, table in results.items():
        files.append((out[f"{name}.csv"], table.to_csv(index=False, float_format="%.17g").encode()))
        files.append((out[f"{name}.md"], summary.markdown(table).encode()))
    write_all_atomically(files)
    log.info("%d tables written", len(results))
