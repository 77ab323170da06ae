"""The study's tables, built from the experiments' rows (`dnekit.study.experiments`).

Every function here is a pure function of tables: results/metrics.csv's long rows in,
the paper's Tables 1-3, the supplementary tables and the robustness ranking out. The lists
of experiments and metrics come from the registries, so a registered experiment with
``cv=True`` gets its Table 1 column and its place in the ranking here.

Table 1's columns are named ``{experiment}_{group}`` (`table1_column`): the experiment's
registered name, then ``teeth`` (every specimen that is not a sin-surface) or the
sin-surface construction (``sin_surface``, ``sin_surface_trimmed``). `split_table1_column`
reads such a name back.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..metrics.registry import label_order
from ..presets import PAPER_BANDWIDTH
from .experiments import cv_experiments
from .frames import (  # noqa: F401  (also where callers have always found them)
    DIET_ABBREVIATIONS,
    SIN_PREFIX,
    TEETH,
    anova_and_tukey,
    coefficients_of_variation,
    labelled,
    metric_label,
    one_way_anova,
    split_table1_column,
    table1_column,
)


def table1(metrics: pd.DataFrame) -> pd.DataFrame:
    """Mean coefficient of variation by metric and perturbation (the paper's Table 1):
    teeth for triangle count, re-meshing and noise, and each sin-surface construction
    apart (``sin_surface`` for the paper's literal one, ``sin_surface_trimmed``...)."""
    columns = {}
    is_sin = metrics.specimen_id.str.startswith(SIN_PREFIX)
    groups = [(TEETH, metrics[~is_sin])] + [
        (specimen.removeprefix("synthetic_"), metrics[metrics.specimen_id == specimen])
        for specimen in sorted(metrics.specimen_id[is_sin].unique())
    ]
    for experiment in cv_experiments():
        for label, subset in groups:
            cv = coefficients_of_variation(subset, experiment)
            if len(cv):
                columns[table1_column(experiment, label)] = cv.groupby("metric").cv.mean()
    table = pd.DataFrame(columns)
    table = table.loc[label_order(table.index)]
    table.index.name = "metric"
    return table


def smoothing_series_table(metrics: pd.DataFrame) -> pd.DataFrame:
    """Value and value / raw for each smoothing iteration count."""
    rows = labelled(metrics, "smoothing_series")
    rows["iterations"] = rows.variant.astype(int)
    raw = rows[rows.iterations == 0].set_index("metric_label").value
    rows["over_raw"] = rows.value / raw.loc[rows.metric_label].to_numpy()
    return (
        rows[["specimen_id", "metric_label", "iterations", "value", "over_raw"]]
        .sort_values(["metric_label", "iterations"], kind="mergesort")
        .rename(columns={"metric_label": "metric"})
    )


def table2(metrics: pd.DataFrame) -> pd.DataFrame:
    """Each smoothed value divided by the raw value, and the COV over the smoothed surfaces
    (the paper's Table 2), per specimen and metric."""
    rows = labelled(metrics, "smoothing")
    out = []
    for (specimen, label), group in rows.groupby(["specimen_id", "metric_label"], sort=True):
        values = dict(zip(group.variant, group.value, strict=True))
        raw = values.pop("raw")
        smoothed = np.array(list(values.values()))
        out.append(
            {
                "specimen_id": specimen,
                "metric": label,
                "raw": raw,
                **{f"{name}_over_raw": value / raw for name, value in values.items()},
                "cov_smoothed": smoothed.std(ddof=1) / smoothed.mean(),
            }
        )
    table = pd.DataFrame(out)
    if len(table):
        order = {label: rank for rank, label in enumerate(label_order(table.metric))}
        table = table.sort_values(
            ["specimen_id", "metric"],
            key=lambda column: column.map(order) if column.name == "metric" else column,
            kind="mergesort",
        )
    return table.reset_index(drop=True)


# ariaDNE's label that the robustness ratios are taken to (the paper's bandwidth).
REFERENCE_LABEL = f"ariadne_{PAPER_BANDWIDTH:g}"


def robustness(table1: pd.DataFrame, table2: pd.DataFrame, series: pd.DataFrame) -> pd.DataFrame:
    """Every metric ranked by its mean coefficient of variation under each perturbation of
    the teeth (most robust first): Table 1's (every ``cv`` experiment of the registry), Table
    2's COV over the smoothing protocols, and the CV over the smoothing series' iteration
    counts; with the ratio to ariaDNE's (`REFERENCE_LABEL`) under the same perturbation.

    A CV compares a metric's spread with its mean, so a metric measured from an arbitrary
    zero (inclination, elevation) or with a mean near 0 (ARC of a flat crown) is not
    comparable with the others by it alone; ranks are by the CV's magnitude.
    """
    columns = {
        p: table1[table1_column(p, TEETH)]
        for p in cv_experiments()
        if table1_column(p, TEETH) in table1.columns
    }
    if len(table2):
        columns["smoothing"] = table2.groupby("metric").cov_smoothed.mean()
    if len(series):
        spread = series.groupby("metric").value.agg(lambda v: v.std(ddof=1) / v.mean())
        columns["smoothing_series"] = spread
    rows = []
    for perturbation, cv in columns.items():
        cv = cv.dropna()
        reference = cv.get(REFERENCE_LABEL, np.nan)
        ranked = cv.abs().sort_values(kind="mergesort").index
        for rank, label in enumerate(ranked, start=1):
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.float64(cv[label]) / reference
            rows.append(
                {
                    "perturbation": perturbation,
                    "rank": rank,
                    "metric": label,
                    "mean_cv": float(cv[label]),
                    "over_ariadne": float(ratio),
                }
            )
    return pd.DataFrame(rows, columns=["perturbation", "rank", "metric", "mean_cv", "over_ariadne"])


def robustness_wide(ranking: pd.DataFrame) -> pd.DataFrame:
    """The ranking as one row per metric (in the tables' order of metrics), each
    perturbation's mean CV, rank and ratio to ariaDNE side by side, and the mean rank (NaN
    for a metric missing from some perturbation, such as an ariaDNE bandwidth only some
    experiments compute: its ranks are not comparable)."""
    wide = pd.DataFrame(index=pd.Index(label_order(ranking.metric), name="metric"))
    for perturbation, group in ranking.groupby("perturbation", sort=False):
        group = group.set_index("metric")
        wide[f"{perturbation}_cv"] = group.mean_cv
        wide[f"{perturbation}_rank"] = group["rank"]
        wide[f"{perturbation}_over_ariadne"] = group.over_ariadne
    ranks = wide[[c for c in wide.columns if c.endswith("_rank")]]
    wide.insert(0, "mean_rank", ranks.mean(axis=1, skipna=False))
    return wide.reset_index()


def beside_published(ours: pd.DataFrame, published: dict) -> pd.DataFrame:
    """Our table with the published value beside each cell.

    `ours` is indexed by row name; `published` maps row name -> column name -> value, with
    None where the paper gives no value or it has not been transcribed. Each of our columns
    c becomes the pair c, c_paper (NaN where nothing is published); rows and columns the
    paper does not have are kept, so nothing of ours is hidden.
    """
    out = pd.DataFrame(index=ours.index)
    for column in ours.columns:
        out[column] = ours[column]
        out[f"{column}_paper"] = [
            np.nan if (value := published.get(row, {}).get(column)) is None else float(value)
            for row in ours.index
        ]
    return out


def table2_by_genus(table: pd.DataFrame, specimens: pd.DataFrame) -> pd.DataFrame:
    """Table 2 indexed 'Genus metric' (as the paper's Table 2 lists one specimen per genus).

    A synthetic genus stands beside the real genus it mirrors: 'synthetic_alouatta' is
    compared with the paper's Alouatta.
    """
    genus = specimens.set_index("specimen_id").genus
    names = [genus.get(s, s).removeprefix("synthetic_").capitalize() for s in table.specimen_id]
    out = table.drop(columns=["specimen_id", "metric"])
    out.index = pd.Index(
        [f"{name} {metric}" for name, metric in zip(names, table.metric, strict=True)],
        name="genus_metric",
    )
    return out


def unmatched_published(ours: pd.DataFrame, published: dict) -> list[str]:
    """'row / column' of each published number with no cell of ours to stand beside (a
    misspelt name, or a row or column this configuration does not compute)."""
    return [
        f"{row} / {column}"
        for row, columns in published.items()
        for column, value in columns.items()
        if value is not None and (row not in ours.index or column not in ours.columns)
    ]


def count_published(published: dict) -> tuple[int, int]:
    """(cells with a number, all cells) of a nested mapping of published values."""
    leaves = [value for row in published.values() for value in row.values()]
    return sum(value is not None for value in leaves), len(leaves)


def combine_rows(frames: list[pd.DataFrame], specimens: pd.DataFrame) -> pd.DataFrame:
    """results/metrics.csv: every experiment's rows with each specimen's genus, diet and
    source (the sin-surfaces are ``synthetic``), in one stable order."""
    metrics = pd.concat(frames, ignore_index=True)
    info = specimens[["specimen_id", "genus", "diet", "source"]]
    metrics = metrics.merge(info, on="specimen_id", how="left")
    metrics.loc[metrics.specimen_id.str.startswith(SIN_PREFIX), "source"] = "synthetic"
    return metrics.sort_values(
        ["specimen_id", "experiment", "variant", "replicate", "metric", "bandwidth"],
        kind="mergesort",
    ).reset_index(drop=True)


def supplementary_cv_tables(metrics: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """{supplementary_cv_NAME: per-specimen CVs} for every ``cv`` experiment."""
    return {
        f"supplementary_cv_{experiment}": coefficients_of_variation(metrics, experiment)
        for experiment in cv_experiments()
    }


def study_tables(
    metrics: pd.DataFrame,
    transfers: pd.DataFrame,
    affected: pd.DataFrame,
    boundary: pd.DataFrame,
    reference_protocol: str = "shan2019",
    quality_transfers: pd.DataFrame | None = None,
) -> dict[str, pd.DataFrame]:
    """Every table of results/ that is computed from the rows alone, by its file name
    (the protocols experiment's compared with `reference_protocol`; the re-meshing quality
    experiment's with its transfers, `quality_transfers`)."""
    from . import agreement, fold_sweep

    tables = {"metrics": metrics, **supplementary_cv_tables(metrics)}
    tables["remeshing_transfers"] = transfers
    tables["sin_surface_affected_vertices"] = affected
    table1_ = table1(metrics)
    tables["table1_robustness_cv"] = table1_.reset_index()
    tables["table2_smoothing"] = table2_ = table2(metrics)
    tables["smoothing_series"] = series = smoothing_series_table(metrics)
    tables["robustness"] = robustness(table1_, table2_, series)
    tables["boundary_energy"] = boundary
    diet_rows = labelled(metrics, "diet")
    anova, tukey = anova_and_tukey(diet_rows[diet_rows.diet != "unknown"])
    tables["anova"] = anova
    tables["table3_tukey"] = tukey.reset_index()
    tables["protocol_agreement"] = agreement.protocol_agreement(metrics, reference_protocol)
    tables["protocol_diet"] = agreement.protocol_diet(metrics, reference_protocol)
    tables["protocol_cv"] = agreement.protocol_cv(metrics, reference_protocol)
    if quality_transfers is None:
        quality_transfers = pd.DataFrame(columns=["specimen_id", "map", "fold_level"])
    tables["remeshing_quality"] = fold_sweep.quality_table(metrics, quality_transfers)
    tables["remeshing_quality_transfers"] = quality_transfers
    return tables
