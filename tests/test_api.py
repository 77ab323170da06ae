"""The Python face (`dnekit.measure`): the table of `dnekit metrics` as a DataFrame whose CSV
is the command's, byte for byte, with the same options; numbers as numbers; bad options and
bad files as the command says them."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pandas as pd
import pytest

import dnekit
from conftest import data_mesh
from dnekit.errors import MeshError, ParameterError

TEETH = ["molar_Tooth.ply", "signdne_low.ply", "Cercocebus_atys_89373.ply"]


@pytest.fixture(scope="module")
def teeth(tmp_path_factory):
    folder = tmp_path_factory.mktemp("teeth")
    for name in TEETH:
        shutil.copy(data_mesh(name), folder / name)
    return folder


def command_table(folder, *words) -> bytes:
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "metrics", *words, "--", *TEETH],
        cwd=folder,
        capture_output=True,
    )
    assert done.returncode == 0, done.stderr.decode()
    return done.stdout


@pytest.mark.parametrize(
    "options, words",
    [
        (
            {"orient": "cervix", "bandwidth": [0.06, 0.08], "distance": "euclidean"},
            ["--metrics", "all", "--orient", "cervix", "--bandwidth", "0.06", "0.08"]
            + ["--distance", "euclidean"],
        ),
        (
            {"preset": "doolkit", "opc_preset": "doolkit", "rfi_preset": "doolkit"},
            ["--metrics", "all", "--preset", "doolkit", "--opc-preset", "doolkit"]
            + ["--rfi-preset", "doolkit"],
        ),
    ],
    ids=["cervix-euclidean", "doolkit"],
)
def test_the_frames_csv_is_the_commands_table_byte_for_byte(teeth, monkeypatch, options, words):
    monkeypatch.chdir(teeth)
    frame = dnekit.measure(TEETH, "all", **options)
    assert frame.to_csv(index=False).encode() == command_table(teeth, *words)
    # Numbers are numbers: counts as integers, the rest as floats.
    assert frame["dne"].dtype == float and str(frame["opc"].dtype) == "Int64"
    assert list(frame.file) == TEETH


def test_a_mesh_in_memory_is_measured_as_its_file(teeth):
    mesh = dnekit.load_mesh(teeth / "signdne_low.ply")
    from_memory = dnekit.measure([mesh], ["dne", "rfi", "opcr"])
    from_file = dnekit.measure([teeth / "signdne_low.ply"], ["dne", "rfi", "opcr"])
    assert list(from_memory.file) == ["signdne_low.ply"]
    pd.testing.assert_frame_equal(from_memory.drop(columns="file"), from_file.drop(columns="file"))


def test_bad_options_and_files_are_said_as_the_command_says_them(teeth, tmp_path):
    with pytest.raises(ParameterError, match="has no option 'colour'"):
        dnekit.measure([teeth / TEETH[0]], "dne", colour="red")
    with pytest.raises(ParameterError, match="argument --preset: invalid choice: 'matlab'"):
        dnekit.measure([teeth / TEETH[0]], "dne", preset="matlab")
    with pytest.raises(ParameterError, match="unknown metric"):
        dnekit.measure([teeth / TEETH[0]], "dnee")
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    with pytest.raises(MeshError, match="broken.ply"):
        dnekit.measure([broken, teeth / TEETH[0]], "dne")
    frame = dnekit.measure([broken, teeth / TEETH[0]], "dne", keep_going=True)
    assert list(frame.file) == [str(teeth / TEETH[0])]
    assert list(frame.attrs["failures"]) == [str(broken)]


def test_import_dnekit_loads_nothing_heavy():
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys, dnekit; print([m for m in ('pandas', 'pymeshlab', 'plotly', 'shiny',"
            " 'numba', 'matplotlib') if m in sys.modules])",
        ],
        capture_output=True,
        text=True,
    )
    assert done.stdout.strip() == "[]", done.stdout + done.stderr


def test_what_is_said_of_a_mesh_object_names_the_mesh():
    from dnekit.mesh.shapes import icosphere

    ball = dnekit.Mesh(*icosphere(2), path="ball.ply")
    with pytest.warns(UserWarning) as said:
        frame = dnekit.measure([ball], ["dne", "rfi"])
    assert list(frame.file) == ["ball.ply"]
    assert said and all("dnekit-measure-" not in str(w.message) for w in said)
    assert any(str(w.message).startswith("ball.ply: not measured") for w in said), [
        str(w.message) for w in said
    ]
