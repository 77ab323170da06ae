"""The paper's findings, each checked against the study's own tables.

Every function here takes tables the workflow writes (per-specimen coefficients of
variation, Tables 1-3, the smoothing series, the boundary faces, the ANOVA) and returns one
row per testable claim: the claim in our words, the paper's figure, ours, whether it holds
(computed from the tables: ``yes``, ``no``, or ``not applicable`` where the study lacks the
data) and the counts it rests on. `all_claims` puts them together, the claims that do not
hold first.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .experiments import EXPERIMENTS
from .tables import TEETH, split_table1_column, table1_column

CLAIM_COLUMNS = ("claim_id", "claim", "paper", "ours", "holds", "n_holding", "n_tested")
TABLE1_BANDWIDTHS = ("ariadne_0.04", "ariadne_0.06", "ariadne_0.08", "ariadne_0.1")
SEPARATED_PAIRS = ("Fo-Fr", "Fo-H", "Fr-H")
SIGNIFICANCE = 0.05
SMOOTHING_RANGE = (0.85, 1.10)
# The perturbations the paper's claims are about (a registered experiment of one's own is
# in the tables and the ranking, but the paper claims nothing of it).
PAPER_PERTURBATIONS = ("triangle_count", "remeshing", "noise")


def experiment_name(experiment: str) -> str:
    return EXPERIMENTS[experiment].label if experiment in EXPERIMENTS else experiment


def _row(claim_id, claim, paper, ours, n_holding, n_tested, all_needed=True) -> dict:
    """A claim row; it holds when every tested case holds (or any, with all_needed=False)."""
    if n_tested == 0:
        holds = "not applicable"
    elif all_needed:
        holds = "yes" if n_holding == n_tested else "no"
    else:
        holds = "yes" if n_holding > 0 else "no"
    return {
        "claim_id": claim_id,
        "claim": claim,
        "paper": paper,
        "ours": ours,
        "holds": holds,
        "n_holding": int(n_holding),
        "n_tested": int(n_tested),
    }


def _paired(
    table: pd.DataFrame, values: str, first: str, second: str, aggfunc: str = "mean"
) -> pd.DataFrame:
    """Per specimen, the `values` of two metrics side by side (rows with both only)."""
    wide = (
        table.pivot_table(index="specimen_id", columns="metric", values=values, aggfunc=aggfunc)
        if len(table)
        else pd.DataFrame()
    )
    if not {first, second} <= set(wide.columns):
        return pd.DataFrame(columns=[first, second], dtype=float)
    return wide[[first, second]].dropna()


def _published(published: dict | None, table: str, row: str, column: str):
    value = ((published or {}).get(table) or {}).get(row, {}).get(column)
    return None if value is None else float(value)


def per_tooth_cv(cv: pd.DataFrame, experiment: str, label: str) -> dict:
    """For every tooth, ariaDNE at `label` varies less than DNE under `experiment`.

    `cv` is a supplementary CV table (specimen_id, metric, cv) of the teeth.
    """
    name = experiment_name(experiment)
    tested = _paired(cv, "cv", label, "dne")
    below = int((tested[label] < tested["dne"]).sum())
    failing = tested.index[tested[label] >= tested["dne"]].tolist()
    ours = f"{below} of {len(tested)} teeth" + (
        f" (not: {', '.join(map(str, failing[:5]))}{' ...' if len(failing) > 5 else ''})"
        if failing
        else ""
    )
    if not len(tested):
        ours = "not computed at this bandwidth"
    return _row(
        f"per_tooth_cv_{experiment}_{label}",
        f"Under {name}, every tooth's CV of {label} is below its CV of DNE",
        "every tooth (70 of 70)",
        ours,
        below,
        len(tested),
    )


def mean_cv(
    table1: pd.DataFrame,
    experiment: str,
    label: str,
    published: dict | None = None,
    column_suffix: str = TEETH,
) -> dict:
    """Table 1: the mean CV of ariaDNE at `label` is below DNE's under `experiment`.

    `table1` is indexed by metric with columns like ``remeshing_teeth``.
    """
    column = table1_column(experiment, column_suffix)
    name = experiment_name(experiment)
    subject = TEETH if column_suffix == TEETH else column_suffix.replace("_", " ")
    claim = f"Mean CV of {label} is below DNE's under {name} ({subject}, Table 1)"
    paper_aria = _published(published, "table1", label, column)
    paper_dne = _published(published, "table1", "dne", column)
    paper = (
        f"{paper_aria:g} < {paper_dne:g}"
        if None not in (paper_aria, paper_dne)
        else "shown in a figure, no number"
        if column_suffix != "teeth"
        else "-"
    )
    if column not in table1.columns or label not in table1.index or "dne" not in table1.index:
        return _row(f"mean_cv_{column}_{label}", claim, paper, "not computed", 0, 0)
    aria, dne = table1.loc[label, column], table1.loc["dne", column]
    if np.isnan(aria) or np.isnan(dne):
        return _row(f"mean_cv_{column}_{label}", claim, paper, "not computed", 0, 0)
    comparison = "<" if aria < dne else ">="
    return _row(
        f"mean_cv_{column}_{label}",
        claim,
        paper,
        f"{aria:.4g} {comparison} {dne:.4g}",
        int(aria < dne),
        1,
    )


def largest_percent_change(cv: pd.DataFrame, label: str = "ariadne_0.1") -> dict:
    """Under triangle count, ariaDNE's largest percent change over the teeth is below DNE's.

    `cv` is the triangle-count supplementary table (specimen_id, metric,
    max_percent_change).
    """
    claim = f"Largest percent change under triangle count: {label} below DNE"
    paper = "3.42 % < 384 % (7 teeth, eps 0.10)"
    largest = cv.groupby("metric").max_percent_change.max()
    if label not in largest.index or "dne" not in largest.index:
        return _row("largest_percent_change", claim, paper, f"{label} not computed", 0, 0)
    aria, dne = largest[label], largest["dne"]
    return _row(
        "largest_percent_change",
        claim,
        paper,
        f"{aria:.3g} % {'<' if aria < dne else '>='} {dne:.3g} % "
        f"({cv.specimen_id.nunique()} teeth)",
        int(aria < dne),
        1,
    )


def smoothing_ratios(table2: pd.DataFrame, label: str = "ariadne_0.08") -> dict:
    """After every smoothing protocol, ariaDNE stays within 0.85-1.10 of its raw value.

    `table2` has one row per specimen and metric, with ``*_over_raw`` columns.
    """
    low, high = SMOOTHING_RANGE
    rows = table2[table2.metric == label]
    ratios = rows[[c for c in rows.columns if c.endswith("_over_raw")]].to_numpy().ravel()
    ratios = ratios[~np.isnan(ratios)]
    inside = int(((ratios >= low) & (ratios <= high)).sum())
    ours = (
        f"{inside} of {len(ratios)} protocol x genus cells in [{low}, {high}]; "
        f"range {ratios.min():.3g}-{ratios.max():.3g}"
        if len(ratios)
        else "no smoothing"
    )
    return _row(
        "smoothing_ratio_range",
        f"After each smoothing protocol, {label} stays within {low}-{high} of raw for every genus",
        "0.90-1.06 (21 of 21 cells)",
        ours,
        inside,
        len(ratios),
    )


def smoothing_cov(table2: pd.DataFrame, label: str = "ariadne_0.08") -> dict:
    """Per genus, the COV of ariaDNE over the smoothed surfaces is below DNE's."""
    tested = _paired(table2, "cov_smoothed", label, "dne")
    below = int((tested[label] < tested["dne"]).sum())
    return _row(
        "smoothing_cov",
        f"Per genus, the COV of {label} over the smoothed surfaces is below DNE's",
        "7 of 7 genera",
        f"{below} of {len(tested)} genera",
        below,
        len(tested),
    )


def smoothing_series_range(series: pd.DataFrame, label: str = "ariadne_0.08") -> dict:
    """Over the Avizo series, ariaDNE / raw spans a smaller range than DNE / raw.

    `series` has columns metric, iterations, over_raw.
    """
    spans = series.groupby("metric").over_raw.agg(lambda values: values.max() - values.min())
    claim = f"Over the Avizo-smoothing series, {label} / raw spans less than DNE / raw"
    paper = "ariaDNE about +2 % at 100 iterations, DNE down to 46 % (Ateles, figure)"
    if label not in spans.index or "dne" not in spans.index:
        return _row("smoothing_series_range", claim, paper, "no series", 0, 0)
    return _row(
        "smoothing_series_range",
        claim,
        paper,
        f"span {spans[label]:.3g} vs {spans['dne']:.3g} "
        f"({series.iterations.max()} iterations at most)",
        int(spans[label] < spans["dne"]),
        1,
    )


def boundary_faces(boundary: pd.DataFrame) -> dict:
    """For each specimen, the largest boundary-face energy (relative to the mean face) is
    larger for DNE than for ariaDNE.

    `boundary` has columns specimen_id, metric, relative_energy.
    """
    tested = _paired(boundary, "relative_energy", "ariadne", "dne", aggfunc="max")
    above = int((tested["dne"] > tested["ariadne"]).sum())
    detail = "; ".join(
        f"{s}: DNE {r.dne:.3g} vs ariaDNE {r.ariadne:.3g}" for s, r in tested.iterrows()
    )
    return _row(
        "boundary_faces",
        "The largest boundary-face energy (over the mean face's) is "
        "larger for DNE than for ariaDNE",
        "DNE has a few large ones, ariaDNE's are among the smallest (2 teeth, figure)",
        f"{above} of {len(tested)} specimens ({detail})",
        above,
        len(tested),
    )


# The paper's diet claims are about its metrics (ariaDNE, DNE, RFI; OPCR as the study has
# always tabulated it beside them): the metrics added since are ranked in robustness.csv
# and tested by ANOVA and Tukey in the tables, but do not enter the paper's claims.
CLAIMED_METRICS = ("dne", "rfi", "opcr")


def _claimed(labels) -> list[str]:
    return [label for label in labels if label.startswith("ariadne_") or label in CLAIMED_METRICS]


def anova_significant(anova: pd.DataFrame) -> dict:
    """One-way ANOVA on diet rejects equal means (p < 0.05) for every metric."""
    anova = anova[anova.metric.isin(_claimed(anova.metric))]
    significant = int((anova.p < SIGNIFICANCE).sum())
    failing = anova.metric[anova.p >= SIGNIFICANCE].tolist()
    return _row(
        "anova_all_metrics",
        "One-way ANOVA on diet gives p < 0.05 for every metric",
        "p < 0.05 for RFI, DNE and ariaDNE at every eps",
        f"{significant} of {len(anova)} metrics"
        + (f" (not: {', '.join(failing)})" if failing else ""),
        significant,
        len(anova),
    )


# The phylogenetic tests of the diet claim, by the column of results/phylo_diet.csv.
PHYLO_TESTS = {"pgls_bm_p": "Brownian motion", "pgls_lambda_p": "Pagel's lambda"}


def anova_survives_phylogeny(anova: pd.DataFrame, phylo_diet: pd.DataFrame) -> list[dict]:
    """For each PGLS of results/phylo_diet.csv: of the metrics whose one-way ANOVA on diet
    gives p < 0.05 (the paper's claim), those whose diet effect stays p < 0.05 over genus
    means with the tree."""
    significant = anova.metric[(anova.p < SIGNIFICANCE) & anova.metric.isin(_claimed(anova.metric))]
    rows = []
    for column, model in PHYLO_TESTS.items():
        tested = phylo_diet[phylo_diet.trait.isin(significant)]
        kept = tested.trait[tested[column] < SIGNIFICANCE].tolist()
        lost = tested.trait[~(tested[column] < SIGNIFICANCE)].tolist()
        rows.append(
            _row(
                f"anova_survives_phylogeny_{column.removesuffix('_p')}",
                f"Each diet effect the ANOVA finds survives the phylogeny (PGLS of genus means "
                f"under {model}, p < 0.05)",
                "not tested (the paper's ANOVA treats specimens as independent)",
                f"{len(kept)} of {len(tested)} metrics"
                + (f" (lost: {', '.join(lost)})" if lost else ""),
                len(kept),
                len(tested),
            )
        )
    return rows


def tukey_separation(tukey: pd.DataFrame, published: dict | None = None) -> dict:
    """At eps >= 0.08, ariaDNE separates Fo-Fr, Fo-H and Fr-H (Tukey p < 0.05).

    `tukey` is indexed by diet pair with one column per metric.
    """
    labels = [
        c
        for c in tukey.columns
        if c.startswith("ariadne_") and float(c.removeprefix("ariadne_")) >= 0.08 - 1e-9
    ]
    pairs = [p for p in SEPARATED_PAIRS if p in tukey.index]
    cells = [(pair, label, tukey.loc[pair, label]) for pair in pairs for label in labels]
    separated = sum(p < SIGNIFICANCE for _, _, p in cells)
    paper = [
        _published(published, "table3", pair, label)
        for pair in SEPARATED_PAIRS
        for label in ("ariadne_0.08", "ariadne_0.1", "ariadne_0.12")
    ]
    paper_text = (
        "p <= " + f"{max(paper):.4f}" if None not in paper else "p < 0.05"
    ) + " for all 9 cells"
    missing = [p for p in SEPARATED_PAIRS if p not in tukey.index]
    tested = 0 if missing or not labels else len(cells)
    ours = (
        f"{separated} of {len(cells)} pair x eps cells with p < 0.05; largest p "
        f"{max(p for _, _, p in cells):.3g}"
        if cells
        else "no ariaDNE at eps >= 0.08"
    )
    if missing:
        ours += f" (pairs absent from this sample: {', '.join(missing)})"
    return _row(
        "tukey_separation",
        "At eps >= 0.08, ariaDNE separates folivores, frugivores "
        "and hard-object feeders (Fo-Fr, Fo-H, Fr-H; Tukey p < 0.05)",
        paper_text,
        ours,
        separated,
        tested,
    )


def no_metric_separates_fo_i(tukey: pd.DataFrame) -> dict:
    """No metric separates folivores from insectivores (every Fo-I p >= 0.05)."""
    claim = "No metric separates folivores from insectivores (Fo-I, Tukey p >= 0.05)"
    paper = "Fo-I p from 0.24 (RFI) to 0.90"
    if "Fo-I" not in tukey.index:
        return _row("fo_i_not_separated", claim, paper, "no Fo-I pair in this sample", 0, 0)
    values = tukey.loc["Fo-I", _claimed(tukey.columns)].dropna()
    kept = int((values >= SIGNIFICANCE).sum())
    separating = values.index[values < SIGNIFICANCE].tolist()
    return _row(
        "fo_i_not_separated",
        claim,
        paper,
        f"{kept} of {len(values)} metrics with p >= 0.05"
        + (f" (separated by: {', '.join(separating)})" if separating else ""),
        kept,
        len(values),
    )


def all_claims(
    cv_tables: dict[str, pd.DataFrame],
    table1: pd.DataFrame,
    table2: pd.DataFrame,
    series: pd.DataFrame,
    boundary: pd.DataFrame,
    anova: pd.DataFrame,
    tukey: pd.DataFrame,
    published: dict | None = None,
    phylo_diet: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Every claim, those that do not hold first (then those that hold, then those not
    applicable), in a stable order within each group.

    `cv_tables` maps experiment -> supplementary CV table of the teeth; `phylo_diet`
    (results/phylo_diet.csv, where the study has a tree) adds whether the diet effects
    survive the phylogeny.
    """
    rows = []
    for experiment in PAPER_PERTURBATIONS:
        cv = cv_tables.get(experiment, pd.DataFrame(columns=["specimen_id", "metric", "cv"]))
        for label in TABLE1_BANDWIDTHS:
            rows.append(per_tooth_cv(cv, experiment, label))
            rows.append(mean_cv(table1, experiment, label, published))
    if "triangle_count" in cv_tables:
        rows.append(largest_percent_change(cv_tables["triangle_count"]))
    rows += [
        smoothing_ratios(table2),
        smoothing_cov(table2),
        smoothing_series_range(series),
        boundary_faces(boundary),
        anova_significant(anova),
        tukey_separation(tukey, published),
        no_metric_separates_fo_i(tukey),
    ]
    if phylo_diet is not None:
        rows += anova_survives_phylogeny(anova, phylo_diet)
    groups = sorted({split_table1_column(c)[1] for c in table1.columns} - {TEETH})
    for suffix in groups:
        for experiment in ("remeshing", "noise"):
            if table1_column(experiment, suffix) in table1.columns:
                rows.append(mean_cv(table1, experiment, "ariadne_0.08", published, suffix))
    table = pd.DataFrame(rows, columns=CLAIM_COLUMNS)
    order = table.holds.map({"no": 0, "yes": 1, "not applicable": 2})
    return table.iloc[np.argsort(order.to_numpy(), kind="stable")].reset_index(drop=True)
