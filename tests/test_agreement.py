"""Between-protocol agreement: the intraclass correlations on cases with known answers, the
protocols experiment's rows, and its tables on constructed rows."""

import numpy as np
import pandas as pd
import pytest

from conftest import data_mesh
from dnekit.errors import ParameterError
from dnekit.mesh.formats import load_mesh
from dnekit.prep.protocols import apply_protocol
from dnekit.study import agreement
from dnekit.study.experiments import EXPERIMENTS, Context, measure

# Shrout & Fleiss (1979), Table 2: six targets, four judges; their Table 4 gives the
# mean squares (between targets 11.24, between judges 32.49, residual 1.02) and
# ICC(2,1) = 0.29, ICC(3,1) = 0.71.
SHROUT_FLEISS = [
    [9, 2, 5, 8],
    [6, 1, 3, 2],
    [8, 4, 6, 8],
    [7, 1, 2, 6],
    [10, 5, 6, 9],
    [6, 2, 4, 7],
]


def test_icc_of_shrout_and_fleiss_judges():
    icc_agreement, icc_consistency = agreement.intraclass_correlation(SHROUT_FLEISS)
    bms, jms, ems, n, k = 11.24, 32.49, 1.02, 6, 4
    published_agreement = (bms - ems) / (bms + (k - 1) * ems + k * (jms - ems) / n)
    published_consistency = (bms - ems) / (bms + (k - 1) * ems)
    # The published mean squares have two decimals: agreement to their rounding.
    assert icc_agreement == pytest.approx(published_agreement, abs=2e-3)
    assert icc_consistency == pytest.approx(published_consistency, abs=2e-3)
    assert round(icc_agreement, 2) == 0.29 and round(icc_consistency, 2) == 0.71


def test_icc_of_targets_shifted_by_each_rater():
    # x_ij = a_i + b_j, no error: the order and spacing survive (consistency 1) and the
    # agreement is var(a) / (var(a) + var(b)).
    a = np.array([1.0, 4.0, 2.0, 8.0, 5.0])
    b = np.array([0.0, 3.0, -1.0])
    icc_agreement, icc_consistency = agreement.intraclass_correlation(a[:, None] + b[None, :])
    assert icc_consistency == pytest.approx(1.0, abs=1e-14)
    expected = a.var(ddof=1) / (a.var(ddof=1) + b.var(ddof=1))
    assert icc_agreement == pytest.approx(expected, rel=1e-13)


def test_icc_of_a_reversed_ranking_is_minus_one():
    a = np.array([1.0, 2.0, 3.0, 4.0])
    _, icc_consistency = agreement.intraclass_correlation(np.column_stack([a, -a]))
    assert icc_consistency == pytest.approx(-1.0, abs=1e-14)


def test_icc_refuses_too_small_or_missing_tables():
    with pytest.raises(ParameterError, match="at least two targets and two raters"):
        agreement.intraclass_correlation([[1.0, 2.0]])
    with pytest.raises(ParameterError, match="finite"):
        agreement.intraclass_correlation([[1.0, np.nan], [2.0, 3.0]])


def constructed_rows() -> pd.DataFrame:
    """Eight specimens of two diets (clearly apart under the reference), three protocols:
    ``scaled`` multiplies every value by 1.1 (same conclusion, ranking kept), ``mixed``
    brings the diets together (the ANOVA no longer significant)."""
    reference = np.array([1.0, 1.1, 1.2, 1.05, 3.0, 3.2, 3.1, 2.9])
    diets = ["folivore"] * 4 + ["insectivore"] * 4
    mixed = np.array([1.0, 3.0, 1.2, 3.1, 2.9, 1.1, 3.2, 1.05])
    rows = []
    for protocol, values in (("ref", reference), ("scaled", 1.1 * reference), ("mixed", mixed)):
        for k, (value, diet) in enumerate(zip(values, diets, strict=True)):
            rows.append(
                {
                    "specimen_id": f"s{k}",
                    "experiment": "protocols",
                    "variant": protocol,
                    "replicate": 0,
                    "metric": "dne",
                    "bandwidth": np.nan,
                    "value": value,
                    "diet": diet,
                }
            )
    return pd.DataFrame(rows)


def test_protocol_agreement_on_constructed_rows():
    table = agreement.protocol_agreement(constructed_rows(), "ref").set_index("protocol")
    assert list(table.index) == ["all", "mixed", "scaled"]
    scaled = table.loc["scaled"]
    assert scaled.mean_ratio == pytest.approx(1.1, rel=1e-14)
    assert scaled.spearman == pytest.approx(1.0, abs=1e-14)
    # The pair (v, 1.1 v) has the same CV for every specimen: 0.1 / sqrt(2) / 1.05.
    assert scaled.cv == pytest.approx(0.1 / np.sqrt(2) / 1.05, rel=1e-12)
    assert scaled.max_cv == pytest.approx(scaled.cv, rel=1e-12)
    assert scaled.icc_consistency > 0.99 > scaled.icc_agreement
    assert table.loc["mixed"].icc_consistency < 0.1
    assert table.loc["all"].compared_with == "all" and np.isnan(table.loc["all"].spearman)


def test_protocol_diet_flags_the_changed_conclusion():
    diet = agreement.protocol_diet(constructed_rows(), "ref").set_index("protocol")
    assert bool(diet.loc["ref"].anova_significant) and bool(diet.loc["scaled"].anova_significant)
    assert not bool(diet.loc["mixed"].anova_significant)
    assert diet.loc["ref"].tukey_pairs_differ == "Fo-I" == diet.loc["scaled"].tukey_pairs_differ
    assert list(diet.conclusion_changes) == [True, False, False]  # mixed, ref, scaled
    assert diet.loc["mixed"].change == "ANOVA not significant; Tukey no longer Fo-I"
    assert agreement.dependent_metrics(diet.reset_index()) == ["dne"]
    line = agreement.dependence_lines(diet.reset_index())[0]
    assert "depends on the protocol** for 1 of 1 metrics: dne (mixed)" in line


def test_protocol_cv_is_each_specimens_spread_over_the_protocols():
    rows = constructed_rows()
    cv = agreement.protocol_cv(rows, "ref").set_index("specimen_id")
    values = rows[rows.specimen_id == "s1"].set_index("variant").value
    expected = values.std(ddof=1) / values.mean()
    assert cv.loc["s1"].cv == pytest.approx(expected, rel=1e-14)
    assert cv.loc["s1"].max_percent_change_from_reference == pytest.approx(
        100 * (3.0 / 1.1 - 1), rel=1e-14
    )
    # A change is its size, either way: s5's farthest protocol (mixed, 1.1) lies below its
    # reference (3.2), further than scaled's 10 % above it.
    assert cv.loc["s5"].max_percent_change_from_reference == pytest.approx(
        100 * (1 - 1.1 / 3.2), rel=1e-14
    )
    assert list(cv.n_protocols) == [3] * 8 and cv.loc["s5"]["mean"] == pytest.approx(
        (3.2 + 3.52 + 1.1) / 3, rel=1e-14
    )


def test_an_absent_reference_protocol_is_an_error():
    with pytest.raises(ParameterError, match="reference protocol 'shan2019' is not among"):
        agreement.protocol_agreement(constructed_rows(), "shan2019")


def test_the_protocols_experiment_measures_each_protocol_as_by_hand():
    mesh = load_mesh(data_mesh("signdne_high.ply"))
    settings = {"names": ["devries2024", "morley_berthaume2023"], "reference": "devries2024"}
    settings["bandwidths"] = [0.08]
    context = Context(distance="euclidean", orient="cervix")
    rows = EXPERIMENTS["protocols"].run(mesh, "tooth", settings, context)["rows"]
    assert list(dict.fromkeys(rows.variant)) == settings["names"]
    for name in settings["names"]:
        expected = measure(apply_protocol(mesh, name)[0], [0.08], "euclidean")
        got = rows[rows.variant == name]
        assert [(m, v) for m, _, v in expected] == list(zip(got.metric, got.value, strict=True))


def test_protocol_settings_are_checked_before_a_study():
    problem = EXPERIMENTS["protocols"].settings_problem
    assert problem({"names": ["shan2019", "devries2024"], "reference": "shan2019"}) is None
    assert "unknown protocol(s) nope" in problem({"names": ["shan2019", "nope"], "reference": "x"})
    assert "'x' is not among names" in problem(
        {"names": ["shan2019", "devries2024"], "reference": "x"}
    )


def three_diet_rows() -> pd.DataFrame:
    """Nine specimens of three diets and one of unknown diet, three protocols, two metrics.
    DNE: under ``ref`` folivores differ from the others; ``split`` moves the insectivores
    apart too (a Tukey pair gained); ``mixed`` mixes the diets (the ANOVA lost). RFI: the
    same under every protocol."""
    diets = ["folivore"] * 3 + ["frugivore"] * 3 + ["insectivore"] * 3 + ["unknown"]
    dne = {
        "ref": [1.0, 1.1, 0.9, 2.0, 2.1, 1.9, 2.05, 2.15, 1.95, 5.0],
        "split": [1.0, 1.1, 0.9, 2.0, 2.1, 1.9, 3.0, 3.1, 2.9, 5.0],
        "mixed": [1.0, 2.1, 2.95, 2.0, 1.1, 2.9, 3.05, 0.95, 1.9, 5.0],
    }
    rfi = [0.30, 0.32, 0.31, 0.50, 0.52, 0.51, 0.70, 0.71, 0.72, 0.9]
    rows = []
    for protocol, values in dne.items():
        for metric, series in (("dne", values), ("rfi", rfi)):
            for k, (value, diet) in enumerate(zip(series, diets, strict=True)):
                rows.append({"specimen_id": f"s{k}", "experiment": "protocols",
                             "variant": protocol, "replicate": 0, "metric": metric,
                             "bandwidth": np.nan, "value": value, "diet": diet})  # fmt: skip
    return pd.DataFrame(rows)


def test_protocol_diet_names_every_change_of_the_conclusion():
    diet = agreement.protocol_diet(three_diet_rows(), "ref")
    assert list(diet.columns) == list(agreement.DIET_COLUMNS)
    dne = diet[diet.metric == "dne"].set_index("protocol")
    assert list(dne.index) == ["mixed", "ref", "split"]
    assert set(diet.compared_with) == {"ref"} and set(diet.n_specimens) == {9}  # not unknown
    assert dne.tukey_pairs_differ.to_dict() == {
        "mixed": "", "ref": "Fo-Fr;Fo-I", "split": "Fo-Fr;Fo-I;Fr-I",
    }  # fmt: skip
    assert dne.change.to_dict() == {
        "mixed": "ANOVA not significant; Tukey no longer Fo-Fr, Fo-I",
        "ref": "",
        "split": "Tukey also Fr-I",
    }
    assert dne.conclusion_changes.tolist() == [True, False, True]
    assert not diet[diet.metric == "rfi"].conclusion_changes.any()
    assert agreement.dependence_lines(diet) == [
        "**Preparation protocols** (mixed, split, each against ref): the diet conclusion (the "
        "ANOVA at p < 0.05 and the Tukey pairs that differ) **depends on the protocol** for 1 "
        "of 2 metrics: dne (mixed, split); it is the same under every protocol for rfi "
        "(results/protocol_diet.csv, results/protocol_agreement.csv)."
    ]
    steady = diet[diet.metric == "rfi"]
    assert agreement.dependence_lines(steady) == [
        "**Preparation protocols** (mixed, split, each against ref): the diet conclusion (the "
        "ANOVA at p < 0.05 and the Tukey pairs that differ) of each of the 1 metrics is the "
        "same under every one (results/protocol_diet.csv, results/protocol_agreement.csv)."
    ]
    assert agreement.dependence_lines(diet.iloc[:0]) == []
    assert list(agreement.protocol_diet(three_diet_rows().iloc[:0], "ref").columns) == list(
        agreement.DIET_COLUMNS
    )


def test_protocol_agreement_counts_every_specimen_and_ranks_as_spearman():
    from scipy.stats import spearmanr

    rows = three_diet_rows()
    table = agreement.protocol_agreement(rows, "ref")
    assert list(table.columns) == list(agreement.AGREEMENT_COLUMNS)
    assert set(table.n_specimens) == {10}  # the specimen of unknown diet too
    mixed = table[(table.metric == "dne") & (table.protocol == "mixed")].iloc[0]
    values = rows[rows.metric == "dne"].pivot(
        index="specimen_id", columns="variant", values="value"
    )
    assert mixed.spearman == pytest.approx(spearmanr(values.ref, values.mixed)[0], rel=1e-12)
    assert list(agreement.protocol_cv(rows, "ref").columns) == list(agreement.CV_COLUMNS)
    # One specimen: nothing to correlate.
    one = agreement.protocol_agreement(rows[rows.specimen_id == "s0"], "ref")
    assert set(one.n_specimens) == {1}
    assert one.icc_agreement.isna().all() and one.spearman.isna().all()


def test_spearman_of_a_constant_is_undefined_and_the_icc_says_what_it_needs():
    assert np.isnan(agreement._spearman(np.ones(4), np.arange(4.0)))
    assert agreement._spearman(np.arange(4.0), np.arange(4.0)) == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="^an intraclass correlation needs finite values$"):
        agreement.intraclass_correlation([[1.0, np.inf], [2.0, 3.0], [1.0, 2.0]])


def four_metric_rows() -> pd.DataFrame:
    """three_diet_rows with OPCR, which no diet separates under ``ref`` and ``split``
    separates, measured under those two only, and Slope, steady like RFI."""
    rows = three_diet_rows()
    opcr = {
        "ref": [5.0, 7.0, 6.0, 6.5, 5.5, 7.5, 6.2, 5.2, 7.2, 9.0],
        "split": [5.0, 5.1, 4.9, 7.0, 7.1, 6.9, 9.0, 9.1, 8.9, 9.0],
    }
    extra = []
    for protocol in ("ref", "split"):
        for k, value in enumerate(opcr[protocol]):
            extra.append({**rows.iloc[k].to_dict(), "variant": protocol, "metric": "opcr",
                          "value": value})  # fmt: skip
    for protocol in ("ref", "split", "mixed"):
        rfi = rows[(rows.metric == "rfi") & (rows.variant == protocol)]
        extra += [
            {**r, "metric": "slope", "value": 100 * r["value"]} for r in rfi.to_dict("records")
        ]
    return pd.concat([rows, pd.DataFrame(extra)], ignore_index=True)


def test_protocol_diet_says_a_gained_anova_and_every_pair_and_skips_what_was_not_measured():
    diet = agreement.protocol_diet(four_metric_rows(), "ref")
    opcr = diet[diet.metric == "opcr"].set_index("protocol")
    assert list(opcr.index) == ["ref", "split"]  # not measured under mixed
    assert opcr.loc["split"].change == "ANOVA significant; Tukey also Fo-Fr, Fo-I, Fr-I"
    lines = agreement.dependence_lines(diet)
    assert "for 2 of 4 metrics: dne (mixed, split); opcr (split); it is the same under every " \
        "protocol for rfi, slope (results/" in lines[0]  # fmt: skip
    every = agreement.dependence_lines(diet[diet.metric.isin(["dne", "opcr"])])
    assert "it is the same under every protocol for none (results/" in every[0]


def test_protocol_agreement_says_what_each_row_compares():
    rows = three_diet_rows()
    table = agreement.protocol_agreement(rows, "ref")
    pairs = table[table.protocol != "all"]
    assert set(pairs.compared_with) == {"ref"} and set(
        table[table.protocol == "all"].compared_with
    ) == {"all"}
    assert table[table.protocol == "all"].mean_ratio.isna().all()
    assert pairs.mean_ratio.notna().all()
    cv = agreement.protocol_cv(rows, "ref")
    assert cv.metric.tolist() == ["dne"] * 10 + ["rfi"] * 10
    # Two specimens are enough to correlate.
    two = agreement.protocol_agreement(rows[rows.specimen_id.isin(["s0", "s8"])], "ref")
    split = two[(two.metric == "dne") & (two.protocol == "split")].iloc[0]
    assert split.spearman == 1.0 and np.isfinite(split.icc_agreement)
    assert agreement._spearman(np.array([1.0, 2.0]), np.array([2.0, 1.0])) == -1.0
    with pytest.raises(
        ParameterError, match=r"is not among the protocols measured \(mixed, ref, split\)"
    ):
        agreement.protocol_agreement(rows, "shan2019")


def test_the_wide_tables_put_a_metric_a_row():
    rows = four_metric_rows()
    wide = agreement.agreement_wide(agreement.protocol_agreement(rows, "ref"))
    assert list(wide.columns) == [
        "metric", "mixed_cv", "mixed_icc", "split_cv", "split_icc", "all_cv", "all_icc",
    ]  # fmt: skip
    assert wide.metric.tolist() == ["dne", "rfi", "opcr", "slope"]  # the registry's order
    table = agreement.protocol_agreement(rows, "ref").set_index(["metric", "protocol"])
    assert (
        wide.set_index("metric").loc["dne", "split_icc"]
        == table.loc[("dne", "split"), "icc_agreement"]
    )
    assert wide.set_index("metric").loc["rfi", "all_cv"] == table.loc[("rfi", "all"), "cv"]
    diet = agreement.protocol_diet(rows, "ref")
    cells = agreement.diet_wide(diet).set_index("metric")
    assert list(cells.columns) == list(dict.fromkeys(diet.protocol))
    opcr = diet[(diet.metric == "opcr") & (diet.protocol == "split")].iloc[0]
    assert cells.loc["opcr", "split"] == f"p {opcr.p:.2g}; Fo-Fr;Fo-I;Fr-I (changes)"
    assert cells.loc["opcr", "mixed"] == ""  # not measured
    mixed = diet[(diet.metric == "dne") & (diet.protocol == "mixed")].iloc[0]
    assert cells.loc["dne", "mixed"] == f"p {mixed.p:.2g}; no pair (changes)"
    rfi = diet[(diet.metric == "rfi") & (diet.protocol == "ref")].iloc[0]
    assert cells.loc["rfi", "ref"] == f"p {rfi.p:.2g}; {rfi.tukey_pairs_differ}"
    empty = agreement.diet_wide(diet.iloc[:0])
    assert list(empty.columns) == ["metric"] and list(
        agreement.agreement_wide(diet.iloc[:0]).columns
    ) == ["metric"]
