"""The re-meshing quality experiment's tables: every metric's coefficient of variation over
re-meshings of controlled quality (`dnekit.study.experiments.remeshing.remeshing_quality`), and
where DNE's reaches the paper's.

Pure functions of tables. A re-meshing's CV is taken as the re-meshing experiment takes it:
over the specimen's own mesh and every donor's transfer, here one map and one fold level at
a time, so that map ``stretch`` at fold level 0 is that experiment's CV exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..metrics.registry import label_order
from .frames import SIN_PREFIX, labelled

EXPERIMENT = "remeshing_quality"
# The paper's re-meshed collection of a tooth: a mesh from each of its 70 teeth, the tooth's
# own included (docs/paper.md).
PAPER_REMESHINGS = 70
QUALITY_TABLE_COLUMNS = (
    "specimen_id",
    "metric",
    "map",
    "fold_level",
    "n",
    "fold_fraction",
    "hausdorff",
    "cv",
)


def quality_table(metrics: pd.DataFrame, transfers: pd.DataFrame) -> pd.DataFrame:
    """results/remeshing_quality.csv: a row per specimen, metric, map and fold level: the
    CV over the specimen's own mesh and its transfers (sample sd / mean), with the mean
    measured fold fraction and mean Hausdorff distance (over the diagonal) of the
    transfers."""
    rows = labelled(metrics, EXPERIMENT)
    if rows.empty:
        return pd.DataFrame(columns=QUALITY_TABLE_COLUMNS)
    own = rows[rows.variant == "self"].set_index(["specimen_id", "metric_label"]).value
    transferred = rows[rows.variant != "self"].copy()
    parts = transferred.variant.str.split("@", n=1, expand=True)
    transferred["map"], transferred["fold_level"] = parts[0], parts[1].astype(float)
    quality = transfers.groupby(["specimen_id", "map", "fold_level"], sort=True).agg(
        fold_fraction=("fold_fraction", "mean"), hausdorff=("hausdorff_over_diagonal", "mean")
    )
    out = []
    keys = ["specimen_id", "metric_label", "map", "fold_level"]
    for (specimen, label, map_method, level), group in transferred.groupby(keys, sort=True):
        values = np.r_[own.loc[(specimen, label)], group.sort_values("replicate").value]
        measured = quality.loc[(specimen, map_method, level)]
        out.append(
            {
                "specimen_id": specimen,
                "metric": label,
                "map": map_method,
                "fold_level": level,
                "n": len(values),
                "fold_fraction": measured.fold_fraction,
                "hausdorff": measured.hausdorff,
                "cv": values.std(ddof=1) / values.mean(),
            }
        )
    table = pd.DataFrame(out, columns=QUALITY_TABLE_COLUMNS)
    order = {label: rank for rank, label in enumerate(label_order(table.metric))}
    return table.sort_values(
        ["metric", "map", "fold_level", "specimen_id"],
        key=lambda column: column.map(order) if column.name == "metric" else column,
        kind="mergesort",
    ).reset_index(drop=True)


def level_means(quality: pd.DataFrame) -> pd.DataFrame:
    """Per metric, map and fold level: the mean CV over the teeth and the mean measured
    fold fraction and Hausdorff distance (the curves of the figure)."""
    teeth = quality[~quality.specimen_id.str.startswith(SIN_PREFIX)]
    means = teeth.groupby(["metric", "map", "fold_level"], sort=False).agg(
        fold_fraction=("fold_fraction", "mean"),
        hausdorff=("hausdorff", "mean"),
        cv=("cv", "mean"),
        specimens=("specimen_id", "nunique"),
    )
    return means.reset_index()


def crossing(curve: pd.DataFrame, value: float) -> float | None:
    """The fold fraction at which a curve (fold_fraction, cv; sorted by fold level) first
    reaches `value`, interpolated linearly between its levels; None if it never does."""
    x, y = curve.fold_fraction.to_numpy(), curve.cv.to_numpy()
    for k in range(len(y)):
        if y[k] >= value:
            if k == 0:
                return float(x[0])
            return float(x[k - 1] + (value - y[k - 1]) * (x[k] - x[k - 1]) / (y[k] - y[k - 1]))
    return None


def interpolated(curve: pd.DataFrame, fraction: float) -> float:
    """A curve's CV at a fold fraction (linear between levels, the ends held)."""
    return float(np.interp(fraction, curve.fold_fraction.to_numpy(), curve.cv.to_numpy()))


def one_outlier_factor(n: int, cv: float) -> float:
    """How many times the others' value one of n values must be for their CV (sample sd /
    mean) to be `cv`, the other n - 1 values equal; inf where no factor reaches it (the CV of
    n positive values stays below sqrt(n)).

    With the others 1 and the outlier r, the mean is (n - 1 + r) / n and the sample sd
    (r - 1) / sqrt(n).

    Examples
    --------
    >>> round(one_outlier_factor(2, math.sqrt(2) * 0.5), 9)  # values 1 and 3: cv 1/sqrt(2)
    3.0
    """
    # cv (n - 1 + r) / n = (r - 1) / sqrt(n)  =>  r (1/sqrt(n) - cv/n) = 1/sqrt(n) + cv (n-1)/n
    root = math.sqrt(n)
    slope = 1 / root - cv / n
    if slope <= 0:
        return math.inf
    return (1 / root + cv * (n - 1) / n) / slope


def paper_contrast(quality: pd.DataFrame, dne_paper: float, ariadne_paper: float) -> dict:
    """Where the fold sweep meets the paper's re-meshing CVs: for each map, the fold fraction
    at which DNE's mean CV over the teeth reaches `dne_paper` (None if no level does),
    ariaDNE's (0.08) mean CV there, DNE's at the largest level, and the one-outlier factor
    that the paper's CV would need among as many re-meshings as here."""
    means = level_means(quality)
    found = {}
    for map_method in sorted(means["map"].unique()):
        curves = {
            label: means[(means["map"] == map_method) & (means.metric == label)].sort_values(
                "fold_level"
            )
            for label in ("dne", "ariadne_0.08")
        }
        dne, aria = curves["dne"], curves["ariadne_0.08"]
        if dne.empty:
            continue
        at = crossing(dne, dne_paper)
        found[map_method] = {
            "fold_fraction": at,
            "ariadne_cv_there": None if at is None or aria.empty else interpolated(aria, at),
            "largest_level": float(dne.fold_level.iloc[-1]),
            "largest_fraction": float(dne.fold_fraction.iloc[-1]),
            "dne_cv_largest": float(dne.cv.iloc[-1]),
            "ariadne_cv_largest": float(aria.cv.iloc[-1]) if len(aria) else None,
        }
    n = int(quality.n.max()) if len(quality) else 0
    return {
        "maps": found,
        "n": n,
        "outlier_factor": one_outlier_factor(n, dne_paper) if n >= 2 else None,
        "dne_paper": dne_paper,
        "ariadne_paper": ariadne_paper,
    }


def contrast_lines(contrast: dict) -> list[str]:
    """summary.md's paragraph under the re-meshing claim."""
    if not contrast["maps"]:
        return []
    lines = []
    for map_method, found in contrast["maps"].items():
        if found["fold_fraction"] is None:
            lines.append(
                f"- {map_method} map: no injected level brings DNE's mean CV to the paper's "
                f"{contrast['dne_paper']:g}; at the largest ({found['largest_level']:.1%} "
                f"injected, {found['largest_fraction']:.2%} of the faces folded) DNE's is "
                f"{found['dne_cv_largest']:.3g} and ariaDNE's {found['ariadne_cv_largest']:.3g}."
            )
        else:
            lines.append(
                f"- {map_method} map: DNE's mean CV reaches the paper's "
                f"{contrast['dne_paper']:g} with {found['fold_fraction']:.2%} of the faces "
                f"folded (interpolated); ariaDNE's (0.08) is {found['ariadne_cv_there']:.3g} "
                f"there (paper {contrast['ariadne_paper']:g})."
            )
    counts = [("here", contrast["n"], contrast["outlier_factor"])]
    counts.append(
        (
            "in the paper",
            PAPER_REMESHINGS,
            one_outlier_factor(PAPER_REMESHINGS, contrast["dne_paper"]),
        )
    )
    said = []
    for where, n, factor in counts:
        if factor is None:
            continue
        said.append(
            f"among {n} meshes of a tooth ({where}) one would need "
            f"{factor:.3g} times the DNE of the others, these all equal"
            if math.isfinite(factor)
            else f"among {n} meshes of a tooth ({where}) no single outlier can give it (the CV "
            f"of {n} positive values stays below sqrt({n}) = {math.sqrt(n):.3g})"
        )
    if said:
        lines.append(f"- What a CV of {contrast['dne_paper']:g} takes: " + "; ".join(said) + ".")
    return lines
