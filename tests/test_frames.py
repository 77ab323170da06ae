"""The helpers of the study's tables (dnekit.study.frames): Table 1's column names, the
coefficients of variation, the ANOVA and Tukey's table, each value asserted."""

import numpy as np
import pandas as pd
import pytest

from dnekit.study.frames import anova_and_tukey, coefficients_of_variation, split_table1_column


@pytest.mark.parametrize(
    "column, parts",
    [
        # A registered name that begins another: the longer is the column's experiment.
        ("remeshing_quality_teeth", ("remeshing_quality", "teeth")),
        ("remeshing_teeth", ("remeshing", "teeth")),
        ("smoothing_series_sin_surface", ("smoothing_series", "sin_surface")),
        ("smoothing_teeth", ("smoothing", "teeth")),
    ],
)
def test_a_table1_column_is_split_at_the_longest_experiment_it_names(column, parts):
    assert split_table1_column(column) == parts


def test_a_column_of_no_experiment_is_named_in_the_error():
    with pytest.raises(ValueError, match="'bogus_teeth' is not a Table 1 column"):
        split_table1_column("bogus_teeth")


def rows(values: dict) -> pd.DataFrame:
    """An experiment's rows: {(specimen, metric, bandwidth): [value of each variant]}."""
    return pd.DataFrame(
        [
            {"specimen_id": s, "experiment": "noise", "metric": m, "bandwidth": b, "value": v}
            for (s, m, b), values_ in values.items()
            for v in values_
        ]
    )


def test_coefficients_of_variation_are_one_row_a_specimen_and_metric_in_order():
    given = {
        ("b", "dne", np.nan): [10.0, 12.0, 14.0],
        ("a", "ariadne", 0.08): [0.02, 0.03],
        ("a", "dne", np.nan): [5.0, 5.0, 6.0],
    }
    found = coefficients_of_variation(rows(given), "noise")
    assert list(found.columns) == ["specimen_id", "metric", "n", "mean", "cv", "max_percent_change"]
    assert found[["specimen_id", "metric"]].values.tolist() == [
        ["a", "ariadne_0.08"], ["a", "dne"], ["b", "dne"],
    ]  # fmt: skip
    assert found.n.tolist() == [2, 3, 3]
    np.testing.assert_allclose(found["mean"], [0.025, 16 / 3, 12.0], rtol=1e-15)
    np.testing.assert_allclose(
        found.cv,
        [np.std([2, 3], ddof=1) / 2.5, np.std([5, 5, 6], ddof=1) / (16 / 3), 2 / 12],
        rtol=1e-14,
    )
    np.testing.assert_allclose(found.max_percent_change, [50.0, 20.0, 40.0], rtol=1e-14)


def test_anova_rows_come_by_metric_and_tukey_names_any_diet():
    diets = ["carnivore", "folivore", "frugivore", "omnivore"]
    values = pd.DataFrame(
        {
            "metric_label": ["rfi"] * 8 + ["dne"] * 8,
            "diet": [d for d in diets for _ in range(2)] * 2,
            "value": [1.0, 1.2, 2.0, 2.2, 3.0, 3.3, 4.0, 4.1, 9.0, 8.0, 7.0, 6.5, 5.0, 4.0, 3, 2],
        }
    )
    anova, tukey = anova_and_tukey(values)
    assert anova.metric.tolist() == ["dne", "rfi"]
    # A diet without an abbreviation keeps its name, first or second in a pair.
    assert tukey.index.tolist() == sorted(
        ["carnivore-Fo", "carnivore-Fr", "carnivore-omnivore", "Fo-Fr", "Fo-omnivore",
         "Fr-omnivore"]
    )  # fmt: skip
    assert list(tukey.columns) == ["dne", "rfi"]
