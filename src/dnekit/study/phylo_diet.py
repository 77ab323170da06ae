"""The study's diet comparison with the phylogeny (results/phylo_diet.csv and
results/phylo_signal.csv): every metric and bandwidth of the diet table compared over genus
(or species) means with the configured tree (`dnekit.study.compare`).

Configured as ``phylogeny: {tree: PATH, taxon: genus, names: {...}, permutations: N}``:
`names` maps the sample sheet's taxa to the tree's (the default study's synthetic genera to
their living namesakes). A diet of one taxon is left out here (said in the summary), where
`dnekit compare` refuses it: a PGLS cannot estimate a group's effect from one tip without
spending the whole of that tip on it.
"""

from __future__ import annotations

import pandas as pd

from .compare import COLUMNS, compare
from .frames import labelled

SIGNAL_COLUMNS = (
    "trait", "n_taxa", "lambda", "lambda_logl", "lambda_p", "blomberg_k", "blomberg_k_p",
)  # fmt: skip


def diet_traits(metrics: pd.DataFrame, taxon: str, names: dict | None = None) -> pd.DataFrame:
    """One row a specimen of known diet: its taxon (renamed by `names`), diet, and one
    column a metric label of the diet table (``ariadne_0.08``, ``dne``, ...)."""
    rows = labelled(metrics, "diet")
    rows = rows[rows.diet != "unknown"]
    wide = rows.pivot_table(
        index="specimen_id", columns="metric_label", values="value", aggfunc="first", sort=True
    )
    info = rows.groupby("specimen_id", sort=True)[[taxon, "diet"]].first()
    table = info.join(wide)
    table[taxon] = table[taxon].map(lambda t: (names or {}).get(t, t))
    table.columns.name = None
    return table.reset_index()


def phylo_diet_tables(metrics: pd.DataFrame, settings: dict, seed: int) -> dict:
    """{"phylo_diet": the comparison of every metric, "phylo_signal": each metric's
    phylogenetic signal, "phylo_taxa": the taxon means compared, "tree": the pruned
    tree (Newick; "phylogeny": as a `Phylogeny`), "dropped": {diet: taxon} left out,
    "missing": taxa not in the tree}."""
    taxon = settings.get("taxon", "genus")
    table = diet_traits(metrics, taxon, settings.get("names"))
    traits = [c for c in table.columns if c not in ("specimen_id", taxon, "diet")]
    result, _, matched = compare(
        table,
        settings["tree"],
        taxon,
        "diet",
        traits,
        permutations=settings.get("permutations", 1000),
        seed=seed,
        drop_lone_groups=True,
    )
    means = matched["means"].rename_axis(taxon).reset_index()
    return {
        "phylo_diet": result,
        "phylo_signal": result[list(SIGNAL_COLUMNS)],
        "phylo_taxa": means,
        "tree": matched["tree"],
        "phylogeny": matched["phylogeny"],
        "dropped": matched["dropped"],
        "missing": matched["missing"],
        "reason": "",
    }


def no_comparison(reason: str) -> dict:
    """`phylo_diet_tables`'s answer where the tree and the study's taxa allow no
    comparison: the tables with their columns and no row, and the reason."""
    empty = pd.DataFrame(columns=list(COLUMNS))
    return {
        "phylo_diet": empty,
        "phylo_signal": empty[list(SIGNAL_COLUMNS)],
        "phylo_taxa": pd.DataFrame(columns=["taxon"]),
        "tree": "",
        "phylogeny": None,
        "dropped": {},
        "missing": [],
        "reason": f"No diet comparison with the tree: {reason}\n",
    }
