"""doolkit's relief measures: elevation, hypsometric profile, relief rate, gamma, shape
indices. doolkit's manual and README print no values for its example meshes, so these
are tested on surfaces whose values are known in closed form."""

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import Mesh, MeshError, ParameterError, load_mesh
from dnekit.mesh.shapes import grid, hemisphere, revolution
from dnekit.metrics.relief import (
    elevation,
    elevation_profile,
    face_elevations,
    gamma,
    relief_rate,
    shape_indices,
)


def ramp(n=100, rise=1.0):
    vertices, faces = grid(n)
    vertices[:, 2] = rise * vertices[:, 0]
    return Mesh(vertices, faces)


def test_elevation_is_measured_from_the_lowest_vertex():
    mesh = ramp()
    # doolkit's barycentres are single precision (Rvcg's vcgBary).
    assert elevation(mesh) == pytest.approx(0.5, rel=1e-7)
    moved = Mesh(mesh.vertices + [0, 0, 40.0], mesh.faces)
    assert elevation(moved) == pytest.approx(0.5, rel=1e-7)
    assert elevation(Mesh(mesh.vertices * 3, mesh.faces)) == pytest.approx(1.5, rel=1e-7)


def test_hypsometric_profile_of_an_even_ramp_is_a_straight_line():
    # A ramp whose faces all lie at different heights (a grid's rows would share them and
    # make the curve a staircase, whose slope doolkit's small window cannot read).
    vertices, faces = grid(200)
    rng = np.random.default_rng(5)
    vertices[:, :2] += rng.uniform(-0.002, 0.002, (len(vertices), 2))
    vertices[:, 2] = vertices[:, 0] + 0.3 * vertices[:, 1]
    profile = elevation_profile(Mesh(vertices, faces))
    # Elevations spread evenly: the sorted curve is the diagonal, its area half the square.
    # Heights x + 0.3 y of uniform x, y: a trapezoidal distribution over a range of 1.3, of
    # density 1 in its middle, where the curve (height percent against rank percent) rises
    # by 1 / 1.3; symmetric, so the area under it is half the square.
    assert profile.curve[0] == 0 and profile.curve[-1] == 100
    assert profile.curve[5] == pytest.approx(50, abs=0.5)
    assert profile.auc == pytest.approx(5000, rel=2e-3)
    assert profile.slope == pytest.approx(1 / 1.3, abs=0.02)


def test_hypsometric_profile_of_a_hemisphere():
    # Over a hemisphere's area, height is uniform (Archimedes): the area-weighted profile is
    # the diagonal. doolkit's profile counts faces, and this mesh has more faces high up.
    profile = elevation_profile(Mesh(*hemisphere(32, 128)))
    assert profile.auc > 5000


def test_relief_rate_of_a_ramp_and_of_the_lower_part():
    assert relief_rate(ramp()) == pytest.approx(0.5, abs=5e-3)
    assert relief_rate(ramp(), part="lower") == pytest.approx(0.5, abs=5e-3)
    # A cone: the part above the median face elevation is a smaller cone over its own base.
    cone = Mesh(*revolution(np.linspace(0, 1, 60), np.linspace(1, 0, 60), 128))
    assert 0 < relief_rate(cone) < 1
    assert relief_rate(Mesh(cone.vertices * 5, cone.faces)) == pytest.approx(relief_rate(cone))


def test_gamma_counts_faces_not_areas():
    # Flat faces at height 1 and steep ones lower down: gamma = their summed elevations.
    vertices, faces = grid(4)
    flat = Mesh(vertices + [0, 0, 1.0], faces)
    wall_vertices = vertices[:, [0, 2, 1]] * [1, 1, 0.5]  # a vertical strip, 0 to 0.5 high
    steep = Mesh(wall_vertices, faces)
    both = Mesh(
        np.vstack([flat.vertices, steep.vertices]),
        np.vstack([flat.faces, steep.faces + len(vertices)]),
    )
    heights = face_elevations(both)
    expected = heights[: len(faces)].sum() / heights[len(faces) :].sum()
    assert gamma(both) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(MeshError, match="no face steeper than 45 degrees"):
        gamma(Mesh(*grid(3), path="flat.ply"))


def test_shape_indices_of_a_rectangle():
    vertices, faces = grid(4, size=2.0)
    rectangle = Mesh(vertices * [3, 1, 1], faces)  # 6 wide (X), 2 long (Y): area 12
    indices = shape_indices(rectangle)
    assert indices.length == 2.0 and indices.area == pytest.approx(12.0)
    assert indices.form_factor == pytest.approx(12 / 4)
    assert indices.elongation == pytest.approx(2 * np.sqrt(12) / (2 * np.sqrt(np.pi)))
    assert indices.lemniscate == pytest.approx(np.pi * 4 / (4 * 12))
    # doolkit rounds the length to 2 decimals in the file's units (hypso()).
    tooth = load_mesh(data_mesh("molar_Tooth.ply"))
    assert shape_indices(tooth).length == round(float(np.ptp(tooth.vertices[:, 1])), 2)
    tiny = Mesh(tooth.vertices * 1e-3, tooth.faces, path="tiny.ply")
    with pytest.raises(MeshError, match="tiny.ply: the crown's length along Y \\(0.0"):
        shape_indices(tiny)


def test_invariances_and_bad_input():
    tooth = load_mesh(data_mesh("molar_Tooth.ply"))
    turn = np.radians(25)
    spin = np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]])
    turned = Mesh(tooth.vertices @ spin.T, tooth.faces)
    moved = Mesh(tooth.vertices + [5.0, 5.0, -9.0], tooth.faces)
    for function in (elevation, relief_rate, gamma):
        assert function(turned) == pytest.approx(function(tooth), rel=1e-9)
        assert function(moved) == pytest.approx(function(tooth), rel=1e-9)
    with pytest.raises(ParameterError, match="between 0 and 1"):
        relief_rate(tooth, quantile=1.5)
    with pytest.raises(ParameterError, match="unknown part 'middle'"):
        relief_rate(tooth, part="middle")
    with pytest.raises(MeshError, match="flat.ply: every face lies at the same height"):
        elevation_profile(Mesh(*grid(3), path="flat.ply"))
