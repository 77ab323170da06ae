"""Diet comparisons that know the tree: for every trait of a table, the ordinary ANOVA of
taxon means beside PGLS (Brownian motion and Pagel's lambda), the trait's phylogenetic
signal (lambda, Blomberg's K) and Garland et al.'s phylogenetic ANOVA (`dnekit compare`, the
study's results/phylo_diet.csv).

Every method works on taxon means: a taxon's value is the mean of its specimens, its group
the one group all of them share. The models, as the columns name them:

- anova: trait ~ group by ordinary least squares, the taxa independent (F test of group);
- pgls_bm: trait ~ group by GLS with the tree's Brownian covariance (nlme's corBrownian);
- lambda: Pagel's lambda of the trait alone by maximum likelihood (phytools' phylosig),
  lambda_p the likelihood-ratio test against lambda = 0;
- pgls_lambda: trait ~ group by GLS at the lambda of largest likelihood of that model;
- blomberg_k: Blomberg's K, blomberg_k_p its p-value over the values shuffled on the tips;
- phylo_anova_p: the ordinary F against Fs of traits simulated by Brownian motion on the
  tree (Garland et al. 1993; phytools' phylANOVA).
"""

from __future__ import annotations

import warnings
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import DnekitError
from . import phylo
from .trees import TreeError, tree_of_taxa

COLUMNS = (
    "trait", "n_taxa", "n_specimens", "n_groups", "anova_f", "anova_p", "pgls_bm_f",
    "pgls_bm_p", "lambda", "lambda_logl", "lambda_p", "pgls_lambda", "pgls_lambda_logl",
    "pgls_lambda_f", "pgls_lambda_p", "blomberg_k", "blomberg_k_p", "phylo_anova_p",
)  # fmt: skip
# Each method's model, written beside its numbers (the run record, results/phylo_diet.md).
MODELS = {
    "anova": "trait ~ group by ordinary least squares over taxon means, the taxa independent; "
    "F test of group",
    "pgls_bm": "trait ~ group by GLS with the tree's Brownian covariance (shared path lengths); "
    "F test of group",
    "lambda": "Pagel's lambda of the trait alone by maximum likelihood on [0, maxLambda]; "
    "likelihood-ratio test against lambda = 0 (1 df)",
    "pgls_lambda": "trait ~ group by GLS at the lambda (in [0, 1]) of largest likelihood of "
    "that model; F test of group at it",
    "blomberg_k": "Blomberg's K; p = (1 + shuffles of the values over the tips with K at "
    "least the observed) / (1 + shuffles)",
    "phylo_anova": "Garland et al. (1993): the ordinary F against the Fs of traits simulated "
    "by Brownian motion on the tree; p = (1 + simulations reaching it) / (1 + simulations)",
}
UNKNOWN = "unknown"
PAIR_COLUMNS = ("trait_x", "trait_y", "n_contrasts", "pic_slope", "pic_r", "pic_t", "pic_p")


class CompareError(DnekitError, ValueError):
    """A comparison that cannot be made; the message names the problem and the taxa."""


def _names(items, limit: int = 8) -> str:
    items = [str(i) for i in items]
    return ", ".join(items[:limit]) + (
        f" and {len(items) - limit} more" if len(items) > limit else ""
    )


def taxon_means(table: pd.DataFrame, taxon: str, group: str, traits) -> pd.DataFrame:
    """One row a taxon: its group, its number of specimens and the mean of each trait."""
    for column in (taxon, group):
        if column not in table.columns:
            raise CompareError(
                f"the table has no column {column!r} (it has {_names(table.columns)})"
            )
    blank = table[taxon].isna() | (table[taxon].astype(str).str.strip() == "")
    if blank.any():
        raise CompareError(f"rows {_names(np.flatnonzero(blank) + 1)} have no {taxon}")
    groups = table.groupby(taxon, sort=False)[group].agg(lambda g: sorted(set(map(str, g))))
    mixed = [f"{t} ({' and '.join(g)})" for t, g in groups.items() if len(g) > 1]
    if mixed:
        raise CompareError(f"taxa whose specimens are in different {group} groups: {_names(mixed)}")
    for trait in traits:
        missing = table.loc[table[trait].isna(), taxon]
        if len(missing):
            raise CompareError(
                f"{trait} is missing (NaN) for taxa {_names(dict.fromkeys(missing))}"
            )
    means = table.groupby(taxon, sort=False)[list(traits)].mean()
    means.insert(0, "n_specimens", table.groupby(taxon, sort=False).size())
    means.insert(0, group, groups.map(lambda g: g[0]))
    return means


def _read_table(path) -> pd.DataFrame:
    path = Path(path)
    tab = path.suffix.lower() in (".tsv", ".tab", ".txt")
    try:
        return pd.read_csv(path, sep="\t" if tab else ",", encoding="utf-8")
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise CompareError(f"{path}: cannot read the table: {error}") from None


def read_trait_table(path, sheet=None) -> pd.DataFrame:
    """A table of traits (CSV, or tab-separated for .tsv): a `dnekit metrics` table joined,
    with `sheet`, to a sample sheet (its `file` to the sheet's `path`, as written or by file
    name), or any table with a taxon and a group column."""
    table = _read_table(path)
    if sheet is None:
        return table
    from .sheet import read_sample_sheet

    rows = read_sample_sheet(sheet, files_must_exist=False)
    if "file" not in table.columns:
        raise CompareError(f"{path}: has no `file` column to join the sample sheet {sheet} by")
    by_path = {str(p): k for k, p in enumerate(rows["path"])}
    names = [Path(str(p)).name for p in rows["path"]]
    by_name = {n: k for k, n in enumerate(names) if names.count(n) == 1}
    found = [by_path.get(str(f), by_name.get(Path(str(f)).name)) for f in table["file"]]
    lost = [str(f) for f, k in zip(table["file"], found, strict=True) if k is None]
    if lost:
        raise CompareError(f"{path}: files not in the sample sheet {sheet}: {_names(lost)}")
    joined = rows.iloc[found].reset_index(drop=True).drop(columns=["path"])
    extra = [c for c in joined.columns if c not in table.columns]
    return pd.concat([table.reset_index(drop=True), joined[extra]], axis=1)


def numeric_traits(table: pd.DataFrame, exclude) -> list[str]:
    """The table's numeric columns other than the excluded and those with no value at all
    (a column of reasons, such as `alpha_stop`, left empty on every row, reads as NaN):
    what is compared by default."""
    return [
        c for c in table.columns
        if c not in exclude and pd.api.types.is_numeric_dtype(table[c]) and table[c].notna().any()
        and not pd.api.types.is_bool_dtype(table[c])
    ]  # fmt: skip


def _check_groups(means: pd.DataFrame, group: str) -> None:
    sizes = means.groupby(group).size()
    if len(sizes) == 0:
        raise CompareError(f"no taxon with a {group} is in the tree")
    if len(sizes) < 2:
        raise CompareError(f"every taxon in the tree is in one {group} group ({sizes.index[0]})")
    alone = [f"{g} ({means.index[means[group] == g][0]})" for g, n in sizes.items() if n < 2]
    if alone:
        raise CompareError(
            f"{group} groups with one taxon in the tree cannot be compared: {_names(alone)}"
        )
    if len(means) - len(sizes) < 1:
        raise CompareError(f"{len(means)} taxa in {len(sizes)} groups leave no residual")


def compare(
    table: pd.DataFrame,
    tree_path,
    taxon: str,
    group: str,
    traits=None,
    permutations: int = 1000,
    seed: int = 0,
    drop_lone_groups: bool = False,
) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """The comparison table (one row a trait, `COLUMNS`), the contrasts of every pair of
    traits (`PAIR_COLUMNS`) and what was matched ({"missing": taxa of the table that the
    tree lacks, "unused": tips without specimens, "taxa": those compared, "tree": the
    pruned tree in Newick and as a `Phylogeny`, "means": the taxon means compared,
    "constant": the columns of one value left out when `traits` is not given,
    "dropped": {group: taxon} of the groups of one taxon, left out with
    `drop_lone_groups`, which are otherwise an error})."""
    if group not in table.columns:
        raise CompareError(f"the table has no column {group!r} (it has {_names(table.columns)})")
    # A specimen of unknown group (a fossil's diet) is not in the comparison.
    text = table[group].astype(str).str.strip()
    table = table[table[group].notna() & (text != "") & (text.str.casefold() != UNKNOWN)]
    chosen = bool(traits)
    traits = list(traits) if traits else numeric_traits(table, {taxon, group})
    unknown = [t for t in traits if t not in table.columns]
    if unknown:
        raise CompareError(f"no trait column {_names(unknown)} in the table")
    if not traits:
        raise CompareError("the table has no numeric column to compare")
    means = taxon_means(table, taxon, group, traits)
    try:
        phylogeny, match = tree_of_taxa(tree_path, list(means.index))
    except TreeError as error:
        raise CompareError(str(error)) from None
    means = means.loc[list(phylogeny.taxa)]
    dropped = {}
    if drop_lone_groups:
        sizes = means.groupby(group).size()
        lone = means[means[group].isin(sizes.index[sizes == 1])]
        dropped = dict(zip(lone[group], lone.index, strict=True))
        if dropped:
            kept = [t for t in phylogeny.taxa if t not in lone.index]
            phylogeny, _ = tree_of_taxa(tree_path, kept)
            means = means.loc[list(phylogeny.taxa)]
    _check_groups(means, group)
    constant = [t for t in traits if np.ptp(means[t].to_numpy(dtype=float)) == 0]
    if constant and (chosen or len(constant) == len(traits)):
        raise CompareError(f"traits with one value over every taxon: {_names(constant)}")
    # By default every numeric column is a trait but those of one value (counts, settings).
    traits = [t for t in traits if t not in constant]
    model = phylo.TreeModel.of(phylogeny)
    groups = list(means[group])
    rows = [
        _row(model, trait, means[trait].to_numpy(dtype=float), groups, permutations, seed)
        for trait in traits
    ]
    for row in rows:
        row["n_specimens"] = int(means["n_specimens"].sum())
    pairs = _pairs(phylogeny, means, traits)
    matched = {
        "missing": match.missing,
        "unused": match.unused,
        "taxa": list(phylogeny.taxa),
        "tree": phylogeny.newick,
        "dropped": dropped,
        "constant": constant,
        "means": means,
        "phylogeny": phylogeny,
    }
    return (
        pd.DataFrame(rows, columns=list(COLUMNS)),
        pd.DataFrame(pairs, columns=PAIR_COLUMNS),
        matched,
    )


def _row(model, trait, y, groups, permutations, seed) -> dict:
    # Each trait its own streams, by its name: adding or dropping a trait changes no other
    # trait's p-values.
    key = zlib.crc32(str(trait).encode())
    k_rng, anova_rng = (np.random.default_rng([seed, key, part]) for part in (0, 1))
    anova_f, anova_p = phylo.one_way_anova(y, groups)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        brownian = phylo.pgls(model, y, groups, 1.0)
        fitted = phylo.pgls(model, y, groups, None)
        signal = phylo.pagel_lambda(model, y)
    k, k_p = phylo.blomberg_k(model, y, permutations, k_rng)
    return {
        "trait": trait, "n_taxa": model.n, "n_groups": len(set(groups)),
        "anova_f": anova_f, "anova_p": anova_p, "pgls_bm_f": brownian.f, "pgls_bm_p": brownian.p,
        "lambda": signal.value, "lambda_logl": signal.log_likelihood, "lambda_p": signal.p_value,
        "pgls_lambda": fitted.lam, "pgls_lambda_logl": fitted.log_likelihood,
        "pgls_lambda_f": fitted.f, "pgls_lambda_p": fitted.p, "blomberg_k": k,
        "blomberg_k_p": k_p,
        "phylo_anova_p": phylo.phylogenetic_anova(
            model.phylogeny, y, groups, permutations, anova_rng
        ),
    }  # fmt: skip


def _pairs(phylogeny, means: pd.DataFrame, traits) -> list[dict]:
    contrasts = {
        t: phylo.independent_contrasts(phylogeny, means[t].to_numpy(dtype=float)) for t in traits
    }
    rows = []
    for a, x in enumerate(traits):
        for y in traits[a + 1 :]:
            fit = phylo.contrasts_regression(contrasts[x], contrasts[y])
            values = (x, y, fit.n_contrasts, fit.slope, fit.r, fit.t, fit.p)
            rows.append(dict(zip(PAIR_COLUMNS, values, strict=True)))
    return rows
