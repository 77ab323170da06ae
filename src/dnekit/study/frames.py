"""The helpers every study table shares: labels of metrics and of Table 1's columns, the rows
of one experiment, coefficients of variation, and the one-way ANOVA with Tukey's test.

`dnekit.study.tables`, `dnekit.study.agreement` and `dnekit.study.fold_sweep` build on them
(and only the first builds on the other two).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .experiments import EXPERIMENTS

DIET_ABBREVIATIONS = {"folivore": "Fo", "frugivore": "Fr", "hard-object": "H", "insectivore": "I"}
SIN_PREFIX = "synthetic_sin_surface"
TEETH = "teeth"


def table1_column(experiment: str, group: str) -> str:
    """Table 1's column for an experiment over a group of specimens.

    Examples
    --------
    >>> table1_column("noise", "teeth")
    'noise_teeth'
    """
    return f"{experiment}_{group}"


def split_table1_column(column: str) -> tuple[str, str]:
    """(experiment, group) of a Table 1 column; the experiment is the longest registered
    name it starts with (names may hold underscores: ``triangle_count_teeth``).

    Examples
    --------
    >>> split_table1_column("triangle_count_sin_surface_trimmed")
    ('triangle_count', 'sin_surface_trimmed')
    """
    for name in sorted(EXPERIMENTS, key=len, reverse=True):
        if column.startswith(name + "_"):
            return name, column.removeprefix(name + "_")
    raise ValueError(f"{column!r} is not a Table 1 column of a registered experiment")


def metric_label(metric: str, bandwidth: float) -> str:
    """'dne', 'rfi', or 'ariadne_0.08' for ariaDNE at a bandwidth."""
    return metric if np.isnan(bandwidth) else f"{metric}_{bandwidth:g}"


def labelled(metrics: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """The rows of one experiment, with a metric_label column."""
    rows = metrics[metrics.experiment == experiment].copy()
    rows["metric_label"] = [
        metric_label(m, b) for m, b in zip(rows.metric, rows.bandwidth, strict=True)
    ]
    return rows


def coefficients_of_variation(metrics: pd.DataFrame, experiment: str) -> pd.DataFrame:
    """Per specimen and metric: CV = sd / mean over the experiment's variants (sample sd),
    and the largest percent change from the first variant."""
    out = []
    rows = labelled(metrics, experiment)
    for (specimen, label), group in rows.groupby(["specimen_id", "metric_label"], sort=True):
        values = group.value.to_numpy()
        out.append(
            {
                "specimen_id": specimen,
                "metric": label,
                "n": len(values),
                "mean": values.mean(),
                "cv": values.std(ddof=1) / values.mean(),
                "max_percent_change": 100 * np.abs(values / values[0] - 1).max(),
            }
        )
    return pd.DataFrame(out)


def one_way_anova(values, groups) -> dict[str, float]:
    """The classic one-way ANOVA (equal variances): F, its p-value (scipy's F
    distribution), and the degrees of freedom between and within the groups.

    Computed from each group's sum and sum of squared deviations, each added by NumPy in
    a fixed order: statsmodels' OLS and `anova_oneway` reach the same numbers through BLAS
    products, whose last bits depend on the processor (docs/testing.md, "The same tables on
    every processor").

    Examples
    --------
    >>> result = one_way_anova([1.0, 2.0, 3.0, 5.0, 6.0, 7.0], list("aaabbb"))
    >>> round(result["F"], 12), result["df_between"], result["df_within"]
    (24.0, 1.0, 4.0)
    """
    from scipy.stats import f as f_distribution

    values = np.asarray(values, dtype=np.float64)
    groups = np.asarray(groups)
    names = np.unique(groups)
    members = [values[groups == name] for name in names]
    grand = values.sum() / len(values)
    shifts = [m.sum() / len(m) - grand for m in members]
    between = sum(len(m) * shift * shift for m, shift in zip(members, shifts, strict=True))
    within = sum(float(np.square(m - m.sum() / len(m)).sum()) for m in members)
    df_between, df_within = len(names) - 1.0, len(values) - float(len(names))
    with np.errstate(divide="ignore", invalid="ignore"):
        statistic = (between / df_between) / (within / df_within)
    return {
        "F": float(statistic),
        "p": float(f_distribution.sf(statistic, df_between, df_within)),
        "df_between": df_between,
        "df_within": df_within,
    }


def anova_and_tukey(values: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One-way ANOVA of each metric on diet, and Tukey HSD p-values for the diet pairs laid
    out as the paper's Table 3 (rows Fo-Fr, Fo-H, Fo-I, Fr-H, Fr-I, H-I; one column per
    metric). `values` has columns diet, metric_label, value.

    The ANOVA is `one_way_anova` (the F and p of statsmodels' OLS fit of value ~ C(diet) and
    `anova_lm`, to about 1e-15 (tested), whose last bits depend on the processor); Tukey's
    HSD is statsmodels' `pairwise_tukeyhsd`."""
    from statsmodels.stats.multicomp import pairwise_tukeyhsd

    anova_rows, tukey = [], {}
    for label, group in values.groupby("metric_label", sort=True):
        anova_rows.append({"metric": label, **one_way_anova(group.value, group.diet)})
        result = pairwise_tukeyhsd(group.value.to_numpy(), group.diet.to_numpy())
        names = result.groupsunique
        pairs = [(names[i], names[j]) for i in range(len(names)) for j in range(i + 1, len(names))]
        tukey[label] = {
            f"{DIET_ABBREVIATIONS.get(a, a)}-{DIET_ABBREVIATIONS.get(b, b)}": p
            for (a, b), p in zip(pairs, result.pvalues, strict=True)
        }
    tukey_table = pd.DataFrame(tukey)
    tukey_table.index.name = "diet_pair"
    return pd.DataFrame(anova_rows), tukey_table.sort_index()
