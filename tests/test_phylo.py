"""The phylogenetic comparisons against ape, nlme and phytools (tests/data/phylo, made by
tools/phylo_reference.py), on the 10kTrees tree pruned as ape prunes it."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from dnekit.study import phylo
from dnekit.study.trees import pruned, read_tree, tree_of_taxa

DATA = Path(__file__).parent / "data"
TREE = DATA / "trees" / "10kTrees_Primates_v3_consensus.nex"


def reference() -> dict:
    values = {}
    for line in (DATA / "phylo" / "reference.tsv").read_text().splitlines()[1:]:
        case, trait, quantity, value = line.split("\t")
        values[case, trait, quantity] = float(value)
    return values


def cases() -> dict:
    """Each case's taxa (in R's order), groups and traits."""
    found: dict = {}
    for line in (DATA / "phylo" / "traits.tsv").read_text().splitlines()[1:]:
        case, taxon, group, traits = line.split("\t")
        entry = found.setdefault(case, {"taxa": [], "groups": [], "traits": {}})
        entry["taxa"].append(taxon)
        entry["groups"].append(group)
        for pair in traits.split(";"):
            name, value = pair.split("=")
            entry["traits"].setdefault(name, []).append(float(value))
    return found


REFERENCE = reference()
CASES = cases()


def case_tree(case):
    taxa = CASES[case]["taxa"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # none of these trees is worth a warning
        phylogeny, match = tree_of_taxa(TREE, taxa)
    assert not match.missing
    return phylogeny


@pytest.mark.parametrize("case", ["sim43", "genera7", "real"])
def test_the_pruned_trees_covariances_are_apes(case):
    # keep.tip of the 10kTrees tree (genera by their alphabetically first species), vcv.
    phylogeny = case_tree(case)
    covariance = phylogeny.shared_path_lengths()
    index = {taxon: k for k, taxon in enumerate(phylogeny.taxa)}
    compared = 0
    for (name, pair, quantity), value in REFERENCE.items():
        if name == case and quantity == "vcv":
            a, b = pair.split("|")
            assert covariance[index[a], index[b]] == pytest.approx(value, rel=1e-12, abs=1e-9)
            compared += 1
    n = len(phylogeny.taxa)
    assert compared == n * (n + 1) // 2


def traits_of(case):
    entry = CASES[case]
    return entry["groups"], {name: np.array(v) for name, v in entry["traits"].items()}


@pytest.mark.parametrize("case", ["sim43", "genera7", "real"])
def test_anova_pgls_and_k_are_rs(case):
    model = phylo.TreeModel.of(case_tree(case))
    groups, traits = traits_of(case)
    for trait, y in traits.items():
        ref = {q: v for (c, t, q), v in REFERENCE.items() if c == case and t == trait}
        f, p = phylo.one_way_anova(y, groups)
        assert (f, p) == pytest.approx((ref["anova_f"], ref["anova_p"]), rel=1e-8)
        brownian = phylo.pgls(model, y, groups, 1.0)
        assert (brownian.f, brownian.p) == pytest.approx(
            (ref["pgls_bm_f"], ref["pgls_bm_p"]), rel=1e-8
        )
        assert brownian.log_likelihood == pytest.approx(ref["pgls_bm_logl_ml"], rel=1e-10)
        k, _ = phylo.blomberg_k(model, y, 0, np.random.default_rng(0))
        assert k == pytest.approx(ref["blomberg_k"], rel=1e-8)


@pytest.mark.parametrize("case", ["sim43", "genera7", "real"])
def test_lambdas_are_rs_to_the_optimisers_tolerance(case):
    # R's optimize() stops within about 1e-4 of the maximum (and short of an end of the
    # interval); dnekit's search is finer and compares the ends: its likelihood is at least
    # R's, its lambda as close as R's search allows, and at R's lambda the likelihoods agree.
    model = phylo.TreeModel.of(case_tree(case))
    groups, traits = traits_of(case)
    design, _ = phylo.design_matrix(groups)
    for trait, y in traits.items():
        ref = {q: v for (c, t, q), v in REFERENCE.items() if c == case and t == trait}
        found = phylo.pagel_lambda(model, y)
        ones = np.ones((len(y), 1))
        assert model.fit(y, ones, ref["lambda"])[1] == pytest.approx(ref["lambda_logl"], rel=1e-9)
        assert found.log_likelihood >= ref["lambda_logl"] - 1e-9
        assert found.value == pytest.approx(ref["lambda"], abs=2e-3)
        assert found.log_likelihood_at_0 == pytest.approx(ref["lambda_logl0"], rel=1e-10)
        assert found.p_value == pytest.approx(ref["lambda_p"], rel=1e-3, abs=1e-6)
        fitted = phylo.pgls(model, y, groups, None)
        assert fitted.lam == pytest.approx(ref["pgls_lambda"], abs=1e-6)
        assert fitted.log_likelihood == pytest.approx(ref["pgls_lambda_logl"], rel=1e-9)
        assert (fitted.f, fitted.p) == pytest.approx(
            (ref["pgls_lambda_f"], ref["pgls_lambda_p"]), rel=1e-5
        )
        assert model.fit(y, design, ref["pgls_lambda"])[1] == pytest.approx(
            ref["pgls_lambda_logl"], rel=1e-10
        )


@pytest.mark.parametrize("case", ["sim43", "real"])
def test_independent_contrasts_are_apes(case):
    phylogeny = case_tree(case)
    _, traits = traits_of(case)
    names = list(traits)
    # A contrast's sign follows which child a program takes first (ape's and dendropy's
    # orders differ at some nodes); its size, node by node, and the regression do not.
    for trait, y in traits.items():
        count = sum(c == case and t == trait and q.startswith("pic_") for c, t, q in REFERENCE)
        expected = [REFERENCE[case, trait, f"pic_{k}"] for k in range(1, count + 1)]
        assert count == len(phylogeny.taxa) - 1
        np.testing.assert_allclose(
            np.abs(phylo.independent_contrasts(phylogeny, y)), np.abs(expected), rtol=1e-9
        )
    fit = phylo.contrast_regression(phylogeny, traits[names[0]], traits[names[1]])
    pair = f"{names[1]}~{names[0]}"
    assert (fit.slope, fit.t, fit.p) == pytest.approx(
        (REFERENCE[case, pair, "pic_slope"], REFERENCE[case, pair, "pic_t"],
         REFERENCE[case, pair, "pic_p"]), rel=1e-8,
    )  # fmt: skip


def phylogeny_of(newick, tmp_path):
    path = tmp_path / "tree.nwk"
    path.write_text(newick)
    taxa = [label.split(":")[0].strip("(") for label in newick.rstrip(";").split(",")]
    return tree_of_taxa(path, taxa)[0]


def balanced(depth, height=8.0):
    """An ultrametric balanced tree of 2**depth tips t0, t1, ..."""
    names = iter(range(2**depth))

    def clade(level):
        if level == depth:
            return f"t{next(names)}:{height / depth}"
        return f"({clade(level + 1)},{clade(level + 1)}):{height / depth}"

    return clade(0).rsplit(":", 1)[0] + ";"


GROUPS12 = ["a"] * 4 + ["b"] * 4 + ["c"] * 4


def test_a_star_tree_gives_the_ordinary_anova(tmp_path):
    star = phylogeny_of("(" + ",".join(f"t{k}:3" for k in range(12)) + ");", tmp_path)
    model = phylo.TreeModel.of(star)
    y = np.random.default_rng(3).normal(size=12) + np.repeat([0.0, 1.0, 2.0], 4)
    anova = phylo.one_way_anova(y, GROUPS12)
    for lam in (1.0, 0.3, None):
        fit = phylo.pgls(model, y, GROUPS12, lam)
        assert (fit.f, fit.p) == pytest.approx(anova, rel=1e-12)
    # Brownian simulations on a star are independent normals: the F test's own p.
    p = phylo.phylogenetic_anova(star, y, GROUPS12, 20000, np.random.default_rng(1))
    assert abs(p - anova[1]) < 4 * np.sqrt(anova[1] * (1 - anova[1]) / 20000)


def test_pgls_at_lambda_0_on_an_ultrametric_tree_is_ols(tmp_path):
    import statsmodels.api as sm

    tree = phylogeny_of(balanced(4), tmp_path)
    model = phylo.TreeModel.of(tree)
    groups = [["a", "b", "c"][k % 3] for k in range(16)]
    y = np.random.default_rng(4).normal(size=16)
    design, _ = phylo.design_matrix(groups)
    ols = sm.OLS(y, design).fit()
    fit, _ = model.fit(y, design, 0.0)
    np.testing.assert_allclose(fit.params, ols.params, rtol=1e-12, atol=1e-14)
    assert phylo.pgls(model, y, groups, 0.0).f == pytest.approx(ols.fvalue, rel=1e-12)
    assert model.max_lambda == pytest.approx(8 / 6)  # height over the deepest inner node's
    # A trait more alike among relatives than Brownian motion: the trait's own lambda may
    # pass 1 (up to maxLambda, as phylosig), the PGLS's stays in [0, 1].
    tips = np.repeat([0.0, 10.0, 20.0, 30.0], 4) + np.random.default_rng(5).normal(0, 0.01, 16)
    assert 1 < phylo.pagel_lambda(model, tips).value <= 8 / 6
    assert phylo.pgls(model, tips, groups, None).lam <= 1.0


def test_k_of_brownian_traits_averages_1_on_200_tips():
    tree = read_tree(TREE)
    labels = sorted(leaf.taxon.label for leaf in tree.leaf_node_iter())
    with pytest.warns(UserWarning, match="not ultrametric"):  # 0.04 %: 10kTrees' rounding
        phylogeny = pruned(tree, {label: label for label in labels[:200]})
    model = phylo.TreeModel.of(phylogeny)
    rng = np.random.default_rng(5)
    traits = phylo.brownian_tips(phylogeny, 400, rng)
    ks = np.array([phylo.blomberg_k(model, trait, 0, rng)[0] for trait in traits.T])
    assert abs(ks.mean() - 1) < 2.5 * ks.std() / np.sqrt(len(ks))
    # White noise has no signal: K far below 1.
    noise = rng.normal(size=(200, 50))
    assert np.mean([phylo.blomberg_k(model, y, 0, rng)[0] for y in noise.T]) < 0.2


def test_permutation_and_simulation_p_values_follow_the_seed():
    model = phylo.TreeModel.of(case_tree("sim43"))
    groups, traits = traits_of("sim43")
    y = traits["brownian"]

    def p_values(seed):
        return (
            phylo.blomberg_k(model, y, 200, np.random.default_rng(seed))[1],
            phylo.phylogenetic_anova(model.phylogeny, y, groups, 200, np.random.default_rng(seed)),
        )

    assert p_values(7) == p_values(7)
    assert p_values(7) != p_values(8)
    k, k_p = phylo.blomberg_k(model, y, 200, np.random.default_rng(7))
    assert k == pytest.approx(REFERENCE["sim43", "brownian", "blomberg_k"], rel=1e-8)
    # (1 + the shuffles reaching K) / 201: a Brownian trait's signal, few reach it.
    assert k_p < 0.05 and round(k_p * 201, 9) == round(k_p * 201)
    noise = phylo.blomberg_k(model, traits["white_noise"], 200, np.random.default_rng(7))[1]
    assert noise > 0.1
