"""Re-meshing by correspondence on real molars: the donor's triangles on the target."""

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import Mesh, clean_mesh, load_mesh
from dnekit.errors import MeshError
from dnekit.mesh.geometry import boundary_edges, face_areas
from dnekit.mesh.shapes import grid, icosphere
from dnekit.prep import decimate, hausdorff_distance, remesh
from dnekit.prep.correspondence import (
    crown_map,
    disk_map,
    read_donor_map,
    transfer,
    write_donor_map,
)
from dnekit.study.synthetic import DEFAULT_ROUGHNESS, GENERA, synthetic_molar


def prepared(name):
    clean = clean_mesh(load_mesh(data_mesh(name)), warn_components=False)
    return Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=name)


@pytest.fixture(scope="module")
def target():
    return prepared("callicebus_ariadne.ply")


def diagonal(mesh):
    return float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))


def distance_to_surface(points, mesh):
    import igl

    squared, _, _ = igl.point_mesh_squared_distance(points, mesh.vertices, mesh.faces)
    return np.sqrt(squared)


@pytest.mark.parametrize(
    "donor_name", ["Cercocebus_atys_89373.ply", "molar_Tooth.ply", "Colobus_guereza_1938-9-9-4.ply"]
)
def test_transfer_carries_the_donors_connectivity_onto_the_target(target, donor_name):
    donor = prepared(donor_name)
    moved = transfer(donor, target)
    result = moved.mesh
    # The donor's triangles, vertex for vertex (or all reversed, to keep the target's
    # winding), and its vertex count.
    assert result.n_vertices == donor.n_vertices and result.n_faces == donor.n_faces
    assert np.array_equal(result.faces, donor.faces) or np.array_equal(
        result.faces, donor.faces[:, ::-1]
    )
    # Every vertex on the target surface, and the two surfaces close everywhere.
    assert distance_to_surface(result.vertices, target).max() < 1e-9 * diagonal(target)
    assert hausdorff_distance(target, result) <= 0.02 * diagonal(target)
    assert len(boundary_edges(result.faces)) > 0  # still open
    # A few transferred triangles fold over the sharpest crests (at most 14 of 9,977
    # here; 5 with the harmonic map, which leaves tall cusps uncovered instead).
    assert moved.n_folded_faces <= 0.002 * result.n_faces
    assert 0 <= moved.misfit < 0.2
    # Uneven, foreign triangles: not the target's own.
    assert result.n_vertices != target.n_vertices
    again = transfer(donor, target)
    np.testing.assert_array_equal(again.mesh.vertices, result.vertices)
    assert (again.angle_degrees, again.reflected) == (moved.angle_degrees, moved.reflected)


def test_a_mirror_image_donor_is_mirrored_back(target):
    # The target's own mesh mirrored (a left tooth for a right one): the best match is the
    # mirrored disk, and every donor vertex lands on its own original position.
    mirrored = Mesh(target.vertices * [-1, 1, 1], target.faces[:, ::-1])
    moved = transfer(mirrored, target)
    assert moved.reflected
    assert moved.misfit < 1e-9
    assert np.abs(moved.mesh.vertices - target.vertices).max() < 1e-9 * diagonal(target)
    # The faces keep the target's winding.
    np.testing.assert_array_equal(moved.mesh.faces, target.faces)


def test_remesh_by_correspondence_is_the_transferred_mesh(target):
    donor = prepared("molar_Tooth.ply")
    np.testing.assert_array_equal(
        remesh(target, method="correspondence", donor=donor).vertices,
        transfer(donor, target).mesh.vertices,
    )
    with pytest.raises(Exception, match="needs a donor mesh"):
        remesh(target, method="correspondence")


def test_closed_and_multi_component_surfaces_get_a_clear_error(target):
    sphere = Mesh(*icosphere(3), path="ball.ply")
    with pytest.raises(MeshError, match="ball.ply: .*closed surface"):
        transfer(target, sphere)
    with pytest.raises(MeshError, match="donor mesh is a closed surface"):
        transfer(sphere, target)
    vertices, faces = grid(4)
    two = Mesh(
        np.vstack([vertices, vertices + 5]),
        np.vstack([faces, faces + len(vertices)]),
        path="two.ply",
    )
    with pytest.raises(MeshError, match="two.ply: .*one connected surface.*2 components"):
        transfer(target, two)


@pytest.mark.parametrize("method", ["stretch", "harmonic"])
def test_disk_map_has_no_folded_triangle_and_puts_the_rim_on_the_circle(target, method):
    uv = disk_map(target.vertices, target.faces, method)
    a, b, c = (uv[target.faces[:, k]] for k in range(3))
    signed = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert (signed > 0).all() or (signed < 0).all()
    rim = np.unique(boundary_edges(target.faces))
    np.testing.assert_allclose(np.linalg.norm(uv[rim], axis=1), 1.0, atol=1e-12)
    # The disk's triangles tile it: their areas sum to the polygon's area (just below pi).
    area = face_areas(np.column_stack([uv, np.zeros(len(uv))]), target.faces).sum()
    assert np.pi * 0.99 < area < np.pi


def area_ratio_spread(mesh, uv):
    """The 5th..95th percentile ratio of disk area to surface area over the faces."""
    flat = face_areas(np.column_stack([uv, np.zeros(len(uv))]), mesh.faces)
    ratio = flat / face_areas(mesh.vertices, mesh.faces)
    low, high = np.percentile(ratio, [5, 95])
    return high / low


def test_the_stretch_minimizing_map_spreads_the_area_more_evenly(target):
    harmonic = disk_map(target.vertices, target.faces, "harmonic")
    stretch = disk_map(target.vertices, target.faces, "stretch")
    assert area_ratio_spread(target, stretch) < 0.6 * area_ratio_spread(target, harmonic)
    with pytest.raises(Exception, match="unknown disk map 'lscm'"):
        disk_map(target.vertices, target.faces, "lscm")


def prepared_synthetic(genus, seed):
    """A synthetic molar as the study prepares it: rough, decimated to 10,000 faces."""
    molar = synthetic_molar(GENERA[genus][1], 60_000, seed, roughness=DEFAULT_ROUGHNESS)
    return decimate(molar, 10_000)


def test_a_flat_donor_covers_tall_cusps_within_the_bound():
    # Tall, sharp cusps (Saimiri-like) under a flat donor (Callicebus-like): a conformal
    # map squeezes the cusps into a small part of the disk, where few donor vertices land,
    # and the re-meshed crown cuts them off; the stretch-minimizing map does not.
    target = prepared_synthetic("synthetic_saimiri", 1)
    donor = prepared_synthetic("synthetic_callicebus", 2)
    bound = 0.02 * diagonal(target)
    by_map = {}
    for method in ("stretch", "harmonic"):
        moved = transfer(crown_map(donor, "donor", method), crown_map(target, "target", method))
        by_map[method] = hausdorff_distance(target, moved.mesh)
    assert by_map["stretch"] <= bound / 2
    assert by_map["stretch"] < 0.5 * by_map["harmonic"]


def test_a_prepared_crown_map_gives_the_same_transfer(target):
    donor = prepared("molar_Tooth.ply")
    direct = transfer(donor, target)
    reused = transfer(crown_map(donor, "donor"), crown_map(target))
    np.testing.assert_array_equal(direct.mesh.vertices, reused.mesh.vertices)
    assert (direct.angle_degrees, direct.reflected) == (reused.angle_degrees, reused.reflected)


def test_a_donor_map_read_back_gives_the_same_transfer_and_its_mesh_s_error(target, tmp_path):
    donor = prepared("molar_Tooth.ply")
    write_donor_map(tmp_path / "tooth.npz", donor)
    read = read_donor_map(tmp_path / "tooth.npz")
    made = crown_map(donor, "donor")
    for name in ("vertices", "faces", "uv", "unit"):
        assert getattr(read, name).tobytes() == getattr(made, name).tobytes()
    assert read.path == "molar_Tooth.ply"
    direct, reused = transfer(donor, target), transfer(read, target)
    assert direct.mesh.vertices.tobytes() == reused.mesh.vertices.tobytes()
    assert (direct.misfit, direct.angle_degrees) == (reused.misfit, reused.angle_degrees)
    # A mesh that cannot be mapped: its reason, naming the mesh, when the map is read.
    write_donor_map(tmp_path / "ball.npz", Mesh(*icosphere(2), path="ball.ply"))
    with pytest.raises(MeshError, match="^ball.ply: .*the donor mesh is a closed surface"):
        read_donor_map(tmp_path / "ball.npz")
    # Not a map: the file named.
    (tmp_path / "text.npz").write_text("no map")
    for bad in (tmp_path / "text.npz", tmp_path / "missing.npz"):
        with pytest.raises(MeshError, match=f"^{bad}: not a readable donor map"):
            read_donor_map(bad)
    np.savez(tmp_path / "partial.npz", uv=made.uv)
    with pytest.raises(MeshError, match="partial.npz: not a donor map: no vertices, faces, unit"):
        read_donor_map(tmp_path / "partial.npz")


def numpy_grid_points(grid, points_uv):
    # The bilinear read as NumPy computed it before the compiled loop (the reference).
    cells = grid.shape[0] - 1
    position = (np.clip(points_uv, -1.0, 1.0) + 1.0) * (cells / 2)
    cell = np.minimum(position.astype(np.int64), cells - 1)
    fraction = (position - cell)[:, :, None]
    i, j = cell[:, 0], cell[:, 1]
    lower = grid[i, j] * (1 - fraction[:, 1]) + grid[i, j + 1] * fraction[:, 1]
    upper = grid[i + 1, j] * (1 - fraction[:, 1]) + grid[i + 1, j + 1] * fraction[:, 1]
    return lower * (1 - fraction[:, 0]) + upper * fraction[:, 0]


def numpy_misfit(source, target):
    # The Procrustes misfit by NumPy's sums (the reference of the compiled sums).
    from dnekit.mesh.geometry import matrix_product
    from dnekit.numerics.eigen import symmetric_eigen

    x = source - source.mean(axis=0)
    y = target - target.mean(axis=0)
    cross = matrix_product(x.T, y)
    values, _ = symmetric_eigen(matrix_product(cross.T, cross)[None])
    singular = np.sqrt(np.maximum(values[0], 0.0))
    return float(1 - singular.sum() ** 2 / ((x * x).sum() * (y * y).sum()))


def test_the_turn_searchs_compiled_loops_give_numpys_bits(target):
    from dnekit.kernels.transfer import _pairwise_sum
    from dnekit.prep.correspondence import _misfits

    rng = np.random.default_rng(3)
    grid = crown_map(target).grid
    points = np.concatenate(
        [rng.uniform(-1.2, 1.2, (5000, 2)), np.array([[-1.0, -1.0], [1.0, 1.0], [0.0, 1.0]])]
    )
    assert np.array_equal(crown_map(target).grid_points(points), numpy_grid_points(grid, points))
    for n in (1, 2, 7, 8, 9, 127, 128, 129, 500, 1500, 4097):
        values = rng.standard_normal(n) * 10.0 ** rng.integers(-6, 6, n)
        assert _pairwise_sum(values, 0, n) == values.sum()
        source = rng.standard_normal((n, 3))
        targets = rng.standard_normal((4, n, 3)) * [1.0, 10.0, 0.1]
        misfits = _misfits(source, targets)
        # bit for bit (a single point's misfit is NaN, 0 / 0, in both)
        np.testing.assert_array_equal(misfits, [numpy_misfit(source, t) for t in targets])
