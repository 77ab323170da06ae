"""The `dnekit compare` command's arguments (its action: `actions.run_compare`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import options


def permutations(text: str) -> int:
    value = int(text)
    if not 0 <= value <= 10**6:
        raise argparse.ArgumentTypeError(f"a number of permutations from 0 to 1000000, got {value}")
    return value


def compare_command(commands, common) -> None:
    """compare: diet (or any group) effects with the phylogeny."""
    compare = commands.add_parser(
        "compare",
        help="group (diet) effects with the phylogeny: PGLS, Pagel's lambda, Blomberg's K",
        description="Compare groups (diets) over taxon means with a tree: for every trait the "
        "ordinary one-way ANOVA (taxa independent) beside PGLS of trait ~ group under "
        "Brownian motion and at the maximum-likelihood Pagel's lambda (GLS with the tree's "
        "covariance, F test of the group), the trait's phylogenetic signal (Pagel's lambda by "
        "maximum likelihood with its likelihood-ratio test against 0; Blomberg's K with a "
        "permutation p-value) and Garland et al.'s (1993) phylogenetic ANOVA by Brownian "
        "simulation. One row a trait; --contrasts adds Felsenstein's independent contrasts "
        "of every pair of traits.",
    )
    compare.add_argument(
        "table",
        type=Path,
        metavar="TABLE",
        help="CSV (or .tsv) with a taxon column, a group column and numeric traits: a "
        "`dnekit metrics` table with --sheet, or any table",
    )
    compare.add_argument("--tree", type=Path, required=True, help="Newick or Nexus tree")
    compare.add_argument(
        "--taxon",
        required=True,
        help="the column whose values are the tree's tips (species, spaces or underscores) "
        "or genera of its tips",
    )
    compare.add_argument("--group", required=True, help="the column of groups (diet)")
    compare.add_argument("--traits", help="comma-separated columns (default: every numeric column)")
    compare.add_argument(
        "--sheet",
        type=Path,
        help="a sample sheet (TSV) joined to TABLE: TABLE's `file` to the sheet's `path` "
        "(or the file names), adding the sheet's columns",
    )
    compare.add_argument(
        "--permutations",
        type=permutations,
        default=1000,
        help="permutations for K and Brownian simulations for the phylogenetic ANOVA "
        "(default 1000; 0: no p-values of these)",
    )
    compare.add_argument("--seed", type=options.seed, default=0, help="default 0")
    compare.add_argument("--output", "-o", type=Path, required=True, help="CSV to write")
    compare.add_argument("--contrasts", type=Path, help="also a CSV of every pair's contrasts")
    compare.add_argument(
        "--record", type=Path, metavar="FILE", help="also a run record (JSON), as `metrics`"
    )
    compare.set_defaults(action="run_compare")
