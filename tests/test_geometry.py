import numpy as np
import pytest

from conftest import data_mesh, data_mesh_names
from dnekit import load_mesh
from dnekit.mesh.geometry import (
    boundary_vertices,
    edge_face_groups,
    edge_graph,
    face_areas,
    face_normals,
    longest_boundary_loop,
    vertex_areas,
    vertex_normals,
)
from dnekit.mesh.shapes import grid, icosphere


def test_vertex_normal_is_unweighted_sum_of_unit_face_normals():
    # A big and a small face meeting at an edge: area weighting would tilt the normal.
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 10, 0], [0, -0.1, 0.1]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 3, 1]])
    normals = face_normals(vertices, faces)
    expected = (normals[0] + normals[1]) / np.linalg.norm(normals[0] + normals[1])
    np.testing.assert_allclose(vertex_normals(vertices, faces)[0], expected, atol=1e-15)


def test_vertex_areas_are_a_third_of_adjacent_faces():
    vertices, faces = grid(2, size=2.0)
    areas = vertex_areas(vertices, faces)
    assert areas.sum() == pytest.approx(face_areas(vertices, faces).sum(), rel=1e-15)
    assert areas.sum() == pytest.approx(4.0, rel=1e-14)
    # The centre vertex holds six of the eight half-squares: 6 * 0.5 / 3.
    assert areas[4] == pytest.approx(1.0, rel=1e-14)


def test_sphere_normals_point_outwards():
    vertices, faces = icosphere(2)
    np.testing.assert_array_less(0.99, (vertex_normals(vertices, faces) * vertices).sum(axis=1))


def test_boundary_and_edge_graph():
    vertices, faces = grid(2)
    assert boundary_vertices(faces, len(vertices)).sum() == 8
    graph = edge_graph(vertices, faces)
    assert graph.nnz == 2 * 16
    assert graph[0, 1] == 0.5


def _igl_loop(faces):
    import igl

    return np.asarray(igl.boundary_loop(np.ascontiguousarray(faces, dtype=np.int64)))


@pytest.mark.parametrize("name", data_mesh_names())
def test_longest_boundary_loop_is_igls_on_every_test_mesh(name):
    # The vertices in igl's order: the orientation's centroid and fitted plane are sums
    # over them, so the order decides their last bits (and the study's oriented tables).
    faces = load_mesh(data_mesh(name)).faces
    assert np.array_equal(longest_boundary_loop(faces), _igl_loop(faces))


def test_longest_boundary_loop_with_holes_ties_and_pinched_boundaries():
    _, faces = grid(12)
    rng = np.random.default_rng(3)
    # Holes of one square each (two faces out): several loops, some equally long.
    holes = faces[~np.isin(np.arange(len(faces)) // 2, [20, 45, 70, 100])]
    loops = longest_boundary_loop(holes)
    assert len(loops) == 4 * 12 and np.array_equal(loops, _igl_loop(holes))
    # Two sheets of one size, the second's vertices numbered first: igl takes the loop
    # of the smaller vertex.
    n = faces.max() + 1
    twins = np.vstack([faces + n, faces])
    assert longest_boundary_loop(twins)[0] == 0
    assert np.array_equal(longest_boundary_loop(twins), _igl_loop(twins))
    # Faces removed at random pinch the boundary at vertices (two loops meet): igl's own
    # walk decides there; the result must still be igl's, in any face order.
    for _ in range(50):
        kept = faces[rng.random(len(faces)) > rng.uniform(0.02, 0.3)]
        kept = kept[rng.permutation(len(kept))]
        assert np.array_equal(longest_boundary_loop(kept), _igl_loop(kept))
    # A fin (a third face on an interior edge) and a flap (two faces there): libigl's
    # pairing of the faces around a non-manifold edge decides, so libigl walks.
    edge = faces[40][:2]
    for extra in ([[edge[1], edge[0], n]], [[edge[1], edge[0], n], [edge[0], edge[1], n + 1]]):
        finned = np.vstack([faces, extra])
        assert np.array_equal(longest_boundary_loop(finned), _igl_loop(finned))
    # A closed surface has none.
    assert len(longest_boundary_loop(icosphere(1)[1])) == 0


def test_edge_face_groups_pair_every_incidence():
    _, faces = icosphere(2)
    edges, owners, starts = edge_face_groups(faces)
    sizes = np.diff(np.append(starts, len(owners)))
    assert (sizes == 2).all() and len(owners) == 3 * len(faces)
    for k in (0, len(edges) // 2, len(edges) - 1):
        group = owners[starts[k] : starts[k] + 2]
        assert all(set(edges[k]) <= set(faces[face]) for face in group)
    usable = np.arange(len(faces)) % 2 == 0
    _, kept, _ = edge_face_groups(faces, usable)
    assert set(kept) == set(np.flatnonzero(usable))
