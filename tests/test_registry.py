"""A metric added to the registry reaches the commands' `metrics`, the study and its tables."""

import csv

import numpy as np
import pandas as pd
import pytest

from conftest import data_mesh
from dnekit import Mesh
from dnekit.cli import main
from dnekit.metrics import METRICS, Metric, label_order, register, unregister
from dnekit.shapes import grid
from dnekit.study import measure, robustness, table1


@pytest.fixture
def crown_height():
    """A metric of a test's own: the crown's height (orientation-dependent)."""
    metric = register(Metric(
        "crown_height", "height of the crown", lambda mesh, options: {
            "crown_height": repr(float(np.ptp(mesh.vertices[:, 2])))},
        lambda mesh, bandwidths, **_: {"crown_height": float(np.ptp(mesh.vertices[:, 2]))},
        needs_orientation=True))
    yield metric
    unregister("crown_height")


def test_a_registered_metric_is_everywhere(crown_height, tmp_path):
    assert "crown_height" in METRICS and label_order(["crown_height", "dne"]) == [
        "dne", "crown_height"]
    vertices, faces = grid(8)
    vertices[:, 2] = np.exp(-5 * ((vertices[:, 0] - 0.5) ** 2 + (vertices[:, 1] - 0.5) ** 2))
    values = {label: value for label, _, value in measure(Mesh(vertices, faces), [0.1],
                                                          "euclidean")}
    assert values["crown_height"] == pytest.approx(np.ptp(vertices[:, 2]), rel=1e-6)
    # In the study's tables: a row of Table 1 and a place in the robustness ranking.
    rows = [{"specimen_id": "t", "experiment": "noise", "variant": "v", "replicate": i,
             "metric": metric, "bandwidth": np.nan if metric != "ariadne" else 0.08,
             "value": value}
            for i, scale in enumerate((1.0, 1.1))
            for metric, value in (("crown_height", 2 * scale), ("ariadne", scale),
                                  ("dne", 3 * scale))]
    table = table1(pd.DataFrame(rows))
    assert list(table.index) == ["ariadne_0.08", "dne", "crown_height"]
    ranking = robustness(table, pd.DataFrame(), pd.DataFrame())
    assert "crown_height" in set(ranking.metric)
    # And on the command line.
    out = tmp_path / "all.csv"
    assert main(["metrics", str(data_mesh("signdne_low.ply")), "--metrics",
                 "crown_height,slope", "--output", str(out)]) == 0
    with open(out, newline="") as stream:
        (row,) = list(csv.DictReader(stream))
    assert float(row["crown_height"]) > 0 and "slope" in row
