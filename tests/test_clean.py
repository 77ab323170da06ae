import numpy as np
import pytest

from conftest import data_mesh
from dnekit import EmptyMeshError, Mesh, clean_mesh, load_mesh
from dnekit.mesh.geometry import face_areas
from dnekit.mesh.shapes import grid

STRIP = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0]], dtype=float)


def test_isolated_vertex_removal_is_a_single_pass():
    # Vertices 0 and 4 are in one face each; removing them with their faces leaves
    # vertices 1, 2, 3 in a single face, and the reference keeps them.
    faces = np.array([[0, 1, 2], [1, 3, 2], [2, 3, 4]])
    clean = clean_mesh(Mesh(STRIP, faces))
    assert clean.vertex_index.tolist() == [1, 2, 3]
    assert clean.faces.tolist() == [[0, 2, 1]]
    assert (clean.report.n_isolated_vertices, clean.report.n_isolated_faces) == (2, 2)


def test_unreferenced_zero_area_and_duplicate_faces_are_dropped_and_counted():
    vertices, faces = grid(3)
    extra = np.array([[9.0, 9, 9]])
    faces_with_junk = np.concatenate(
        [
            faces,
            [[0, 0, 1]],  # repeats a vertex: zero area
            [[0, 1, 2]],  # three collinear grid vertices: zero area
            faces[:2],  # exact duplicates (any rotation of the corners)
            [faces[2][[1, 2, 0]]],
        ]
    )
    clean = clean_mesh(Mesh(np.vstack([vertices, extra]), faces_with_junk))
    report = clean.report
    assert report.n_unreferenced_vertices == 1
    assert report.n_zero_area_faces == 2
    assert report.n_duplicate_faces == 3
    assert clean.n_faces == len(faces) - report.n_isolated_faces
    assert report.n_isolated_vertices == 2  # the two grid corners held by one face


def test_result_is_centred_with_unit_area():
    vertices, faces = grid(4, size=7.0)
    clean = clean_mesh(Mesh(vertices + [3, -2, 5], faces))
    np.testing.assert_allclose(clean.vertices.mean(axis=0), 0, atol=1e-15)
    assert face_areas(clean.vertices, clean.faces).sum() == pytest.approx(1, rel=1e-14)
    back = clean.vertices / clean.scale + clean.center
    np.testing.assert_allclose(back, (vertices + [3, -2, 5])[clean.vertex_index], atol=1e-13)


def test_morphotester_molar_zero_area_faces():
    # This MorphoTester sample has faces that repeat a vertex.
    clean = clean_mesh(load_mesh(data_mesh("Cercocebus_atys_89373.ply")))
    assert clean.report.n_zero_area_faces == 2
    assert clean.n_faces == 9900 - 2 - clean.report.n_isolated_faces


def test_cleaning_everything_away_is_an_error():
    mesh = Mesh(STRIP[:3], np.array([[0, 1, 2]]), path="lonely.ply")
    with pytest.raises(EmptyMeshError, match="lonely.ply: no faces are left after cleaning"):
        clean_mesh(mesh)


def test_several_components_warn():
    vertices, faces = grid(3)
    two = Mesh(
        np.vstack([vertices, vertices + [5, 0, 0]]),
        np.vstack([faces, faces + len(vertices)]),
        path="two.ply",
    )
    with pytest.warns(UserWarning, match="two.ply: the mesh has 2 connected components"):
        clean = clean_mesh(two)
    assert clean.report.n_components == 2
