"""Reading trees as real downloads carry them, matching their tips to taxa, pruning."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from dnekit.study.trees import (
    NotUltrametricWarning,
    SeveralTreesWarning,
    TreeError,
    match_taxa,
    pruned,
    read_tree,
    tip_labels,
    tree_of_taxa,
)

QUIRKS = Path(__file__).parent / "data" / "trees" / "quirks"
TENK = Path(__file__).parent / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"


def covariance_of(path, taxa):
    return tree_of_taxa(path, taxa)[0].shared_path_lengths()


def test_a_nexus_translate_block_quoted_labels_and_the_first_of_several_trees():
    with pytest.warns(SeveralTreesWarning, match="holds 2 trees; the first \\(consensus\\)"):
        tree = read_tree(QUIRKS / "translate_several_trees.nex")
    assert sorted(tip_labels(tree)) == [
        "Alouatta_caraya", "Ateles_paniscus", "Pithecia_pithecia", "Saimiri sciureus",
    ]  # fmt: skip
    with pytest.warns(SeveralTreesWarning):
        phylogeny, match = tree_of_taxa(
            QUIRKS / "translate_several_trees.nex",
            ["Alouatta caraya", "ateles_paniscus", "Saimiri_sciureus", "Pithecia pithecia"],
        )
    assert not match.missing and not match.unused
    np.testing.assert_array_equal(
        phylogeny.shared_path_lengths(),
        [[16, 5.5, 0, 0], [5.5, 16, 0, 0], [0, 0, 16, 4], [0, 0, 4, 16]],
    )


def test_quoted_labels_with_spaces_and_doubled_quotes():
    tree = read_tree(QUIRKS / "quoted_labels.nwk")
    assert sorted(tip_labels(tree)) == ["Alouatta caraya", "Ateles paniscus", "O'Brien's_monkey"]


def test_branch_lengths_with_exponents():
    covariance = covariance_of(QUIRKS / "exponents.nwk", ["A_a", "B_b", "C_c"])
    np.testing.assert_array_equal(covariance, [[20, 5, 0], [5, 20, 0], [0, 0, 20]])


def test_a_polytomy_keeps_its_three_children():
    phylogeny, _ = tree_of_taxa(QUIRKS / "polytomy.nwk", ["A_a", "B_b", "C_c", "D_d", "E_e"])
    covariance = phylogeny.shared_path_lengths()
    assert covariance[0, 1] == covariance[0, 2] == covariance[1, 2] == 1
    assert covariance[3, 4] == 2 and covariance[0, 3] == 0
    assert len(phylogeny.children()[phylogeny.n_tips + 1]) == 3


def test_text_after_end_is_not_the_trees():
    assert sorted(tip_labels(read_tree(QUIRKS / "text_after_end.nex"))) == ["A_a", "B_b", "C_c"]


def test_comments_in_a_newick_tree():
    covariance = covariance_of(QUIRKS / "comments.nwk", ["A_a", "B_b", "C_c"])
    np.testing.assert_array_equal(covariance, [[2, 1, 0], [1, 2, 0], [0, 0, 2]])


@pytest.mark.parametrize(
    "name, message",
    [
        ("no_lengths.nwk", "4 of the tree's 4 branches have no length"),
        ("negative_length.nwk", "negative branch lengths above B_b"),
        ("unbalanced_parentheses.nwk", "not a readable Newick tree"),
        ("missing.nwk", "cannot read the tree"),
    ],
)
def test_a_tree_that_cannot_be_used_is_an_error_naming_the_file(name, message):
    with pytest.raises(TreeError, match=message) as caught:
        read_tree(QUIRKS / name)
    assert str(QUIRKS / name) in str(caught.value)


def test_a_zero_length_tip_branch_is_an_error_naming_the_tip():
    with pytest.raises(TreeError, match="zero-length tip branches above A_a"):
        tree_of_taxa(QUIRKS / "zero_tip.nwk", ["A_a", "B_b", "C_c"])


def test_a_tree_that_is_not_ultrametric_is_warned_of():
    with pytest.warns(NotUltrametricWarning, match="differ by 50.00% of the deepest"):
        tree_of_taxa(QUIRKS / "not_ultrametric.nwk", ["A_a", "B_b", "C_c"])


def test_taxa_match_species_or_genera_and_the_rest_is_listed_by_name():
    tree = read_tree(TENK)
    match = match_taxa(tree, ["Alouatta", "Ateles paniscus", "Cercocebus atys", "Homo_sapiens"])
    assert match.tips == {
        "Alouatta": "Alouatta_belzebul",  # the genus's alphabetically first species
        "Ateles paniscus": "Ateles_paniscus",
        "Homo_sapiens": "Homo_sapiens",
    }
    assert match.missing == ["Cercocebus atys"]  # the tree's tip is Cercocebus_torquatus_atys
    assert "Alouatta_caraya" not in match.unused and "Ateles_geoffroyi" in match.unused
    assert len(match.unused) == 301 - 7 - 1 - 1


def test_pruning_joins_the_branches_of_nodes_left_with_one_child():
    # Two tips whose common ancestor is far below the root of the 10kTrees tree: the pruned
    # tree is a cherry whose covariance is 0 between them and each one's depth from it.
    tree = read_tree(TENK)
    tips = {"a": "Homo_sapiens", "b": "Pan_troglodytes_troglodytes", "c": "Lemur_catta"}
    phylogeny = pruned(tree, tips)
    covariance = phylogeny.shared_path_lengths()
    assert covariance[0, 2] == covariance[1, 2] == 0
    assert 5 < covariance[0, 1] < covariance[0, 0]
    assert phylogeny.newick.count(",") == 2 and "Homo" not in phylogeny.newick
    assert len(phylogeny.parent) == 5


def test_pruning_to_a_label_that_is_no_tip_is_an_error():
    with pytest.raises(TreeError, match="no tip Pan_troglodytes$"):
        pruned(read_tree(TENK), {"a": "Homo_sapiens", "b": "Pan_troglodytes", "c": "Lemur_catta"})


def test_fewer_than_three_taxa_in_the_tree_is_an_error():
    with pytest.raises(TreeError, match="2 of the taxa are in the tree; at least 3"):
        tree_of_taxa(TENK, ["Homo", "Pan", "Notagenus"])


def test_the_real_10ktrees_tree_needs_no_warning_for_its_rounding():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        phylogeny, _ = tree_of_taxa(TENK, ["Alouatta", "Ateles", "Saimiri", "Pithecia"])
    assert 0 < phylogeny.tip_depth_spread() < 1e-6
