"""How much the metrics move between preparation protocols, and whether the diet comparisons
survive a change of protocol (the protocols experiment, `dnekit.study.experiments`).

Pure functions of results/metrics.csv's long rows: the ``protocols`` experiment holds one
variant per registered protocol (`dnekit.prep.protocols`) for every specimen. Each protocol is
compared with a reference (the paper's, ``shan2019``, unless configured otherwise), and all
of them together (protocol ``all``).

The intraclass correlations are McGraw & Wong's (1996) single-measure forms of the two-way
model, specimens as targets and protocols as raters: ``icc_consistency`` (their ICC(C,1),
Shrout & Fleiss's ICC(3,1)) asks whether the specimens keep their order and spacing when a
protocol shifts every value alike; ``icc_agreement`` (ICC(A,1), Shrout & Fleiss's ICC(2,1))
also counts that shift, so it asks whether values from two protocols can be mixed.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import ParameterError
from ..metrics.registry import label_order
from .frames import anova_and_tukey, labelled

EXPERIMENT = "protocols"
ALL = "all"
# A p-value below this is a difference (ANOVA and Tukey), as in the claims table.
SIGNIFICANCE = 0.05

AGREEMENT_COLUMNS = (
    "metric",
    "protocol",
    "compared_with",
    "n_specimens",
    "cv",
    "max_cv",
    "mean_ratio",
    "icc_agreement",
    "icc_consistency",
    "spearman",
)
CV_COLUMNS = (
    "specimen_id",
    "metric",
    "n_protocols",
    "mean",
    "cv",
    "max_percent_change_from_reference",
)
DIET_COLUMNS = (
    "metric",
    "protocol",
    "compared_with",
    "n_specimens",
    "F",
    "p",
    "anova_significant",
    "tukey_pairs_differ",
    "conclusion_changes",
    "change",
)


def intraclass_correlation(values) -> tuple[float, float]:
    """(agreement, consistency): ICC(A,1) and ICC(C,1) of a targets x raters table.

    From the mean squares of the two-way layout without replication: rows (targets) MSR,
    columns (raters) MSC and residual MSE, with n targets and k raters,
    ICC(C,1) = (MSR - MSE) / (MSR + (k-1) MSE) and
    ICC(A,1) = (MSR - MSE) / (MSR + (k-1) MSE + k (MSC - MSE) / n).
    Sums are NumPy's, in a fixed order (no BLAS products), so the bits do not depend on
    the processor.

    Examples
    --------
    Shrout & Fleiss's (1979) six targets and four judges (their ICC(2,1) 0.29, ICC(3,1) 0.71):

    >>> table = [[9, 2, 5, 8], [6, 1, 3, 2], [8, 4, 6, 8], [7, 1, 2, 6], [10, 5, 6, 9],
    ...          [6, 2, 4, 7]]
    >>> [round(value, 2) for value in intraclass_correlation(table)]
    [0.29, 0.71]
    """
    table = np.asarray(values, dtype=np.float64)
    if table.ndim != 2 or table.shape[0] < 2 or table.shape[1] < 2:
        raise ParameterError(
            f"an intraclass correlation needs at least two targets and two raters; "
            f"got a table of shape {table.shape}"
        )
    if not np.isfinite(table).all():
        raise ParameterError("an intraclass correlation needs finite values")
    n, k = table.shape
    grand = table.sum() / table.size
    row_means = table.sum(axis=1) / k
    column_means = table.sum(axis=0) / n
    ms_rows = k * np.square(row_means - grand).sum() / (n - 1)
    ms_columns = n * np.square(column_means - grand).sum() / (k - 1)
    residual = table - row_means[:, None] - column_means[None, :] + grand
    ms_error = np.square(residual).sum() / ((n - 1) * (k - 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        consistency = (ms_rows - ms_error) / (ms_rows + (k - 1) * ms_error)
        agreement = (ms_rows - ms_error) / (
            ms_rows + (k - 1) * ms_error + k * (ms_columns - ms_error) / n
        )
    return float(agreement), float(consistency)


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    from scipy.stats import rankdata

    ranks_a, ranks_b = rankdata(a), rankdata(b)
    da, db = ranks_a - ranks_a.mean(), ranks_b - ranks_b.mean()
    denominator = np.sqrt(np.square(da).sum() * np.square(db).sum())
    return float((da * db).sum() / denominator) if denominator > 0 else float("nan")


def protocol_values(metrics: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """{metric label: specimens x protocols table of values} of the protocols experiment,
    specimens and protocols sorted by name; a specimen missing a protocol is left out."""
    rows = labelled(metrics, EXPERIMENT)
    tables = {}
    for label in label_order(rows.metric_label.unique()):
        wide = rows[rows.metric_label == label].pivot(
            index="specimen_id", columns="variant", values="value"
        )
        tables[label] = wide.sort_index().sort_index(axis=1).dropna()
    return tables


def _check_reference(protocols, reference: str) -> None:
    if reference not in protocols:
        raise ParameterError(
            f"the reference protocol {reference!r} is not among the protocols measured "
            f"({', '.join(protocols)})"
        )


def _cvs(wide: np.ndarray) -> np.ndarray:
    means = wide.sum(axis=1) / wide.shape[1]
    return wide.std(axis=1, ddof=1) / means


def protocol_agreement(metrics: pd.DataFrame, reference: str) -> pd.DataFrame:
    """results/protocol_agreement.csv: a row per metric and protocol.

    For a protocol P: the specimens' CV of the pair (reference, P) averaged (``cv``) and
    its largest (``max_cv``), the mean of P / reference over specimens, the two intraclass
    correlations of the pair (`intraclass_correlation`) and Spearman's rank correlation.
    For ``all``: the between-protocol CV of every protocol together per specimen, averaged
    and largest, and the intraclass correlations with every protocol a rater.
    """
    out = []
    for label, wide in protocol_values(metrics).items():
        _check_reference(wide.columns, reference)
        base = wide[reference].to_numpy()
        comparisons = [(ALL, wide.to_numpy())] + [
            (name, np.column_stack([base, wide[name].to_numpy()]))
            for name in wide.columns
            if name != reference
        ]
        for name, table in comparisons:
            enough = table.shape[0] >= 2
            agreement, consistency = intraclass_correlation(table) if enough else (np.nan,) * 2
            cvs = _cvs(table)
            pair = name != ALL
            out.append(
                {
                    "metric": label,
                    "protocol": name,
                    "compared_with": reference if pair else ALL,
                    "n_specimens": table.shape[0],
                    "cv": cvs.mean(),
                    "max_cv": np.abs(cvs).max(),
                    "mean_ratio": (table[:, 1] / table[:, 0]).mean() if pair else np.nan,
                    "icc_agreement": agreement,
                    "icc_consistency": consistency,
                    "spearman": _spearman(table[:, 0], table[:, 1]) if pair and enough else np.nan,
                }
            )
    return pd.DataFrame(out, columns=AGREEMENT_COLUMNS)


def protocol_cv(metrics: pd.DataFrame, reference: str) -> pd.DataFrame:
    """results/protocol_cv.csv: per specimen and metric, the between-protocol CV (sample sd
    over the protocols / their mean) and the largest percent change from the reference."""
    out = []
    for label, wide in protocol_values(metrics).items():
        _check_reference(wide.columns, reference)
        values = wide.to_numpy()
        base = wide[reference].to_numpy()
        changes = 100 * np.abs(values / base[:, None] - 1).max(axis=1)
        for specimen, row, cv, change in zip(
            wide.index, values, _cvs(values), changes, strict=True
        ):
            out.append(
                {
                    "specimen_id": specimen,
                    "metric": label,
                    "n_protocols": len(row),
                    "mean": row.sum() / len(row),
                    "cv": cv,
                    "max_percent_change_from_reference": change,
                }
            )
    return pd.DataFrame(out, columns=CV_COLUMNS)


def _differing_pairs(tukey: pd.DataFrame, label: str) -> tuple[str, ...]:
    column = tukey[label]
    return tuple(pair for pair, p in column.items() if p < SIGNIFICANCE)


def _change(reference: dict, this: dict) -> str:
    """What differs in the diet conclusion from the reference's, in words ('' if nothing)."""
    parts = []
    if reference["anova_significant"] != this["anova_significant"]:
        parts.append("ANOVA " + ("significant" if this["anova_significant"] else "not significant"))
    gained = sorted(set(this["pairs"]) - set(reference["pairs"]))
    lost = sorted(set(reference["pairs"]) - set(this["pairs"]))
    if gained:
        parts.append(f"Tukey also {', '.join(gained)}")
    if lost:
        parts.append(f"Tukey no longer {', '.join(lost)}")
    return "; ".join(parts)


def protocol_diet(metrics: pd.DataFrame, reference: str) -> pd.DataFrame:
    """results/protocol_diet.csv: a row per metric and protocol, the one-way ANOVA of the
    metric on diet (specimens of known diet) and the Tukey HSD pairs that differ (p < 0.05),
    under that protocol; the conclusion changes where the ANOVA's significance or the set of
    differing pairs is not the reference protocol's."""
    rows = labelled(metrics, EXPERIMENT)
    rows = rows[rows.diet.notna() & (rows.diet != "unknown")]
    if rows.empty:
        return pd.DataFrame(columns=DIET_COLUMNS)
    _check_reference(sorted(rows.variant.unique()), reference)
    found = {}
    for protocol, subset in rows.groupby("variant", sort=True):
        anova, tukey = anova_and_tukey(subset[["diet", "metric_label", "value"]])
        for record in anova.itertuples(index=False):
            found[(record.metric, protocol)] = {
                "n_specimens": int(record.df_between + record.df_within + 1),
                "F": record.F,
                "p": record.p,
                "anova_significant": bool(record.p < SIGNIFICANCE),
                "pairs": _differing_pairs(tukey, record.metric),
            }
    out = []
    for label in label_order({metric for metric, _ in found}):
        base = found[(label, reference)]
        for protocol in sorted(rows.variant.unique()):
            this = found.get((label, protocol))
            if this is None:
                continue
            change = _change(base, this)
            out.append(
                {
                    "metric": label,
                    "protocol": protocol,
                    "compared_with": reference,
                    **{key: this[key] for key in ("n_specimens", "F", "p", "anova_significant")},
                    "tukey_pairs_differ": ";".join(this["pairs"]),
                    "conclusion_changes": bool(change),
                    "change": change,
                }
            )
    return pd.DataFrame(out, columns=DIET_COLUMNS)


def dependent_metrics(diet: pd.DataFrame) -> list[str]:
    """The metrics whose diet conclusion changes under some protocol, in the registry's
    order."""
    changed = diet.groupby("metric", sort=False).conclusion_changes.any()
    return [label for label in label_order(changed.index) if changed[label]]


def dependence_lines(diet: pd.DataFrame) -> list[str]:
    """summary.md's first lines on the protocols: which metrics' diet conclusions depend on
    the preparation protocol (none where the study measured no protocols)."""
    if diet.empty:
        return []
    reference = diet.compared_with.iloc[0]
    protocols = sorted(set(diet.protocol) - {reference})
    metrics = label_order(diet.metric.unique())
    dependent = dependent_metrics(diet)
    steady = [label for label in metrics if label not in dependent]
    head = (
        f"**Preparation protocols** ({', '.join(protocols)}, each against {reference}): the "
        "diet conclusion (the ANOVA at p < 0.05 and the Tukey pairs that differ) "
    )
    where = " (results/protocol_diet.csv, results/protocol_agreement.csv)."
    if not dependent:
        return [head + f"of each of the {len(metrics)} metrics is the same under every one" + where]
    changes = diet[diet.conclusion_changes]
    detail = "; ".join(
        f"{label} ({', '.join(changes[changes.metric == label].protocol)})" for label in dependent
    )
    return [
        head + f"**depends on the protocol** for {len(dependent)} of {len(metrics)} metrics: "
        f"{detail}; it is the same under every protocol for "
        f"{', '.join(steady) if steady else 'none'}" + where
    ]


def agreement_wide(agreement: pd.DataFrame) -> pd.DataFrame:
    """A metric a row: each protocol's mean CV against the reference and its ICC(A,1), then
    every protocol together, for summary.md and the heat map."""
    if agreement.empty:
        return pd.DataFrame(columns=["metric"])
    order = [name for name in agreement.protocol.unique() if name != ALL] + [ALL]
    columns = {}
    for name in order:
        part = agreement[agreement.protocol == name].set_index("metric")
        columns[f"{name}_cv"] = part.cv
        columns[f"{name}_icc"] = part.icc_agreement
    wide = pd.DataFrame(columns)
    wide = wide.loc[label_order(wide.index)]
    wide.index.name = "metric"
    return wide.reset_index()


def diet_wide(diet: pd.DataFrame) -> pd.DataFrame:
    """A metric a row, a protocol a column: the ANOVA's p and the Tukey pairs that differ,
    marked where the conclusion is not the reference's."""
    if diet.empty:
        return pd.DataFrame(columns=["metric"])
    cells = {
        (row.metric, row.protocol): f"p {row.p:.2g}; {row.tukey_pairs_differ or 'no pair'}"
        + (" (changes)" if row.conclusion_changes else "")
        for row in diet.itertuples(index=False)
    }
    protocols = list(dict.fromkeys(diet.protocol))
    metrics = label_order(diet.metric.unique())
    return pd.DataFrame(
        [{"metric": m, **{p: cells.get((m, p), "") for p in protocols}} for m in metrics]
    )
