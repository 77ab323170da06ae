"""Phylogenies for the diet comparisons: a tree read from Newick or Nexus (dendropy), its
tips matched to the taxa of a table, pruned to those measured, as arrays.

A `Phylogeny` is the pruned tree as arrays (each node's parent and the length of the branch
above it, tips first), which is what the comparative methods need: the Brownian covariance
(`shared_path_lengths`), the independent contrasts and the simulations walk them.

Tips are matched to taxa with spaces and underscores alike and case ignored: a taxon is a tip
itself (a species, `Alouatta_palliata` or `Alouatta palliata`) or, where no tip is that
taxon, the genus of tips named `Genus_species...`; a genus is then represented by its
alphabetically first species in the tree, which gives the same covariances between genera
as any other of its species wherever the genus is one clade apart from the other genera
measured (checked; a genus that is not is warned of by name).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DnekitError

# Tip depths differing by more than this share of the tree's height: not ultrametric.
ULTRAMETRIC_TOLERANCE = 1e-6


class TreeError(DnekitError, ValueError):
    """A tree that cannot be used; the message names the file and the problem."""


class TreeWarning(UserWarning):
    """Something about a tree that a user should know but that does not stop the analysis."""


class NotUltrametricWarning(TreeWarning):
    """The tips are not all at one distance from the root."""


class NotMonophyleticWarning(TreeWarning):
    """A genus whose species are not one clade apart from the other genera measured."""


class SeveralTreesWarning(TreeWarning):
    """A file of several trees: the first is used."""


def taxon_key(name: str) -> str:
    """A taxon's name as tips are matched: spaces and underscores alike, case ignored.

    >>> taxon_key(" Alouatta palliata") == taxon_key("alouatta_Palliata")
    True
    """
    return "_".join(str(name).replace("_", " ").split()).casefold()


def read_tree(path):
    """The (first) tree of a Newick or Nexus file, as a dendropy Tree, its labels as written
    (underscores kept). Nexus is told by its `#NEXUS` line; a translate block, comments,
    quoted labels, polytomies and text after the last `END;` are read as phylogenetics
    programs read them."""
    import dendropy

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise TreeError(f"{path}: cannot read the tree: {error}") from None
    nexus = text.lstrip().upper().startswith("#NEXUS")
    if nexus:  # what follows the last END; (a web server's message, say) is not the tree's
        end = text.upper().rfind("END;")
        text = text[: end + 4] if end >= 0 else text
    try:
        trees = dendropy.TreeList.get(
            data=text, schema="nexus" if nexus else "newick", preserve_underscores=True
        )
    except Exception as error:  # dendropy's parse errors name the line and column
        kind = "Nexus" if nexus else "Newick"
        raise TreeError(f"{path}: not a readable {kind} tree: {error}") from None
    if not len(trees):
        raise TreeError(f"{path}: holds no tree")
    if len(trees) > 1:
        label = trees[0].label or "1"
        warnings.warn(
            f"{path}: holds {len(trees)} trees; the first ({label}) is used",
            SeveralTreesWarning,
            stacklevel=2,
        )
    tree = trees[0]
    tree.is_rooted = True  # as written: the comparative methods read it from its root
    _check_lengths(tree, path)
    return tree


def _check_lengths(tree, path) -> None:
    edges = [node.edge for node in tree.preorder_node_iter() if node.parent_node is not None]
    missing = sum(edge.length is None for edge in edges)
    if missing:
        raise TreeError(
            f"{path}: {missing} of the tree's {len(edges)} branches have no length "
            "(comparative methods need branch lengths, such as a dated tree's)"
        )
    negative = sorted(
        _label(edge.head_node) for edge in edges if edge.length is not None and edge.length < 0
    )
    if negative:
        raise TreeError(f"{path}: negative branch lengths above {', '.join(negative[:10])}")


def _label(node) -> str:
    if node.taxon is not None:
        return node.taxon.label
    return "the clade of " + ", ".join(sorted(leaf.taxon.label for leaf in node.leaf_iter())[:3])


def tip_labels(tree) -> list[str]:
    return [leaf.taxon.label for leaf in tree.leaf_node_iter()]


@dataclass(frozen=True)
class TaxonMatch:
    """Which tip stands for each taxon, the taxa no tip matches and the tips left over."""

    tips: dict[str, str]  # taxon -> tip label
    missing: list[str]  # taxa of the table that the tree lacks
    unused: list[str]  # tips of the tree that no taxon matched


def match_taxa(tree, taxa) -> TaxonMatch:
    """Each taxon's tip: itself (a species), or its genus's alphabetically first species."""
    labels = tip_labels(tree)
    by_key = {taxon_key(label): label for label in labels}
    by_genus: dict[str, list[str]] = {}
    for label in labels:
        by_genus.setdefault(taxon_key(label).split("_")[0], []).append(label)
    tips, missing, used = {}, [], set()
    for taxon in dict.fromkeys(taxa):
        key = taxon_key(taxon)
        if key in by_key:
            tips[taxon] = by_key[key]
            used.add(by_key[key])
        elif "_" not in key and key in by_genus:
            tips[taxon] = sorted(by_genus[key])[0]
            used.update(by_genus[key])
        else:
            missing.append(taxon)
    _check_genera(tree, tips, by_genus)
    return TaxonMatch(tips, missing, [label for label in labels if label not in used])


def _check_genera(tree, tips: dict[str, str], by_genus: dict[str, list[str]]) -> None:
    """Warn of a genus (matched through its species) whose clade holds a tip of another
    genus measured: its covariances then depend on which species stands for it."""
    genus_of = {tip: taxon for taxon, tip in tips.items()}
    measured = {taxon_key(label).split("_")[0]: taxon for label, taxon in genus_of.items()}
    for taxon, tip in tips.items():
        key = taxon_key(taxon)
        if "_" in key or taxon_key(tip) == key:
            continue
        clade = tree.mrca(taxon_labels=by_genus[key])
        intruders = sorted(
            {
                measured[g]
                for leaf in clade.leaf_iter()
                if (g := taxon_key(leaf.taxon.label).split("_")[0]) != key and g in measured
            }
        )
        if intruders:
            warnings.warn(
                f"genus {taxon} is not one clade apart from {', '.join(intruders)} in the tree; "
                f"{tip} stands for it",
                NotMonophyleticWarning,
                stacklevel=3,
            )


@dataclass(frozen=True)
class Phylogeny:
    """A rooted tree as arrays: nodes 0..n_tips-1 are the tips (in `taxa`'s order), then the
    inner nodes in preorder (the root is n_tips); `parent[i]` is the node above node i
    (-1 for the root) and `length[i]` the branch between them."""

    taxa: tuple[str, ...]
    parent: np.ndarray
    length: np.ndarray
    newick: str

    @property
    def n_tips(self) -> int:
        return len(self.taxa)

    def depths(self) -> np.ndarray:
        """Each node's distance from the root (the sums root to tip, the same bits always)."""
        depth = np.zeros(len(self.parent))
        # Inner nodes are numbered in preorder, so a parent's depth is known before its own.
        for node in [*range(self.n_tips + 1, len(self.parent)), *range(self.n_tips)]:
            depth[node] = depth[self.parent[node]] + self.length[node]
        return depth

    def children(self) -> list[list[int]]:
        kids: list[list[int]] = [[] for _ in self.parent]
        for node, up in enumerate(self.parent):
            if up >= 0:
                kids[up].append(node)
        return kids

    def shared_path_lengths(self) -> np.ndarray:
        """The Brownian covariance of the tips at unit rate: for two tips the distance from
        the root to their last common ancestor, for one its depth (ape's `vcv`)."""
        depth = self.depths()
        kids = self.children()
        below = _tips_below(self, kids)
        n = self.n_tips
        covariance = np.zeros((n, n))
        for node in range(n, len(self.parent)):
            groups = [below[child] for child in kids[node]]
            for a in range(len(groups)):
                for b in range(a + 1, len(groups)):
                    covariance[np.ix_(groups[a], groups[b])] = depth[node]
                    covariance[np.ix_(groups[b], groups[a])] = depth[node]
        covariance[np.diag_indices(n)] = depth[:n]
        return covariance

    def tip_depth_spread(self) -> float:
        """(deepest - shallowest tip) / deepest: 0 for an ultrametric tree."""
        depth = self.depths()[: self.n_tips]
        return float((depth.max() - depth.min()) / depth.max())


def _tips_below(phylogeny: Phylogeny, kids: list[list[int]]) -> list[np.ndarray]:
    below: list[list[int]] = [[t] for t in range(phylogeny.n_tips)]
    below += [[] for _ in range(phylogeny.n_tips, len(phylogeny.parent))]
    for node in range(len(phylogeny.parent) - 1, phylogeny.n_tips - 1, -1):  # children first
        below[node] = [t for child in kids[node] for t in below[child]]
    return [np.array(b, dtype=np.int64) for b in below]


def pruned(tree, tips: dict[str, str], source="the tree") -> Phylogeny:
    """The tree cut down to the given tips (taxon -> tip label), renamed to their taxa, with
    the nodes left with one child removed and their branches joined (ape's `keep.tip`)."""
    import dendropy

    if len(tips) < 3:
        raise TreeError(f"{source}: {len(tips)} of the taxa are in the tree; at least 3 are needed")
    absent = sorted(set(tips.values()) - set(tip_labels(tree)))
    if absent:
        raise TreeError(f"{source}: no tip {', '.join(absent)}")
    copy = dendropy.Tree(tree)
    copy.retain_taxa_with_labels(list(tips.values()), suppress_unifurcations=True)
    if copy.seed_node.num_child_nodes() == 1:  # a root left with one child: drop its branch
        copy.reroot_at_node(copy.seed_node.child_nodes()[0], suppress_unifurcations=True)
    taxon_of = {tip: taxon for taxon, tip in tips.items()}
    order = list(tips)
    index = {taxon: k for k, taxon in enumerate(order)}
    inner = [node for node in copy.preorder_node_iter() if not node.is_leaf()]
    number = {id(node): len(order) + k for k, node in enumerate(inner)}
    for leaf in copy.leaf_node_iter():
        number[id(leaf)] = index[taxon_of[leaf.taxon.label]]
    parent = np.full(len(order) + len(inner), -1, dtype=np.int64)
    length = np.zeros(len(parent))
    for node in copy.preorder_node_iter():
        if node.parent_node is not None:
            parent[number[id(node)]] = number[id(node.parent_node)]
            length[number[id(node)]] = node.edge.length
    for leaf in copy.leaf_node_iter():
        leaf.taxon.label = taxon_of[leaf.taxon.label]
    copy.seed_node.edge.length = None  # the branch above the root is no one's (keep.tip)
    newick = copy.as_string(schema="newick", suppress_rooting=True).strip()
    phylogeny = Phylogeny(tuple(order), parent, length, newick)
    _check_tips(phylogeny, source)
    return phylogeny


def _check_tips(phylogeny: Phylogeny, source) -> None:
    zero = [k for k in range(phylogeny.n_tips) if phylogeny.length[k] <= 0]
    if zero:
        names = ", ".join(phylogeny.taxa[k] for k in zero)
        raise TreeError(
            f"{source}: zero-length tip branches above {names} (their values would have to be "
            "their ancestors': give each tip a positive length)"
        )
    spread = phylogeny.tip_depth_spread()
    if spread > ULTRAMETRIC_TOLERANCE:
        warnings.warn(
            f"{source}: not ultrametric (the tips' distances from the root differ by "
            f"{spread:.2%} of the deepest); the methods treat it as it is",
            NotUltrametricWarning,
            stacklevel=3,
        )


def tree_of_taxa(path, taxa) -> tuple[Phylogeny, TaxonMatch]:
    """The tree of a file, pruned to the taxa of a table that it holds, and the match."""
    tree = read_tree(path)
    match = match_taxa(tree, taxa)
    if not match.tips:
        sample = ", ".join(str(t) for t in list(dict.fromkeys(taxa))[:5])
        raise TreeError(
            f"{path}: no taxon of the table is a tip (or a genus of tips) of the tree "
            f"(the table's: {sample}; the tree's: {', '.join(tip_labels(tree)[:5])})"
        )
    return pruned(tree, match.tips, source=path), match
