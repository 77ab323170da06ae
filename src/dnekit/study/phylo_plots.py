"""The tree beside each taxon's metric values (a tip-aligned dot plot), as morphologists
draw a comparative result: results/figures/phylo_diet.png."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .plots import DIET_COLOURS, _pyplot, _save
from .trees import Phylogeny

PANEL_LABELS = ("ariadne_0.08", "dne", "rfi", "opcr")


def tip_positions(phylogeny: Phylogeny) -> np.ndarray:
    """Every node's height on the page: the tips 0, 1, 2, ... in the tree's order (each
    clade's tips together), an inner node midway between its children."""
    kids = phylogeny.children()
    y = np.zeros(len(phylogeny.parent))
    next_tip = 0

    def place(node: int) -> float:
        nonlocal next_tip
        if node < phylogeny.n_tips:
            y[node] = next_tip
            next_tip += 1
        else:
            heights = [place(child) for child in kids[node]]
            y[node] = (min(heights) + max(heights)) / 2
        return y[node]

    place(phylogeny.n_tips)
    return y


def _draw_tree(axis, phylogeny: Phylogeny, y: np.ndarray, labels: list[str]) -> None:
    depth = phylogeny.depths()
    kids = phylogeny.children()
    for node, up in enumerate(phylogeny.parent):
        if up >= 0:
            axis.plot([depth[up], depth[node]], [y[node], y[node]], color="black", lw=1)
        if kids[node]:
            heights = [y[child] for child in kids[node]]
            axis.plot([depth[node]] * 2, [min(heights), max(heights)], color="black", lw=1)
    for tip in range(phylogeny.n_tips):
        axis.text(depth[tip] * 1.02, y[tip], labels[tip], va="center", fontsize=8)
    axis.set_xlim(0, depth[: phylogeny.n_tips].max() * 1.55)
    axis.set_xlabel("time from the root (tree's units)")
    axis.set_yticks([])
    for side in ("top", "right", "left"):
        axis.spines[side].set_visible(False)


def phylo_dot_plot(
    phylogeny: Phylogeny,
    means: pd.DataFrame,
    taxon: str,
    results: pd.DataFrame,
    path,
    labels=PANEL_LABELS,
) -> None:
    """The tree, then one panel a metric: each taxon's mean at its tip's height, coloured by
    diet; each panel's title gives the ANOVA's and the Brownian PGLS's p-values."""
    plt = _pyplot()
    labels = [label for label in labels if label in means.columns] or [c for c in results.trait[:4]]
    by_taxon = means.set_index(taxon).loc[list(phylogeny.taxa)]
    heights = tip_positions(phylogeny)
    y = heights[: phylogeny.n_tips]
    figure, axes = plt.subplots(
        1, 1 + len(labels), figsize=(3.2 + 2.0 * len(labels), 0.45 * phylogeny.n_tips + 1.6),
        sharey=True, gridspec_kw={"width_ratios": [2.2] + [1] * len(labels)},
    )  # fmt: skip
    names = [f"{t} (n={n})" for t, n in zip(by_taxon.index, by_taxon.n_specimens, strict=True)]
    _draw_tree(axes[0], phylogeny, heights, names)
    row = results.set_index("trait")
    for axis, label in zip(axes[1:], labels, strict=True):
        colours = [DIET_COLOURS.get(d, "#666666") for d in by_taxon.diet]
        axis.scatter(by_taxon[label], y, c=colours, s=36, zorder=3)
        axis.grid(axis="x", color="#dddddd", lw=0.6)
        axis.set_xlabel(label)
        if label in row.index:
            r = row.loc[label]
            axis.set_title(f"ANOVA p={r.anova_p:.2g}\nPGLS BM p={r.pgls_bm_p:.2g}", fontsize=8)
    handles = [
        plt.Line2D([], [], ls="", marker="o", color=colour, label=diet)
        for diet, colour in DIET_COLOURS.items()
        if diet in set(by_taxon.diet)
    ]
    axes[-1].legend(handles=handles, fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
    axes[0].set_ylim(-0.7, phylogeny.n_tips - 0.3)
    _save(figure, path)


def no_comparison_figure(reason: str, path) -> None:
    """The figure's place where no comparison could be made: the reason, in words."""
    import textwrap

    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(6.0, 2.0))
    axis.axis("off")
    axis.text(0.5, 0.5, "\n".join(textwrap.wrap(reason, 70)), ha="center", va="center", fontsize=9)
    _save(figure, path)
