"""ARC (area-relative curvature) as molaR 6.0 and doolkit 1.42 compute it."""

import numpy as np
import pytest

from conftest import TEST_DATA, data_mesh
from dnekit import Mesh, MeshError, ParameterError, load_mesh
from dnekit.mesh.rvcg import rvcg_read
from dnekit.mesh.shapes import grid, hemisphere, icosphere
from dnekit.metrics.arc import HEMISPHERE_CURVATURE, arc, face_max_magnitude, vcg_mean_curvature


def tooth():
    return load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)


def test_molar_arc_of_tooth():
    # molaR 6.0's built vignette (inst/doc/molaR_vignette.html), ARC(Tooth):
    # Mean ARC = 1.593289, Mean Positve ARC = 2.841305, Mean Negative ARC = -2.699952.
    result = arc(tooth(), "molar")
    assert round(result.arc, 6) == 1.593289
    assert round(result.arc_positive, 6) == 2.841305
    assert round(result.arc_negative, 6) == -2.699952
    # Boundary faces and the 1 % at either end are set to 0 and still count in the mean.
    assert (result.face_values == 0).sum() > 0.02 * len(result.face_values)
    assert result.arc == pytest.approx(result.face_values.mean())


def test_doolkit_clamps_instead_of_zeroing():
    molar, doolkit = arc(tooth(), "molar"), arc(tooth(), "doolkit")
    # No face of doolkit's lies beyond its quantiles: they were clamped, not dropped.
    nonzero = doolkit.face_values[doolkit.face_values != 0]
    assert nonzero.max() == pytest.approx(np.quantile(nonzero, 1.0))
    assert doolkit.arc != molar.arc
    assert abs(doolkit.arc - molar.arc) < 0.2 * molar.arc


def test_sphere_curvature_and_hemisphere_arc_in_closed_form():
    vertices, faces = icosphere(4)
    # VCGlib's mean curvature of a sphere of radius r is 1 / r, positive on the convex side.
    assert np.allclose(vcg_mean_curvature(3.0 * vertices, faces), 1 / 3.0, rtol=1e-2)
    # A hemisphere of radius r has area 2 pi r^2: ARC = (1 / r) sqrt(2 pi r^2) / 2.4481.
    dome = Mesh(*hemisphere(32, 128))
    expected = np.sqrt(2 * np.pi) / HEMISPHERE_CURVATURE
    for preset in ("molar", "doolkit"):
        values = arc(dome, preset).face_values
        assert np.median(values[values != 0]) == pytest.approx(expected, rel=2e-3), preset


def test_a_plane_has_arc_zero():
    vertices, faces = grid(6)
    vertices[:, 2] = 0.2 * vertices[:, 0] - 0.1 * vertices[:, 1]
    for preset in ("molar", "doolkit"):
        # Zero but for the single-precision rounding of the coordinates (Rvcg's).
        result = arc(Mesh(vertices, faces), preset)
        assert abs(result.arc) < 1e-6


def test_face_value_is_the_corner_of_largest_magnitude():
    values = np.array([0.5, -2.0, 1.0, 2.0])
    faces = np.array([[0, 1, 2], [2, 0, 3], [1, 3, 0]])
    assert face_max_magnitude(values, faces).tolist() == [-2.0, 2.0, -2.0]


def test_invariances_and_molars_dependence_on_position():
    mesh = tooth()
    reference = {preset: arc(mesh, preset).arc for preset in ("molar", "doolkit")}
    turn = np.radians(40)
    spin = np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]])
    for variant in (
        Mesh(mesh.vertices @ spin.T, mesh.faces),
        Mesh(mesh.vertices * 7.0, mesh.faces),
        Mesh(mesh.vertices + [2.0, -1.0, 3.0], mesh.faces),
    ):
        for preset, value in reference.items():
            # Equal but for the single-precision rounding of the moved coordinates.
            assert arc(variant, preset).arc == pytest.approx(value, rel=1e-6), preset
    # molaR scales the mesh by its position-dependent centroid size: moved
    # far from the origin, the crown shrinks below VCGlib's single-precision area limit and
    # every curvature becomes 0, as in molaR; dnekit says so. doolkit's ARC is unaffected.
    far = Mesh(mesh.vertices + [1000.0, 0, 0], mesh.faces, path="far.ply")
    with pytest.warns(UserWarning, match="far.ply: 5054 of 5054 vertices have a Voronoi area"):
        assert arc(far, "molar").arc == 0.0
    assert arc(far, "doolkit").arc == pytest.approx(reference["doolkit"], rel=1e-4)
    # doolkit works in the file's units: a crown in metres is below the limit.
    small = Mesh(mesh.vertices * 1e-3, mesh.faces, path="metres.ply")
    with pytest.warns(UserWarning, match="metres.ply: .* frame of doolkit"):
        assert arc(small, "doolkit").arc == 0.0


def test_boundary_modes_and_bad_input():
    mesh = tooth()
    vertex, leg, none = (arc(mesh, "molar", boundary).arc for boundary in ("vertex", "leg", "none"))
    assert len({vertex, leg, none}) == 3
    with pytest.raises(ParameterError, match="unknown boundary 'edge'"):
        arc(mesh, boundary="edge")
    with pytest.raises(ParameterError, match="within \\[0, 1\\]"):
        arc(mesh, "molar", value_range=(-5, 5))
    # doolkit takes a range outside [0, 1] as limits on the ARC values themselves.
    clamped = arc(mesh, "doolkit", value_range=(-1.0, 1.5)).face_values
    assert clamped.min() >= -1.0 and clamped.max() <= 1.5
    collapsed = Mesh(np.zeros((3, 3)), np.array([[0, 1, 2]]), path="dot.ply")
    with pytest.raises(MeshError, match="dot.ply: the mesh has no extent"):
        arc(collapsed, "molar")
    with pytest.raises(MeshError, match="dot.ply: the surface has no area"):
        arc(collapsed, "doolkit")


@pytest.mark.parametrize("preset", ["molar", "doolkit"])
def test_single_precision_is_double_precision_where_no_triangle_is_a_sliver(preset):
    mesh = rvcg_read(load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True))
    single, double = arc(mesh, preset), arc(mesh, preset, precision="double")
    for name in ("arc", "arc_positive", "arc_negative"):
        assert getattr(single, name) == pytest.approx(getattr(double, name), rel=1e-6), name
    assert not np.array_equal(single.face_values, double.face_values)


def test_a_sliver_triangle_moves_double_precision_arc_in_the_third_digit():
    # doolkit's cusp surface holds a triangle with an angle of 6.5e-6 degrees: VCGlib's
    # single precision (tests/test_doolkit.py: doolkit's own values to 1e-6) and a double
    # computation part there.
    mesh = rvcg_read(load_mesh(TEST_DATA / "doolkit" / "doolkit_cusp.ply", round_to_declared=True))
    single, double = arc(mesh, "doolkit"), arc(mesh, "doolkit", precision="double")
    assert 1e-3 < abs(single.arc - double.arc) / single.arc < 1e-2
