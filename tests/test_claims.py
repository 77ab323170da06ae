"""Each claim of the paper, computed on small hand-made tables where it holds and where it
does not."""

import pandas as pd

from dnekit.study import claims


def cv_table(values):
    """{specimen: (ariaDNE 0.08 CV, DNE CV)} as a supplementary CV table."""
    rows = []
    for specimen, (aria, dne) in values.items():
        rows += [
            {
                "specimen_id": specimen,
                "metric": "ariadne_0.08",
                "cv": aria,
                "max_percent_change": 100 * aria,
            },
            {"specimen_id": specimen, "metric": "dne", "cv": dne, "max_percent_change": 100 * dne},
        ]
    return pd.DataFrame(rows)


def test_per_tooth_cv_counts_the_teeth():
    holds = claims.per_tooth_cv(
        cv_table({"a": (0.01, 0.2), "b": (0.02, 0.3)}), "noise", "ariadne_0.08"
    )
    assert (holds["holds"], holds["n_holding"], holds["n_tested"]) == ("yes", 2, 2)
    fails = claims.per_tooth_cv(
        cv_table({"a": (0.01, 0.2), "b": (0.4, 0.3)}), "noise", "ariadne_0.08"
    )
    assert (fails["holds"], fails["n_holding"]) == ("no", 1)
    assert "1 of 2 teeth (not: b)" == fails["ours"]
    absent = claims.per_tooth_cv(cv_table({"a": (0.01, 0.2)}), "noise", "ariadne_0.04")
    assert absent["holds"] == "not applicable"


def test_mean_cv_against_table1_and_the_published_figures():
    table1 = pd.DataFrame({"remeshing_teeth": [0.03, 2.3]}, index=["ariadne_0.08", "dne"])
    published = {
        "table1": {"ariadne_0.08": {"remeshing_teeth": 0.0304}, "dne": {"remeshing_teeth": 2.3075}}
    }
    row = claims.mean_cv(table1, "remeshing", "ariadne_0.08", published)
    assert row["holds"] == "yes" and row["paper"] == "0.0304 < 2.3075"
    table1.loc["ariadne_0.08", "remeshing_teeth"] = 3.0
    assert claims.mean_cv(table1, "remeshing", "ariadne_0.08", published)["holds"] == "no"
    assert claims.mean_cv(table1, "noise", "ariadne_0.08")["holds"] == "not applicable"


def test_largest_percent_change():
    cv = cv_table({"a": (0.01, 0.2), "b": (0.02, 1.5)}).replace("ariadne_0.08", "ariadne_0.1")
    row = claims.largest_percent_change(cv)
    assert row["holds"] == "yes" and row["ours"].startswith("2 % < 150 %")
    cv.loc[cv.metric == "ariadne_0.1", "max_percent_change"] = 500.0
    assert claims.largest_percent_change(cv)["holds"] == "no"
    assert claims.largest_percent_change(cv_table({"a": (1, 2)}))["holds"] == "not applicable"


def table2(aria_ratios, aria_cov=0.05, dne_cov=0.15):
    return pd.DataFrame(
        [
            {
                "specimen_id": "a",
                "metric": "ariadne_0.08",
                "raw": 1.0,
                **{f"p{k}_over_raw": r for k, r in enumerate(aria_ratios)},
                "cov_smoothed": aria_cov,
            },
            {
                "specimen_id": "a",
                "metric": "dne",
                "raw": 100.0,
                **{f"p{k}_over_raw": 0.4 for k in range(len(aria_ratios))},
                "cov_smoothed": dne_cov,
            },
        ]
    )


def test_smoothing_ratio_range_and_cov():
    assert claims.smoothing_ratios(table2([0.9, 1.02, 0.95]))["holds"] == "yes"
    low = claims.smoothing_ratios(table2([0.9, 0.6, 0.95]))
    assert (low["holds"], low["n_holding"], low["n_tested"]) == ("no", 2, 3)
    assert claims.smoothing_cov(table2([1.0]))["holds"] == "yes"
    assert claims.smoothing_cov(table2([1.0], aria_cov=0.3))["holds"] == "no"


def test_smoothing_series_range():
    series = pd.DataFrame(
        {
            "metric": ["ariadne_0.08"] * 3 + ["dne"] * 3,
            "iterations": [0, 20, 40] * 2,
            "over_raw": [1.0, 0.98, 1.02, 1.0, 0.6, 0.45],
        }
    )
    assert claims.smoothing_series_range(series)["holds"] == "yes"
    series.loc[2, "over_raw"] = 1.9
    assert claims.smoothing_series_range(series)["holds"] == "no"


def test_boundary_faces():
    boundary = pd.DataFrame(
        {
            "specimen_id": ["a"] * 4,
            "metric": ["ariadne"] * 2 + ["dne"] * 2,
            "relative_energy": [0.2, 0.5, 0.1, 9.0],
        }
    )
    assert claims.boundary_faces(boundary)["holds"] == "yes"
    boundary.loc[3, "relative_energy"] = 0.3
    assert claims.boundary_faces(boundary)["holds"] == "no"


def test_anova_significant():
    anova = pd.DataFrame({"metric": ["dne", "rfi"], "p": [0.001, 0.04]})
    assert claims.anova_significant(anova)["holds"] == "yes"
    anova.loc[1, "p"] = 0.2
    row = claims.anova_significant(anova)
    assert row["holds"] == "no" and row["ours"] == "1 of 2 metrics (not: rfi)"


def tukey(p_separated=0.001, p_fo_i=0.5):
    pairs = ["Fo-Fr", "Fo-H", "Fo-I", "Fr-H", "Fr-I", "H-I"]
    values = {pair: (p_fo_i if pair == "Fo-I" else p_separated) for pair in pairs}
    return pd.DataFrame(
        {"dne": values, "ariadne_0.06": values, "ariadne_0.08": values, "ariadne_0.1": values}
    )


def test_tukey_separation_at_the_larger_bandwidths():
    row = claims.tukey_separation(tukey())
    assert (row["holds"], row["n_holding"], row["n_tested"]) == ("yes", 6, 6)
    table = tukey()
    table.loc["Fr-H", "ariadne_0.1"] = 0.3
    table.loc["Fr-H", "ariadne_0.06"] = 0.9  # eps below 0.08 does not count
    assert claims.tukey_separation(table)["n_holding"] == 5
    assert claims.tukey_separation(table)["holds"] == "no"
    assert claims.tukey_separation(tukey().drop(index="Fo-H"))["holds"] == "not applicable"


def test_no_metric_separates_folivores_from_insectivores():
    assert claims.no_metric_separates_fo_i(tukey())["holds"] == "yes"
    row = claims.no_metric_separates_fo_i(tukey(p_fo_i=0.01))
    assert row["holds"] == "no" and "separated by: dne" in row["ours"]
    assert claims.no_metric_separates_fo_i(tukey().drop(index="Fo-I"))["holds"] == "not applicable"


def test_all_claims_lists_those_that_do_not_hold_first():
    cv = {"noise": cv_table({"a": (0.01, 0.2), "b": (0.5, 0.3)})}
    table1 = pd.DataFrame(
        {"noise_teeth": [0.01, 0.2], "remeshing_sin_surface": [0.6, 0.4]},
        index=["ariadne_0.08", "dne"],
    )
    series = pd.DataFrame(
        {"metric": ["ariadne_0.08", "dne"], "iterations": [0, 0], "over_raw": [1.0, 1.0]}
    )
    boundary = pd.DataFrame(
        {"specimen_id": ["a", "a"], "metric": ["ariadne", "dne"], "relative_energy": [0.2, 5.0]}
    )
    anova = pd.DataFrame({"metric": ["dne"], "p": [0.01]})
    table = claims.all_claims(cv, table1, table2([1.0]), series, boundary, anova, tukey())
    order = {"no": 0, "yes": 1, "not applicable": 2}
    assert table.holds.map(order).is_monotonic_increasing
    assert set(table.holds) == {"no", "yes", "not applicable"}
    sin = table[table.claim_id == "mean_cv_remeshing_sin_surface_ariadne_0.08"].iloc[0]
    assert sin["holds"] == "no" and sin["ours"] == "0.6 >= 0.4"
    assert list(table.columns) == list(claims.CLAIM_COLUMNS)
