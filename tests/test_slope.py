"""Slope, inclination and angularity: molaR's and doolkit's definitions."""

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import Mesh, MeshError, ParameterError, load_mesh
from dnekit.mesh.shapes import grid, hemisphere, revolution
from dnekit.metrics.slope import angularity, face_inclinations, inclination, slope


def turned_about_z(vertices, degrees):
    turn = np.radians(degrees)
    spin = np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]])
    return vertices @ spin.T


def test_molar_slope_of_tooth():
    # molaR 6.0's built vignette (inst/doc/molaR_vignette.html): Slope(Tooth) = 75.48422.
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    result = slope(tooth, "molar")
    assert round(result.slope, 5) == 75.48422
    assert not result.inverted
    # molaR's face slopes are whole degrees.
    assert np.array_equal(result.face_slopes, np.round(result.face_slopes))


@pytest.mark.parametrize("tilt", [10.0, 30.0, 45.0, 60.0, 89.0])
def test_a_tilted_plane_has_its_tilt_as_slope(tilt):
    vertices, faces = grid(6)
    vertices[:, 2] = np.tan(np.radians(tilt)) * vertices[:, 0]
    plane = Mesh(turned_about_z(vertices, 17.0), faces)
    assert slope(plane, "molar").slope == pytest.approx(tilt, abs=1e-9)
    assert slope(plane, "doolkit").slope == pytest.approx(tilt, rel=1e-12)
    # doolkit's inclination keeps the side the face looks to: 90 + (90 - tilt) facing up.
    assert inclination(plane) == pytest.approx(180 - tilt, rel=1e-12)


def test_a_surface_facing_down_is_flagged_inverted():
    vertices, faces = grid(4)
    vertices[:, 2] = 0.3 * vertices[:, 0]
    tilt = np.degrees(np.arctan(0.3))
    flipped = Mesh(vertices, faces[:, ::-1])  # wound the other way: facing down
    result = slope(flipped, "molar")
    assert result.inverted and result.slope == round(180 - tilt)
    assert not slope(Mesh(vertices, faces), "molar").inverted
    # doolkit's slope does not see the side a face looks to; its inclination does.
    assert slope(flipped, "doolkit").slope == pytest.approx(tilt)
    assert inclination(flipped) == pytest.approx(tilt)


def test_hemisphere_slope_in_closed_form():
    # The mean of the polar angle over the upper hemisphere's area is exactly 1 radian.
    vertices, faces = hemisphere(48, 192)
    assert slope(Mesh(vertices, faces), "molar").slope == pytest.approx(np.degrees(1), abs=0.1)


def test_cone_slope_is_its_side_angle():
    # Every face of a cone z = h (1 - r / R) leans by atan(h / R).
    vertices, faces = revolution(np.linspace(0, 1, 30), np.linspace(0.5, 0, 30), 256)
    cone = Mesh(vertices, faces)
    assert slope(cone, "doolkit").slope == pytest.approx(np.degrees(np.arctan(0.5)), rel=1e-4)
    faces_inclination = face_inclinations(cone)
    assert np.allclose(faces_inclination, 180 - np.degrees(np.arctan(0.5)), rtol=1e-3)


def test_invariances():
    tooth = load_mesh(data_mesh("molar_Tooth.ply"))
    reference = {name: function(tooth) for name, function in FUNCTIONS.items()}
    moved = Mesh(tooth.vertices + [3.0, -7.0, 11.0], tooth.faces)
    turned = Mesh(turned_about_z(tooth.vertices, 33.0), tooth.faces)
    scaled = Mesh(tooth.vertices * 25.0, tooth.faces)
    for name, function in FUNCTIONS.items():
        # Angularity's vertex normals are Rvcg's, in single precision.
        tolerance = 1e-6 if name == "angularity" else 1e-9
        assert function(moved) == pytest.approx(reference[name], rel=tolerance), name
        assert function(turned) == pytest.approx(reference[name], rel=tolerance), name
        if name != "angularity":
            assert function(scaled) == pytest.approx(reference[name], rel=1e-9), name
    # doolkit's angularity puts degrees on the vertical axis beside X and Y in the file's
    # units, so it is not scale-free: a larger crown has gentler slopes of slope.
    assert angularity(scaled) < reference["angularity"] - 5


FUNCTIONS = {
    "molar": lambda mesh: slope(mesh, "molar").slope,
    "doolkit": lambda mesh: slope(mesh, "doolkit").slope,
    "inclination": inclination,
    "angularity": angularity,
}


def test_angularity_of_a_plane_is_zero_and_of_a_crown_positive():
    vertices, faces = grid(5)
    vertices[:, 2] = 0.4 * vertices[:, 1]
    # Zero but for single precision's noise in the vertex normals, as in doolkit.
    assert angularity(Mesh(vertices, faces)) == pytest.approx(0.0, abs=1e-3)
    assert angularity(load_mesh(data_mesh("molar_Tooth.ply"))) > 10


def test_bad_input_is_one_clear_error():
    vertices, faces = grid(2)
    with pytest.raises(ParameterError, match="unknown preset 'R'; choose one of molar, doolkit"):
        slope(Mesh(vertices, faces), "R")
    collapsed = Mesh(np.zeros_like(vertices), faces, path="dot.ply")
    with pytest.raises(MeshError, match="dot.ply: every face has zero area"):
        slope(collapsed)
    # Normals are taken in a frame of unit extent: any unit gives the same slope.
    vertices[:, 2] = 0.5 * vertices[:, 1]
    for scale in (1e-300, 1e-100, 1e200, 1e300):
        assert slope(Mesh(vertices * scale, faces)).slope == slope(Mesh(vertices, faces)).slope


def test_a_vertex_without_a_normal_leaves_only_its_faces_out_of_angularity():
    from dnekit.metrics.slope import face_angularity

    V, F = grid(5)
    V[:, 2] = 0.3 * np.sin(2 * V[:, 0]) * np.cos(V[:, 1])
    plain = face_angularity(Mesh(V, F))
    # One more vertex, on the middle of an edge, in two faces of zero area only: its
    # normal is zero in single precision (as Rvcg computes it), so it has no slope.
    a, b = F[0, 0], F[0, 1]
    extra = len(V)
    W = np.vstack([V, 0.5 * (V[a] + V[b])])
    G = np.vstack([F, [[a, extra, b], [b, extra, a]]])
    with pytest.warns(UserWarning, match="1 of 37 vertices have no normal in single precision"):
        found = face_angularity(Mesh(W, G))
    assert np.isnan(found[-2:]).all()
    # The other faces as they were (to the last bits of Rvcg's single-precision normals,
    # taken about the mesh's centre, which the extra vertex moves).
    assert found[:-2] == pytest.approx(plain, rel=1e-9)
    with pytest.warns(UserWarning):
        assert angularity(Mesh(W, G)) == pytest.approx(float(np.nanmean(plain)), rel=1e-9)


def test_every_metric_of_a_real_tooth_turned_by_its_cervix(tmp_path, capsys):
    # Turned, one vertex of this tooth has faces whose single-precision normals cancel:
    # angularity leaves its faces out, with a warning, and every metric is measured.
    import csv

    from dnekit.cli import main

    out = tmp_path / "all.csv"
    tooth = str(data_mesh("Theropithecus_gelada_1963-58.ply"))
    code = main(["metrics", tooth, "--metrics", "all", "--orient", "cervix", "-o", str(out)])
    assert code == 0
    assert "1 of 5135 vertices have no normal in single precision" in capsys.readouterr().err
    row = next(csv.DictReader(out.open()))
    assert 0 < float(row["angularity"]) < 90
