"""Orienting crowns by their cervical margin: RFI and OPCR no longer depend on the pose."""

import csv

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import Mesh, load_mesh
from dnekit.cli import main
from dnekit.errors import MeshError
from dnekit.mesh.orient import cervix_orientation, faces_down
from dnekit.mesh.shapes import icosphere
from dnekit.metrics.opc import opcr
from dnekit.metrics.rfi import rfi

MOLARS = (
    "molar_Tooth.ply",
    "Cercocebus_atys_89373.ply",
    "callicebus_ariadne.ply",
    "Colobus_guereza_1938-9-9-4.ply",
)


def random_rotation(rng):
    q = rng.normal(size=4)
    a, b, c, d = q / np.linalg.norm(q)
    return np.array(
        [
            [a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
            [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
            [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d],
        ]
    )


@pytest.mark.parametrize("name", MOLARS)
def test_oriented_rfi_and_opcr_do_not_depend_on_the_input_pose(name):
    mesh = load_mesh(data_mesh(name))
    oriented = cervix_orientation(mesh).apply(mesh)
    expected_rfi, expected_opcr = rfi(oriented).rfi, opcr(oriented).opcr
    rng = np.random.default_rng(5)
    for _ in range(4):
        turned = Mesh(mesh.vertices @ random_rotation(rng).T + rng.uniform(-5, 5, 3), mesh.faces)
        again = cervix_orientation(turned).apply(turned)
        assert rfi(again).rfi == pytest.approx(expected_rfi, rel=0.01)
        assert opcr(again).opcr == pytest.approx(expected_opcr, rel=0.01)
    # The crown ends up above its margin, facing +Z.
    assert not faces_down(oriented)


def test_an_upside_down_crown_is_flagged_and_turned_up(tmp_path, capsys):
    tooth = load_mesh(data_mesh("molar_Tooth.ply"))
    assert not faces_down(tooth)
    flipped = tmp_path / "flipped.off"
    vertices = tooth.vertices * [1, -1, -1]  # turned 180 degrees about X
    flipped.write_text(
        f"OFF\n{len(vertices)} {tooth.n_faces} 0\n"
        + "".join(" ".join(repr(float(c)) for c in v) + "\n" for v in vertices)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in tooth.faces)
    )
    out = tmp_path / "o.csv"
    assert main(["opcr", str(flipped), "--output", str(out)]) == 0
    assert "flipped.off: the crown faces -Z" in capsys.readouterr().err
    assert main(["opcr", str(flipped), "--orient", "cervix", "--output", str(out)]) == 0
    assert "faces -Z" not in capsys.readouterr().err
    with open(out, newline="") as stream:
        (row,) = list(csv.DictReader(stream))
    rotation = np.array([float(v) for v in row["rotation"].split()]).reshape(3, 3)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    upright = cervix_orientation(tooth).apply(tooth)
    assert float(row["opcr"]) == pytest.approx(opcr(upright).opcr, rel=0.01)


def test_a_closed_surface_cannot_be_oriented_by_a_cervix():
    with pytest.raises(MeshError, match="ball.ply: the mesh has no boundary"):
        cervix_orientation(Mesh(*icosphere(2), path="ball.ply"))
    assert not faces_down(Mesh(*icosphere(2)))
