"""One function a metric family at the top (`dnekit.dne`, `dnekit.rfi`, ...): each gives,
on a file, the value `dnekit metrics` gives with the same convention (the file read as that
convention's program reads it), and on a mesh object the value of the family function."""

from __future__ import annotations

import math

import pytest

import dnekit
from conftest import data_mesh
from dnekit.errors import ParameterError

TOOTH = str(data_mesh("Cercocebus_atys_89373.ply"))  # Rvcg's reading drops two of its faces


def measured(metrics, **options) -> dict:
    """`dnekit metrics`'s row of the tooth, as numbers."""
    return dnekit.measure([TOOTH], metrics, **options).iloc[0].to_dict()


@pytest.fixture(scope="module")
def row():
    with pytest.warns(UserWarning):
        frame = dnekit.measure([TOOTH], "all", orient="cervix", rfi_preset="molar")
    return frame.iloc[0].to_dict()


def test_each_family_gives_the_commands_value_on_a_file(row):
    assert dnekit.ariadne(TOOTH, 0.08)[0].total == row["ariadne_0.08"]
    assert dnekit.dne(TOOTH).dne == row["dne"]
    assert dnekit.rfi(TOOTH, "alpha_hull", orient="cervix").rfi == row["rfi"]
    assert dnekit.opcr(TOOTH, orient="cervix").opcr == row["opcr"]
    assert dnekit.opc(TOOTH, orient="cervix").opc == row["opc"]
    assert dnekit.slope(TOOTH, orient="cervix").slope == row["slope"]
    assert dnekit.arc(TOOTH).arc == row["arc"]
    assert dnekit.inclination(TOOTH, orient="cervix") == row["inclination"]
    assert dnekit.angularity(TOOTH, orient="cervix") == row["angularity"]
    assert dnekit.elevation(TOOTH, orient="cervix") == row["elevation"]
    assert dnekit.relief_rate(TOOTH, orient="cervix") == row["relief_rate"]
    assert dnekit.gamma(TOOTH, orient="cervix") == row["gamma"]


def test_the_file_is_read_as_the_conventions_program_reads_it():
    """MorphoTester reads the file as written (all 9,900 faces), molaR through Rvcg (9,898):
    the two DNEs are those of the command's two presets, and differ."""
    molar, morphotester = dnekit.dne(TOOTH), dnekit.dne(TOOTH, "morphotester")
    assert (molar.n_faces, morphotester.n_faces) == (9898, 9900)
    assert morphotester.dne == measured("dne", preset="morphotester")["dne"]
    assert molar.dne != morphotester.dne


def test_a_mesh_object_is_measured_as_it_is():
    mesh = dnekit.load_mesh(TOOTH)
    from dnekit.metrics.dne import dne

    assert dnekit.dne(mesh).dne == dne(mesh).dne
    assert dnekit.dne(mesh).n_faces == 9900  # not read again: no Rvcg reading
    upright = dnekit.rfi(mesh, orient="cervix")
    assert math.isfinite(upright.rfi) and upright.rfi > 0


def test_check_is_the_commands_row(tmp_path):
    row = dnekit.check(TOOTH)
    assert (row["measurable"], row["faces"], row["boundary_loops"]) == (1, 9900, 2)
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    said = dnekit.check(broken)
    assert said["measurable"] == 0 and said["problem"]


def test_a_wrong_argument_is_a_parameter_error():
    with pytest.raises(ParameterError, match="orient"):
        dnekit.rfi(TOOTH, orient="upside")
    with pytest.raises(ParameterError, match="not list"):
        dnekit.dne([TOOTH])
