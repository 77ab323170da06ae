"""The cost model's estimates and the refusal of ariaDNE runs beyond a time budget."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import Mesh, ParameterError, clean_mesh, load_mesh
from dnekit.mesh.shapes import grid
from dnekit.metrics import engine_costs
from dnekit.metrics.ariadne import ariadne


def unit_sheet(n):
    vertices, faces = grid(n)
    vertices[:, 2] = 0.1 * np.sin(3 * vertices[:, 0])
    clean = clean_mesh(Mesh(vertices, faces))
    return clean.vertices


def test_geodesic_estimate_grows_as_the_square_of_the_vertices_at_a_fixed_bandwidth():
    """A bandwidth holds a fixed share of the unit-area surface: four times the vertices,
    four times the neighbours of each, sixteen times the pairs."""
    small = engine_costs.estimate(unit_sheet(40), [0.08], "geodesic", [])
    large = engine_costs.estimate(unit_sheet(80), [0.08], "geodesic", [])
    assert large.seconds / small.seconds == pytest.approx(16, rel=0.25)
    assert large.bytes > small.bytes


def test_transform_estimate_grows_linearly_in_the_vertices():
    small = engine_costs.estimate(unit_sheet(100), [0.08], "euclidean", [0])
    large = engine_costs.estimate(unit_sheet(200), [0.08], "euclidean", [0])
    # Spreading is linear; the grid (the same extent and bandwidth) is shared.
    assert 2 < large.seconds / small.seconds < 4.5


def test_a_run_beyond_the_budget_is_refused_with_its_estimate():
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    with pytest.raises(ParameterError) as refused:
        ariadne(clean, 0.08, "geodesic", max_seconds=1e-6)
    message = str(refused.value)
    assert "signdne_low.ply" in message and "would take about" in message
    assert "GB" in message and "--max-seconds 1e-06" in message
    # Within the budget it runs, with the values of a run without one.
    (budgeted,) = ariadne(clean, 0.08, "geodesic", max_seconds=600)
    (free,) = ariadne(clean, 0.08, "geodesic")
    assert budgeted.total == free.total
    with pytest.raises(ParameterError, match="max_seconds must be a positive number"):
        ariadne(clean, 0.08, "geodesic", max_seconds=float("nan"))


def test_command_refuses_before_work_and_writes_nothing(tmp_path):
    output = tmp_path / "out.csv"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "dnekit",
            "ariadne",
            str(data_mesh("signdne_high.ply")),
            "--max-seconds",
            "0.001",
            "--output",
            str(output),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "would take about" in lines[0] and "raise --max-seconds" in lines[0]
    assert not output.exists() and list(tmp_path.iterdir()) == []
