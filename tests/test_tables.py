"""The study's tables (dnekit.study.tables) on constructed rows, each value asserted: what
study_tables gathers, the rows combined, Table 1's sin-surface columns, Table 2, the
smoothing series, Table 2 by genus and the robustness ranking."""

import numpy as np
import pandas as pd
import pytest

from dnekit.study import agreement, tables
from test_agreement import three_diet_rows


def long_rows(experiment, values: dict) -> pd.DataFrame:
    """{(specimen, variant, metric, bandwidth): value} as metrics.csv's long rows."""
    return pd.DataFrame(
        [
            {"specimen_id": s, "experiment": experiment, "variant": v, "replicate": 0,
             "metric": m, "bandwidth": b, "value": value}
            for (s, v, m, b), value in values.items()
        ]
    )  # fmt: skip


def study_metrics() -> pd.DataFrame:
    rows = three_diet_rows()
    diet = rows[rows.variant == "ref"].assign(experiment="diet", variant="as_given")
    return pd.concat([rows, diet], ignore_index=True).assign(genus="g", source="real")


def test_study_tables_gathers_every_table_with_its_own_inputs():
    metrics = study_metrics()
    transfers, affected = pd.DataFrame({"specimen_id": ["s0"]}), pd.DataFrame({"n": [3]})
    boundary = pd.DataFrame({"specimen_id": ["s1"]})
    found = tables.study_tables(metrics, transfers, affected, boundary, "ref")
    assert set(found) == {
        "metrics", "table1_robustness_cv", "supplementary_cv_triangle_count",
        "supplementary_cv_remeshing", "supplementary_cv_noise", "table2_smoothing",
        "smoothing_series", "robustness", "boundary_energy", "anova", "table3_tukey",
        "remeshing_transfers", "sin_surface_affected_vertices", "protocol_agreement",
        "protocol_diet", "protocol_cv", "remeshing_quality", "remeshing_quality_transfers",
    }  # fmt: skip
    assert found["remeshing_transfers"] is transfers
    assert found["sin_surface_affected_vertices"] is affected
    assert found["boundary_energy"] is boundary
    for name, function in (("protocol_agreement", agreement.protocol_agreement),
                           ("protocol_diet", agreement.protocol_diet),
                           ("protocol_cv", agreement.protocol_cv)):  # fmt: skip
        pd.testing.assert_frame_equal(found[name], function(metrics, "ref"))
    assert list(found["remeshing_quality_transfers"].columns) == [
        "specimen_id",
        "map",
        "fold_level",
    ]
    anova = found["anova"].set_index("metric")
    assert sorted(anova.index) == ["dne", "rfi"] and set(anova.df_within) == {6.0}
    assert isinstance(found["robustness"], pd.DataFrame)
    from dnekit.study import fold_sweep

    pd.testing.assert_frame_equal(
        found["remeshing_quality"],
        fold_sweep.quality_table(metrics, found["remeshing_quality_transfers"]),
    )
    # The paper's protocol is the reference unless another is named.
    paper = metrics.assign(variant=metrics.variant.replace({"ref": "shan2019"}))
    default = tables.study_tables(paper, transfers, affected, boundary)
    assert set(default["protocol_diet"].compared_with) == {"shan2019"}
    given = pd.DataFrame(
        {"specimen_id": ["s0"], "map": ["stretch"], "fold_level": [0.0], "fold_fraction": [0.0],
         "hausdorff_over_diagonal": [0.01]}
    )  # fmt: skip
    quality = long_rows(
        "remeshing_quality",
        {("s0", "self", "dne", np.nan): 1.0, ("s0", "stretch@0", "dne", np.nan): 1.1},
    ).assign(genus="g", diet="folivore", source="real")
    with_quality = pd.concat([metrics, quality], ignore_index=True)
    again = tables.study_tables(with_quality, transfers, affected, boundary, "ref", given)
    assert again["remeshing_quality_transfers"] is given
    pd.testing.assert_frame_equal(
        again["remeshing_quality"], fold_sweep.quality_table(with_quality, given)
    )
    assert len(again["remeshing_quality"]) == 1


def test_rows_are_combined_with_each_specimens_genus_diet_and_source_in_one_order():
    first = long_rows("noise", {("b", "1", "dne", np.nan): 2.0, ("a", "1", "dne", np.nan): 1.0})
    second = long_rows("noise", {("synthetic_sin_surface_3", "0", "dne", np.nan): 3.0})
    specimens = pd.DataFrame(
        {
            "specimen_id": ["a", "b"],
            "genus": ["Ateles", "Alouatta"],
            "diet": ["frugivore", "folivore"],
            "source": ["real", "real"],
        }
    )
    combined = tables.combine_rows([first, second], specimens)
    assert list(combined.columns) == [*first.columns, "genus", "diet", "source"]
    assert combined.specimen_id.tolist() == ["a", "b", "synthetic_sin_surface_3"]
    assert combined.index.tolist() == [0, 1, 2]
    assert combined.genus.tolist()[:2] == ["Ateles", "Alouatta"]
    assert combined.diet.tolist()[:2] == ["frugivore", "folivore"]
    assert combined.source.tolist() == ["real", "real", "synthetic"]


def test_table1_has_a_column_for_each_sin_surface_construction_of_its_own_rows():
    values = {}
    for variant, (tooth, sin) in enumerate([(1.0, 10.0), (1.2, 10.0), (0.8, 13.0)]):
        values[("tooth", str(variant), "dne", np.nan)] = tooth
        values[("synthetic_sin_surface_trimmed", str(variant), "dne", np.nan)] = sin
    table = tables.table1(long_rows("noise", values))
    assert table.index.name == "metric"
    assert table.loc["dne", "noise_teeth"] == pytest.approx(np.std([1, 1.2, 0.8], ddof=1) / 1.0)
    assert table.loc["dne", "noise_sin_surface_trimmed"] == pytest.approx(
        np.std([10, 10, 13.0], ddof=1) / 11.0
    )


def test_table2_divides_by_the_raw_value_in_the_registrys_order_of_metrics():
    # RFI comes before OPCR in the registry, after it in the alphabet.
    values = {}
    for specimen, scale in (("b", 2.0), ("a", 1.0)):
        for metric, raw in (("opcr", 80.0), ("rfi", 0.5)):
            for variant, share in (("raw", 1.0), ("hc_laplacian", 0.9), ("taubin", 0.7)):
                values[(specimen, variant, metric, np.nan)] = scale * raw * share
    table = tables.table2(long_rows("smoothing", values))
    assert list(table.columns) == [
        "specimen_id", "metric", "raw", "hc_laplacian_over_raw", "taubin_over_raw", "cov_smoothed",
    ]  # fmt: skip
    assert table[["specimen_id", "metric"]].values.tolist() == [
        ["a", "rfi"], ["a", "opcr"], ["b", "rfi"], ["b", "opcr"],
    ]  # fmt: skip
    assert table.index.tolist() == [0, 1, 2, 3]
    np.testing.assert_allclose(table.hc_laplacian_over_raw, 0.9, rtol=1e-14)
    np.testing.assert_allclose(table.taubin_over_raw, 0.7, rtol=1e-14)
    np.testing.assert_allclose(table.raw, [0.5, 80, 1.0, 160], rtol=1e-14)
    np.testing.assert_allclose(table.cov_smoothed, np.std([0.9, 0.7], ddof=1) / 0.8, rtol=1e-12)
    by_genus = tables.table2_by_genus(
        table, pd.DataFrame({"specimen_id": ["a"], "genus": ["synthetic_ateles"]})
    )
    assert by_genus.index.name == "genus_metric"
    assert by_genus.index.tolist() == ["Ateles rfi", "Ateles opcr", "B rfi", "B opcr"]


def test_the_smoothing_series_is_each_value_over_the_raw_one_by_iterations():
    values = {("s", str(i), "dne", np.nan): v for i, v in ((40, 150.0), (0, 200.0), (5, 180.0))}
    series = tables.smoothing_series_table(long_rows("smoothing_series", values))
    assert list(series.columns) == ["specimen_id", "metric", "iterations", "value", "over_raw"]
    assert series.iterations.tolist() == [0, 5, 40]
    assert series.iterations.dtype.kind == "i"  # written as 5, not 5.0
    np.testing.assert_allclose(series.over_raw, [1.0, 0.9, 0.75], rtol=1e-15)


def test_robustness_ranks_by_cv_and_divides_by_ariadnes():
    table1 = pd.DataFrame(
        {"noise_teeth": [0.02, 0.01, 0.05]}, index=pd.Index(["dne", "ariadne_0.08", "rfi"])
    )
    ranking = tables.robustness(table1, pd.DataFrame(), pd.DataFrame())
    assert list(ranking.columns) == ["perturbation", "rank", "metric", "mean_cv", "over_ariadne"]
    assert ranking.metric.tolist() == ["ariadne_0.08", "dne", "rfi"]
    np.testing.assert_allclose(ranking.over_ariadne, [1.0, 2.0, 5.0], rtol=1e-15)
    wide = tables.robustness_wide(ranking)
    assert list(wide.columns)[:2] == ["metric", "mean_rank"]
    np.testing.assert_allclose(wide.noise_over_ariadne, [1.0, 2.0, 5.0], rtol=1e-15)
    assert wide.set_index("metric").noise_cv.to_dict() == {
        "ariadne_0.08": 0.01,
        "dne": 0.02,
        "rfi": 0.05,
    }


def test_robustness_keeps_the_order_of_equal_cvs_and_wants_no_ariadne():
    # Twenty metrics of three CVs: equal ones in Table 1's order (a stable sort), and without
    # ariaDNE at the paper's bandwidth no ratio.
    labels = [f"m{k:02d}" for k in range(20)][::-1]
    cvs = np.random.default_rng(0).choice([0.01, 0.02, 0.03], 20)
    table1 = pd.DataFrame({"noise_teeth": cvs}, index=pd.Index(labels))
    ranking = tables.robustness(table1, pd.DataFrame(), pd.DataFrame())
    expected = [labels[k] for k in sorted(range(20), key=lambda k: cvs[k])]  # stable
    assert ranking.metric.tolist() == expected
    assert ranking.over_ariadne.isna().all()


def test_the_wide_robustness_keeps_the_perturbations_in_the_rankings_order():
    ranking = pd.DataFrame(
        {
            "perturbation": ["triangle_count", "triangle_count", "noise", "noise"],
            "rank": [1, 2, 2, 1],
            "metric": ["ariadne_0.08", "dne", "ariadne_0.08", "dne"],
            "mean_cv": [0.01, 0.02, 0.04, 0.03],
            "over_ariadne": [1.0, 2.0, 1.0, 0.75],
        }
    )
    wide = tables.robustness_wide(ranking)
    assert list(wide.columns) == [
        "metric", "mean_rank", "triangle_count_cv", "triangle_count_rank",
        "triangle_count_over_ariadne", "noise_cv", "noise_rank", "noise_over_ariadne",
    ]  # fmt: skip
    assert wide.mean_rank.tolist() == [1.5, 1.5]
