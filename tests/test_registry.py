"""A metric added to the registry reaches the commands' `metrics`, the study and its tables."""

import csv

import numpy as np
import pandas as pd
import pytest

from conftest import data_mesh
from dnekit import Mesh
from dnekit.cli import main
from dnekit.mesh.shapes import grid
from dnekit.metrics.registry import METRICS, Metric, label_order, register, unregister
from dnekit.study.experiments import measure
from dnekit.study.tables import robustness, table1


@pytest.fixture
def crown_height():
    """A metric of a test's own: the crown's height (orientation-dependent)."""
    metric = register(
        Metric(
            "crown_height",
            "height of the crown",
            lambda mesh, options: {"crown_height": repr(float(np.ptp(mesh.vertices[:, 2])))},
            lambda mesh, bandwidths, **_: {"crown_height": float(np.ptp(mesh.vertices[:, 2]))},
            needs_orientation=True,
        )
    )
    yield metric
    unregister("crown_height")


def test_a_registered_metric_is_everywhere(crown_height, tmp_path):
    assert "crown_height" in METRICS and label_order(["crown_height", "dne"]) == [
        "dne",
        "crown_height",
    ]
    vertices, faces = grid(8)
    vertices[:, 2] = np.exp(-5 * ((vertices[:, 0] - 0.5) ** 2 + (vertices[:, 1] - 0.5) ** 2))
    values = {
        label: value for label, _, value in measure(Mesh(vertices, faces), [0.1], "euclidean")
    }
    assert values["crown_height"] == pytest.approx(np.ptp(vertices[:, 2]), rel=1e-6)
    # In the study's tables: a row of Table 1 and a place in the robustness ranking.
    rows = [
        {
            "specimen_id": "t",
            "experiment": "noise",
            "variant": "v",
            "replicate": i,
            "metric": metric,
            "bandwidth": np.nan if metric != "ariadne" else 0.08,
            "value": value,
        }
        for i, scale in enumerate((1.0, 1.1))
        for metric, value in (("crown_height", 2 * scale), ("ariadne", scale), ("dne", 3 * scale))
    ]
    table = table1(pd.DataFrame(rows))
    assert list(table.index) == ["ariadne_0.08", "dne", "crown_height"]
    ranking = robustness(table, pd.DataFrame(), pd.DataFrame())
    assert "crown_height" in set(ranking.metric)
    # And on the command line.
    out = tmp_path / "all.csv"
    assert (
        main(
            [
                "metrics",
                str(data_mesh("signdne_low.ply")),
                "--metrics",
                "crown_height,slope",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    with open(out, newline="") as stream:
        (row,) = list(csv.DictReader(stream))
    assert float(row["crown_height"]) > 0 and "slope" in row


@pytest.fixture
def stretch():
    """An experiment of a test's own: the specimen stretched along z (a CV perturbation)."""
    from dnekit.study.experiments import Experiment, register, rows_table, variant_rows
    from dnekit.study.experiments import unregister as unregister_experiment

    def run(mesh, specimen_id, settings, context):
        rows = []
        for replicate, factor in enumerate(settings["factors"]):
            stretched = Mesh(mesh.vertices * [1, 1, factor], mesh.faces)
            rows += variant_rows(
                specimen_id,
                "stretch",
                f"z{factor:g}",
                replicate,
                measure(stretched, [0.08], context.distance),
            )
        return {"rows": rows_table(rows)}

    yield register(Experiment("stretch", run, "stretching along z", cv=True))
    unregister_experiment("stretch")


def test_a_registered_experiment_is_in_table1_its_cv_table_and_the_ranking(stretch):
    from dnekit.study.experiments import METRIC_COLUMNS, Context, cv_experiments, lookup
    from dnekit.study.tables import split_table1_column, supplementary_cv_tables

    assert lookup("stretch") is stretch and cv_experiments()[-1] == "stretch"
    vertices, faces = grid(10)
    vertices[:, 2] = 0.3 * np.sin(3 * vertices[:, 0]) * np.cos(2 * vertices[:, 1])
    rows = stretch.run(
        Mesh(vertices, faces), "t", {"factors": [1.0, 1.5]}, Context(distance="euclidean")
    )["rows"]
    assert set(rows.variant) == {"z1", "z1.5"} and set(rows.metric) >= {"ariadne", "dne"}
    assert tuple(rows.columns) == METRIC_COLUMNS
    assert "supplementary_cv_stretch" in supplementary_cv_tables(rows)
    # Table 1 has its column, named as the registry names it, and the ranking has it.
    table = table1(rows)
    assert list(table.columns) == ["stretch_teeth"]
    assert split_table1_column("stretch_teeth") == ("stretch", "teeth")
    dne_values = rows[rows.metric == "dne"].value.to_numpy()
    assert table.loc["dne", "stretch_teeth"] == pytest.approx(
        np.std(dne_values, ddof=1) / np.mean(dne_values)
    )
    ranking = robustness(table, pd.DataFrame(), pd.DataFrame())
    assert set(ranking.perturbation) == {"stretch"} and "dne" in set(ranking.metric)


def test_an_unknown_experiment_is_an_error_not_a_default():
    from dnekit.errors import ParameterError
    from dnekit.study.experiments import lookup

    with pytest.raises(ParameterError, match="no experiment 'diet_typo' is registered"):
        lookup("diet_typo")


def test_an_unknown_plugin_is_an_error_that_names_it():
    from dnekit.errors import ParameterError
    from dnekit.study.jobs import load_plugins

    with pytest.raises(ParameterError, match="cannot import 'no_such_plugin_module'"):
        load_plugins(["no_such_plugin_module"])
