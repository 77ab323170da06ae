"""How many taxa the phylogenetic comparisons need (docs/phylogeny.md, "How many taxa"):
power and false-positive rates measured on simulated traits on the 10kTrees tree.

    ./run python tools/phylo_power.py [REPLICATES]

For each number of taxa (species taken evenly from the 10kTrees consensus tree, sorted by
name), three diets assigned by clade (the tips cut into three runs of the tree's order, so
that close relatives share a diet, as in real samples): traits simulated by Brownian motion
on the tree, with no diet effect (the false-positive rate of each test at p < 0.05) and with
one diet shifted by one standard deviation of the tips (the power). Then the power of
Blomberg's K (199 shuffles) and of the likelihood-ratio test of lambda to find the Brownian
signal itself, and of each against white noise. Seeded: the same numbers every run.
"""

import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / "tests" / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"
SIZES = (6, 10, 20, 40, 80)


def sample_tree(n):
    from dnekit.study.phylo import TreeModel
    from dnekit.study.phylo_plots import tip_positions
    from dnekit.study.trees import pruned, read_tree, tip_labels

    tree = read_tree(TREE)
    labels = sorted(tip_labels(tree))
    chosen = [labels[int(k)] for k in np.linspace(0, len(labels) - 1, n)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        phylogeny = pruned(tree, {label: label for label in chosen})
    # Diets by clade: the tips in the drawn tree's order, cut in three runs.
    order = np.argsort(tip_positions(phylogeny)[:n], kind="stable")
    diets = np.empty(n, dtype=object)
    for k, part in enumerate(np.array_split(order, 3)):
        diets[part] = "abc"[k]
    return phylogeny, TreeModel.of(phylogeny), list(diets)


def rates(n, replicates, rng):
    from dnekit.study import phylo

    phylogeny, model, diets = sample_tree(n)
    shift = np.array([d == "a" for d in diets], dtype=float)
    counts = dict.fromkeys(
        ("anova_null", "pgls_null", "phylo_anova_null", "anova_power", "pgls_power",
         "k_power", "lambda_power", "k_noise", "lambda_noise"), 0,
    )  # fmt: skip
    for _ in range(replicates):
        y = phylo.brownian_tips(phylogeny, 1, rng)[:, 0]
        y /= y.std() or 1.0
        counts["anova_null"] += phylo.one_way_anova(y, diets)[1] < 0.05
        counts["pgls_null"] += phylo.pgls(model, y, diets, 1.0).p < 0.05
        counts["phylo_anova_null"] += phylo.phylogenetic_anova(phylogeny, y, diets, 199, rng) < 0.05
        shifted = y + shift
        counts["anova_power"] += phylo.one_way_anova(shifted, diets)[1] < 0.05
        counts["pgls_power"] += phylo.pgls(model, shifted, diets, 1.0).p < 0.05
        counts["k_power"] += phylo.blomberg_k(model, y, 199, rng)[1] < 0.05
        counts["lambda_power"] += phylo.pagel_lambda(model, y).p_value < 0.05
        noise = rng.normal(size=n)
        counts["k_noise"] += phylo.blomberg_k(model, noise, 199, rng)[1] < 0.05
        counts["lambda_noise"] += phylo.pagel_lambda(model, noise).p_value < 0.05
    return {key: value / replicates for key, value in counts.items()}


def main():
    replicates = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    rng = np.random.default_rng(20261224)
    keys = None
    for n in SIZES:
        found = rates(n, replicates, rng)
        if keys is None:
            keys = list(found)
            print("| taxa | " + " | ".join(keys) + " |")
            print("|---" * (len(keys) + 1) + "|")
        print(f"| {n} | " + " | ".join(f"{found[k]:.2f}" for k in keys) + " |", flush=True)


if __name__ == "__main__":
    main()
