"""Still maps: every format written headless, the same bytes for the same input, the
legend's counts the layers' own, bad requests refused before any work."""

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import load_mesh
from dnekit.cli import main
from dnekit.inspection.layers import mesh_layers
from dnekit.inspection.maps import render_map


@pytest.fixture(scope="module")
def layers():
    return mesh_layers(load_mesh(data_mesh("signdne_low.ply")), 0.08, "euclidean")


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_a_map_is_written_and_the_same_bytes_twice(layers, tmp_path, suffix):
    first = render_map(layers, "dne", tmp_path / f"a{suffix}", dpi=80)
    second = render_map(layers, "dne", tmp_path / f"b{suffix}", dpi=80)
    data = first.read_bytes()
    assert len(data) > 10_000 and data == second.read_bytes()
    magic = {".png": b"\x89PNG", ".svg": b"<?xml", ".pdf": b"%PDF"}[suffix]
    assert data.startswith(magic)


def test_the_legend_holds_the_counts_and_the_scale_bar_its_length(layers, tmp_path):
    svg = render_map(layers, "dne_discarded", tmp_path / "discard.svg", dpi=80).read_text()
    counts = layers.discard_counts()
    assert f"boundary ({counts['boundary']})" in svg and f"kept ({counts['kept']})" in svg
    svg = render_map(
        layers, "opc", tmp_path / "opc.svg", view="buccal", dpi=80, units="mm"
    ).read_text()
    assert f"OPC {layers.opc_total}" in svg
    assert f"0-45°: {layers.opc_per_bin[0]}" in svg and " mm" in svg
    # A log scale, and given angles instead of a preset.
    svg = render_map(
        layers, "slope", tmp_path / "slope.svg", angles=(30, 45), log=True, dpi=80
    ).read_text()
    assert "slope (degrees) (log scale)" in svg


def test_bad_requests_are_refused_with_the_file_named(layers, tmp_path, capsys):
    from dnekit.errors import ParameterError

    with pytest.raises(ParameterError, match="a map is written as .png, .svg, .pdf"):
        render_map(layers, "dne", tmp_path / "map.jpg")
    with pytest.raises(ParameterError, match="unknown view 'top'"):
        render_map(layers, "dne", tmp_path / "map.png", view="top")
    flat = dataclasses.replace(layers, face_slopes=np.zeros_like(layers.face_slopes))
    with pytest.raises(ParameterError, match="no positive value to draw on a log scale"):
        render_map(flat, "slope", tmp_path / "map.png", log=True)
    assert not list(tmp_path.iterdir())
    mesh = str(data_mesh("signdne_low.ply"))
    assert main(["map", mesh, "-o", str(tmp_path / "map.gif")]) == 1
    assert "map.gif" in capsys.readouterr().err and not list(tmp_path.iterdir())


def test_the_command_draws_without_a_display(tmp_path):
    environment = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "dnekit.cli",
            "map",
            str(data_mesh("signdne_low.ply")),
            "-o",
            str(tmp_path / "occlusal.png"),
            "--metric",
            "ariadne",
            "--dpi",
            "100",
        ],
        capture_output=True,
        text=True,
        env=environment,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "occlusal.png").read_bytes()[:4] == b"\x89PNG"
