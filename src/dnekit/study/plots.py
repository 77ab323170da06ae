"""Figures of the study (PNG, 300 dpi), drawn from the workflow's tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..metrics.registry import label_order
from .experiments import EXPERIMENTS, cv_experiments
from .tables import TEETH, labelled, split_table1_column, table1_column

METRIC_COLOURS = {"ariadne": "#c0392b", "dne": "#7f8c8d", "other": "#2e86c1"}


def _metric_colour(label: str) -> str:
    """ariaDNE red, DNE grey, the metrics the paper did not study blue."""
    if label.startswith("ariadne"):
        return METRIC_COLOURS["ariadne"]
    return METRIC_COLOURS["dne" if label == "dne" else "other"]


DIET_COLOURS = {
    "folivore": "#1b9e77",
    "frugivore": "#d95f02",
    "hard-object": "#7570b3",
    "insectivore": "#e7298a",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(figure, path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    figure.tight_layout()
    figure.savefig(path, dpi=300)
    _pyplot().close(figure)


def cv_bars(table1: pd.DataFrame, path) -> None:
    """Mean CV by metric (bars) for each perturbation (panels)."""
    plt = _pyplot()
    columns = [c for c in table1.columns if c != "metric"]
    figure, axes = plt.subplots(1, len(columns), figsize=(3 * len(columns), 3.2), sharey=False)
    for axis, column in zip(np.atleast_1d(axes), columns, strict=True):
        data = table1[["metric", column]].dropna()
        axis.bar(data.metric, data[column], color=[_metric_colour(m) for m in data.metric])
        axis.set_title(column.replace("_", " "), fontsize=8)
        axis.tick_params(axis="x", labelrotation=60, labelsize=7)
        axis.set_ylabel("mean CV")
    _metric_legend(figure)
    _save(figure, path)


def _metric_legend(figure) -> None:
    from matplotlib.patches import Patch

    figure.legend(
        handles=[
            Patch(color=METRIC_COLOURS[m], label=label)
            for m, label in (("ariadne", "ariaDNE"), ("dne", "DNE"), ("other", "other metrics"))
        ],
        loc="upper right",
        fontsize=7,
        frameon=False,
    )


def triangle_count_curves(metrics: pd.DataFrame, path, labels=("ariadne_0.08", "dne")) -> None:
    """Each specimen's value at every face count, divided by its value at the most faces."""
    plt = _pyplot()
    rows = labelled(metrics, "triangle_count")
    rows["faces"] = rows.variant.str.replace("_faces", "").astype(int)
    figure, axes = plt.subplots(1, len(labels), figsize=(4 * len(labels), 3.2), sharey=True)
    for axis, label in zip(np.atleast_1d(axes), labels, strict=True):
        for specimen, group in rows[rows.metric_label == label].groupby("specimen_id"):
            group = group.sort_values("faces")
            axis.plot(
                group.faces,
                group.value / group.value.iloc[-1],
                marker="o",
                ms=3,
                lw=1,
                label=specimen,
            )
        axis.set_title(label)
        axis.set_xlabel("faces")
        axis.set_ylabel("value / value at most faces")
    np.atleast_1d(axes)[-1].legend(fontsize=5, frameon=False, title="specimen", title_fontsize=6)
    _save(figure, path)


def replicate_boxes(metrics: pd.DataFrame, experiment: str, path) -> None:
    """Replicate values divided by the specimen's mean, per metric (box) and specimen."""
    plt = _pyplot()
    rows = labelled(metrics, experiment)
    rows["relative"] = rows.value / rows.groupby(["specimen_id", "metric_label"]).value.transform(
        "mean"
    )
    labels = sorted(rows.metric_label.unique())
    figure, axis = plt.subplots(figsize=(4 + len(labels), 3.2))
    axis.boxplot([rows[rows.metric_label == label].relative for label in labels])
    axis.set_xticks(range(1, len(labels) + 1), labels)
    axis.set_ylabel("value / specimen mean")
    axis.set_title(experiment.replace("_", " "))
    _save(figure, path)


def smoothing_series_plot(series: pd.DataFrame, path) -> None:
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(4.5, 3.2))
    for label, group in series.groupby("metric"):
        axis.plot(group.iterations, group.over_raw, marker="o", ms=3, label=label)
    axis.set_xlabel("smoothing iterations (Avizo stand-in)")
    axis.set_ylabel("value / raw value")
    axis.legend(fontsize=7)
    _save(figure, path)


def boundary_histograms(boundary: pd.DataFrame, path) -> None:
    plt = _pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(7, 3), sharey=True)
    for axis, metric in zip(axes, ("ariadne", "dne"), strict=True):
        values = boundary[boundary.metric == metric].relative_energy
        axis.hist(
            values,
            bins=40,
            color=METRIC_COLOURS[metric],
            label="ariaDNE" if metric == "ariadne" else "DNE",
        )
        axis.legend(fontsize=7, frameon=False)
        axis.set_title(f"{metric}: boundary faces")
        axis.set_xlabel("energy / mean face energy")
    axes[0].set_ylabel("faces")
    _save(figure, path)


def diet_boxes(metrics: pd.DataFrame, path, labels=("ariadne_0.08", "dne", "rfi")) -> None:
    """Box plots per genus, coloured by diet, for each metric of the diet experiment."""
    plt = _pyplot()
    rows = labelled(metrics, "diet")
    figure, axes = plt.subplots(1, len(labels), figsize=(4 * len(labels), 3.4))
    for axis, label in zip(np.atleast_1d(axes), labels, strict=True):
        data = rows[rows.metric_label == label]
        genera = sorted(data.genus.unique())
        parts = axis.boxplot([data[data.genus == g].value for g in genera], patch_artist=True)
        for patch, genus in zip(parts["boxes"], genera, strict=True):
            patch.set_facecolor(DIET_COLOURS.get(data[data.genus == genus].diet.iloc[0], "grey"))
        axis.set_xticks(range(1, len(genera) + 1), genera, rotation=60, fontsize=6)
        axis.set_title(label)
    from matplotlib.patches import Patch

    present = [d for d in DIET_COLOURS if d in set(rows.diet)]
    figure.legend(
        handles=[Patch(color=DIET_COLOURS[d], label=d) for d in present],
        loc="upper right",
        fontsize=7,
        frameon=False,
        title="diet",
        title_fontsize=7,
    )
    _save(figure, path)


def energy_render(vertices, faces, ariadne_face, dne_face, path) -> None:
    """The crown seen from above, shaded red by face energy on grey: ariaDNE above DNE,
    each with a colour bar (energy relative to its 99th percentile)."""
    plt = _pyplot()
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import LinearSegmentedColormap

    shading = LinearSegmentedColormap.from_list("energy", ["#bfbfbf", "#cc0d0d"])
    figure, axes = plt.subplots(2, 1, figsize=(4.4, 7))
    order = np.argsort(vertices[faces].mean(axis=1)[:, 2])  # draw low faces first
    for axis, values, title in (
        (axes[0], ariadne_face, "ariaDNE local energy"),
        (axes[1], dne_face, "DNE (e x area)"),
    ):
        scale = np.quantile(values, 0.99) or 1.0
        collection = PolyCollection(
            vertices[faces[order]][:, :, :2], cmap=shading, edgecolors="none"
        )
        collection.set_array(np.clip(values[order] / scale, 0, 1))
        collection.set_clim(0, 1)
        axis.add_collection(collection)
        axis.autoscale()
        axis.set_aspect("equal")
        axis.axis("off")
        axis.set_title(title, fontsize=9)
        bar = figure.colorbar(collection, ax=axis, fraction=0.04)
        bar.set_label("energy / 99th percentile", fontsize=7)
        bar.ax.tick_params(labelsize=6)
    _save(figure, path)


def table1_beside_paper(table1: pd.DataFrame, published: dict, path) -> None:
    """Table 1's teeth columns as grouped bars, ours beside the paper's, log scale."""
    plt = _pyplot()
    columns = [
        c for c in (table1_column(e, TEETH) for e in cv_experiments()) if c in table1.columns
    ]
    figure, axes = plt.subplots(1, len(columns), figsize=(3.6 * len(columns), 3.4), sharey=True)
    for axis, column in zip(np.atleast_1d(axes), columns, strict=True):
        labels = table1.index.tolist()
        position = np.arange(len(labels))
        ours = table1[column].to_numpy(dtype=float)
        paper = np.array(
            [
                np.nan if (v := (published.get(label) or {}).get(column)) is None else float(v)
                for label in labels
            ]
        )
        axis.bar(position - 0.2, ours, 0.4, color="#2c7fb8", label="dnekit")
        axis.bar(position + 0.2, paper, 0.4, color="#fdae61", label="paper")
        axis.set_xticks(position, labels, rotation=60, fontsize=7)
        axis.set_yscale("log")
        axis.set_title(EXPERIMENTS[split_table1_column(column)[0]].label, fontsize=8)
    np.atleast_1d(axes)[0].set_ylabel("mean CV (log scale)")
    np.atleast_1d(axes)[-1].legend(fontsize=7, frameon=False)
    _save(figure, path)


def table2_beside_paper(table2: pd.DataFrame, published: dict, path) -> None:
    """Table 2's value / raw per genus and protocol, ours (filled) beside the paper's
    (open), for ariaDNE and DNE. `table2` is indexed 'Genus metric'."""
    plt = _pyplot()
    ratios = [c for c in table2.columns if c.endswith("_over_raw")]
    figure, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for axis, metric in zip(axes, ("ariadne_0.08", "dne"), strict=True):
        rows = [r for r in table2.index if r.endswith(f" {metric}")]
        genera = [r.rsplit(" ", 1)[0] for r in rows]
        for number, column in enumerate(ratios):
            colour = plt.get_cmap("tab10")(number)
            position = np.arange(len(rows)) + (number - 1) * 0.25
            axis.scatter(
                position,
                table2.loc[rows, column],
                color=colour,
                marker="o",
                label=f"{column.removesuffix('_over_raw')} (dnekit)",
            )
            paper = [
                np.nan if (v := (published.get(r) or {}).get(column)) is None else v for r in rows
            ]
            axis.scatter(
                position,
                paper,
                facecolors="none",
                edgecolors=colour,
                marker="s",
                label=f"{column.removesuffix('_over_raw')} (paper)",
            )
        axis.axhline(1.0, color="grey", lw=0.5)
        axis.set_xticks(np.arange(len(rows)), genera, rotation=60, fontsize=7)
        axis.set_title("ariaDNE (eps 0.08)" if metric != "dne" else "DNE", fontsize=9)
    axes[0].set_ylabel("smoothed / raw")
    axes[1].legend(fontsize=6, frameon=False, loc="center left", bbox_to_anchor=(1, 0.5))
    _save(figure, path)


CLAIM_COLOURS = {"yes": "#1a9850", "no": "#d73027", "not applicable": "#bdbdbd"}


def claims_panel(claims: pd.DataFrame, path) -> None:
    """Every claim as one row: green holds, red does not, grey cannot be tested."""
    plt = _pyplot()
    from matplotlib.patches import Patch

    figure, axis = plt.subplots(figsize=(9, 0.6 + 0.22 * len(claims)))
    for row, claim in enumerate(claims.itertuples()):
        axis.barh(row, 1, color=CLAIM_COLOURS[claim.holds])
        axis.text(0.01, row, claim.claim, va="center", fontsize=6)
    axis.set_ylim(len(claims) - 0.5, -0.5)
    axis.set_xlim(0, 1)
    axis.axis("off")
    axis.legend(
        handles=[Patch(color=c, label=f"holds: {h}") for h, c in CLAIM_COLOURS.items()],
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        ncol=3,
        fontsize=7,
        frameon=False,
    )
    _save(figure, path)


def eps_profiles(profile: pd.DataFrame, path) -> None:
    """ariaDNE against the bandwidth: each specimen a thin line in its diet's colour, each
    diet's median bold with its interquartile band."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(5.5, 3.8))
    for _, group in profile.groupby("specimen_id"):
        colour = DIET_COLOURS.get(group.diet.iloc[0], "black")
        axis.plot(
            group.bandwidth,
            group.ariadne,
            color=colour,
            lw=0.5,
            alpha=0.5,
            ls="-" if group.diet.iloc[0] in DIET_COLOURS else "--",
        )
    for diet_name, group in profile.groupby("diet"):
        if diet_name not in DIET_COLOURS:
            continue
        summary = group.groupby("bandwidth").ariadne.quantile([0.25, 0.5, 0.75]).unstack()
        axis.fill_between(
            summary.index, summary[0.25], summary[0.75], color=DIET_COLOURS[diet_name], alpha=0.2
        )
        axis.plot(
            summary.index,
            summary[0.5],
            color=DIET_COLOURS[diet_name],
            lw=2,
            label=f"{diet_name} (n = {group.specimen_id.nunique()})",
        )
    if (~profile.diet.isin(list(DIET_COLOURS))).any():
        axis.plot([], [], color="black", ls="--", lw=0.8, label="unknown diet")
    axis.set_xlabel("bandwidth eps")
    axis.set_ylabel("ariaDNE")
    axis.legend(fontsize=7, frameon=False)
    _save(figure, path)


def eps_selection(criteria: pd.DataFrame, chosen: pd.DataFrame, path) -> None:
    """AIC, BIC and leave-one-out accuracy against the bandwidth, the choices marked."""
    plt = _pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(8, 3.2))
    for name, colour in (("aic", "#1f78b4"), ("bic", "#33a02c")):
        axes[0].plot(
            criteria.bandwidth, criteria[name], color=colour, marker="o", ms=3, label=name.upper()
        )
    axes[1].plot(
        criteria.bandwidth,
        criteria.loo_accuracy,
        color="#e31a1c",
        marker="o",
        ms=3,
        label="LDA leave-one-out accuracy",
    )
    picks = chosen.set_index("criterion").bandwidth
    for axis, names in ((axes[0], ("aic", "bic")), (axes[1], ("loo_accuracy",))):
        for name in names:
            axis.axvline(picks[name], color="grey", lw=0.8, ls=":")
        axis.set_xlabel("bandwidth eps")
        axis.legend(fontsize=7, frameon=False)
    axes[0].set_ylabel("criterion (standardized ariaDNE ~ diet)")
    axes[1].set_ylabel("accuracy")
    _save(figure, path)


def _log_heatmap(axis, values: np.ndarray, text, fontsize: float):
    """Cells coloured by |value| on a log scale (non-positive ones blank), each with
    `text(row, column, value)` in it, legible on its colour; returns the image."""
    from matplotlib.colors import LogNorm

    magnitude = np.abs(values)
    positive = magnitude[np.isfinite(magnitude) & (magnitude > 0)]
    norm = LogNorm(vmin=positive.min(), vmax=positive.max()) if len(positive) else None
    image = axis.imshow(
        np.where(magnitude > 0, magnitude, np.nan), cmap="viridis", norm=norm, aspect="auto"
    )
    for (row, column), value in np.ndenumerate(values):
        if np.isfinite(value):
            axis.text(
                column,
                row,
                text(row, column, value),
                ha="center",
                va="center",
                fontsize=fontsize,
                color="white" if norm is None or norm(abs(value)) < 0.5 else "black",
            )
    return image


def robustness_heatmap(wide: pd.DataFrame, path) -> None:
    """Metric x perturbation: each metric's mean CV (log colour scale, with a colour bar;
    the value in each cell), rows sorted by the mean rank, the most robust on top."""
    plt = _pyplot()
    wide = wide.sort_values("mean_rank", kind="mergesort")
    columns = [c for c in wide.columns if c.endswith("_cv")]
    values = wide[columns].to_numpy(dtype=float)
    figure, axis = plt.subplots(figsize=(1.3 * len(columns) + 3, 0.32 * len(wide) + 1.6))
    image = _log_heatmap(axis, values, lambda row, column, value: f"{value:.2g}", 6)
    axis.set_xticks(
        range(len(columns)),
        [c.removesuffix("_cv").replace("_", " ") for c in columns],
        rotation=30,
        ha="right",
        fontsize=8,
    )
    axis.set_yticks(range(len(wide)), wide.metric, fontsize=8)
    colour_bar = figure.colorbar(image, ax=axis)
    colour_bar.set_label("mean coefficient of variation (log scale)")
    axis.set_title("Robustness of each metric to each perturbation (teeth)", fontsize=9)
    _save(figure, path)


def protocol_heatmap(wide: pd.DataFrame, diet: pd.DataFrame, path) -> None:
    """Metric x protocol (`dnekit.study.agreement.agreement_wide`): the mean CV against the
    reference protocol (log colour scale) with the ICC(A,1) under it in each cell; a red frame
    where the metric's diet conclusion changes under that protocol."""
    from matplotlib.patches import Rectangle

    plt = _pyplot()
    names = [c.removesuffix("_cv") for c in wide.columns if c.endswith("_cv")]
    figure, axis = plt.subplots(figsize=(1.4 * len(names) + 3, 0.34 * len(wide) + 1.8))
    if wide.empty:
        axis.text(0.5, 0.5, "no protocols measured", ha="center", va="center")
        axis.set_axis_off()
        _save(figure, path)
        return
    cvs = wide[[f"{name}_cv" for name in names]].to_numpy(dtype=float)
    iccs = wide[[f"{name}_icc" for name in names]].to_numpy(dtype=float)
    image = _log_heatmap(
        axis, cvs, lambda row, column, value: f"{value:.2g}\nICC {iccs[row, column]:.2f}", 5.5
    )
    axis.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
    axis.set_yticks(range(len(wide)), wide.metric, fontsize=8)
    moved = diet[diet.conclusion_changes.astype(bool)]
    changed = set(zip(moved.metric, moved.protocol, strict=True))
    for row, metric in enumerate(wide.metric):
        for column, name in enumerate(names):
            if (metric, name) in changed:
                axis.add_patch(
                    Rectangle((column - 0.5, row - 0.5), 1, 1, fill=False, lw=2, edgecolor="red")
                )
    colour_bar = figure.colorbar(image, ax=axis)
    colour_bar.set_label("mean CV against the reference protocol (log scale)")
    reference = diet.compared_with.iloc[0] if len(diet) else "the reference"
    axis.set_title(
        f"Each protocol against {reference} (red: the diet conclusion changes)", fontsize=9
    )
    _save(figure, path)


def fold_sweep_plot(means: pd.DataFrame, published: dict, path) -> None:
    """Mean CV over the teeth against the measured fold fraction, one line per metric and a
    panel per disk map (`dnekit.study.fold_sweep.level_means`); the paper's re-meshing CVs of DNE
    and ariaDNE (0.08) dashed, in their metric's colour."""
    plt = _pyplot()
    maps = sorted(means["map"].unique()) if len(means) else []
    figure, axes = plt.subplots(
        1, max(len(maps), 1), figsize=(5.2 * max(len(maps), 1), 4.2), sharey=True, squeeze=False
    )
    for axis, map_method in zip(axes[0], maps, strict=False):
        part = means[means["map"] == map_method]
        others = plt.get_cmap("tab20")
        for k, label in enumerate(label_order(part.metric.unique())):
            curve = part[part.metric == label].sort_values("fold_level")
            paper_metric = label in ("dne", "ariadne_0.08")
            axis.plot(
                100 * curve.fold_fraction,
                curve.cv.abs(),
                marker="o",
                ms=3,
                lw=1.8 if paper_metric else 0.8,
                color=_metric_colour(label) if paper_metric else others(k % 20),
                label=label,
            )
        for label in ("dne", "ariadne_0.08"):
            value = published.get(label, {}).get("remeshing_teeth")
            if value is not None:
                axis.axhline(value, ls="--", lw=1, color=_metric_colour(label))
                axis.text(0, value, f" paper {label} {value:g}", fontsize=7, va="bottom")
        axis.set_yscale("log")
        axis.set_xlabel("faces folded (%)")
        axis.set_title(f"{map_method} map", fontsize=9)
    axes[0][0].set_ylabel("mean coefficient of variation over re-meshings (log)")
    if maps:
        axes[0][-1].legend(fontsize=6, ncol=2, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    _save(figure, path)
