import struct

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import (
    InvalidCoordinatesError,
    Mesh,
    MeshReadError,
    NoFacesError,
    UnsupportedFormatError,
    load_mesh,
    save_ply,
)

ASCII_PLY = """ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
end_header
4.79815 0 0
0 1.1 0
0 0 1.3
1 1 1
3 0 1 2
3 1 3 2
"""


def write(path, text):
    path.write_text(text)
    return path


def test_ascii_ply_reads_text_at_full_precision(tmp_path):
    mesh = load_mesh(write(tmp_path / "m.ply", ASCII_PLY))
    assert mesh.vertices[0, 0] == 4.79815
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    assert mesh.faces.tolist() == [[0, 1, 2], [1, 3, 2]]
    assert mesh.normals is None


def test_ascii_ply_can_round_to_declared_type_like_meshlab(tmp_path):
    mesh = load_mesh(write(tmp_path / "m.ply", ASCII_PLY), round_to_declared=True)
    assert mesh.vertices[0, 0] == 4.798150062561035
    assert mesh.vertices[1, 1] == float(np.float32(1.1))


def test_real_morphotester_molar_keeps_text_digits():
    path = data_mesh("Colobus_guereza_1938-9-9-4.ply")
    mesh = load_mesh(path)
    assert mesh.vertices[0].tolist() == [4.79815, 5.80263, 18.7427]
    assert (mesh.n_vertices, mesh.n_faces) == (5109, 9992)
    rounded = load_mesh(path, round_to_declared=True)
    assert rounded.vertices[0, 0] == 4.798150062561035


def test_stored_vertex_normals_are_read():
    mesh = load_mesh(data_mesh("molar_Tooth.ply"))
    assert mesh.normals.shape == (5054, 3)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1, atol=1e-6)


def test_binary_ply_with_extra_face_properties():
    mesh = load_mesh(data_mesh("signdne_high.ply"))
    assert (mesh.n_vertices, mesh.n_faces) == (10080, 20000)
    assert mesh.faces.max() < mesh.n_vertices


def test_binary_roundtrip_is_exact(tmp_path):
    original = load_mesh(data_mesh("molar_Tooth.ply"))
    save_ply(tmp_path / "copy.ply", original)
    copy = load_mesh(tmp_path / "copy.ply")
    np.testing.assert_array_equal(copy.vertices, original.vertices)
    np.testing.assert_array_equal(copy.faces, original.faces)
    np.testing.assert_array_equal(copy.normals, original.normals)


def test_big_endian_binary_ply(tmp_path):
    header = (
        b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n"
        b"property double y\nproperty double z\nelement face 1\n"
        b"property list uchar int vertex_indices\nend_header\n"
    )
    body = struct.pack(">9d", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack(">B3i", 3, 0, 1, 2)
    (tmp_path / "be.ply").write_bytes(header + body)
    mesh = load_mesh(tmp_path / "be.ply")
    assert mesh.vertices[1].tolist() == [1, 0, 0] and mesh.faces.tolist() == [[0, 1, 2]]


def test_quads_are_triangulated_and_counted(tmp_path):
    text = "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n"
    mesh = load_mesh(write(tmp_path / "q.off", text))
    assert mesh.n_triangulated == 1
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 2]]


def test_mixed_polygon_ply_uses_general_path(tmp_path):
    text = ASCII_PLY.replace("element face 2", "element face 2").replace("3 1 3 2\n", "4 1 3 2 0\n")
    mesh = load_mesh(write(tmp_path / "mixed.ply", text))
    assert mesh.n_triangulated == 1
    assert mesh.faces.tolist() == [[0, 1, 2], [1, 3, 2], [1, 2, 0]]


def test_obj_with_normals_and_slashes(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n"
    mesh = load_mesh(write(tmp_path / "t.obj", text))
    assert mesh.faces.tolist() == [[0, 1, 2]]
    assert mesh.normals.tolist() == [[0, 0, 1]] * 3
    negative = load_mesh(write(tmp_path / "n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"))
    assert negative.faces.tolist() == [[0, 1, 2]]


def test_ascii_and_binary_stl_share_corners(tmp_path):
    triangles = np.array(
        [[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0], [0, 1, 0]]], dtype=float
    )
    lines = ["solid t"]
    for tri in triangles:
        lines += ["facet normal 0 0 1", "outer loop"]
        lines += [f"vertex {x} {y} {z}" for x, y, z in tri]
        lines += ["endloop", "endfacet"]
    lines.append("endsolid t")
    ascii_mesh = load_mesh(write(tmp_path / "a.stl", "\n".join(lines)))
    body = b"".join(struct.pack("<12fH", 0, 0, 1, *tri.ravel(), 0) for tri in triangles)
    (tmp_path / "b.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 2) + body)
    binary_mesh = load_mesh(tmp_path / "b.stl")
    for mesh in (ascii_mesh, binary_mesh):
        assert mesh.n_vertices == 4
        assert mesh.faces.tolist() == [[0, 1, 2], [1, 3, 2]]


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(MeshReadError, match="nowhere.ply: no such file"):
        load_mesh(tmp_path / "nowhere.ply")


def test_unsupported_format_lists_formats(tmp_path):
    with pytest.raises(UnsupportedFormatError, match=r"m\.xyz.*\.ply, \.obj, \.stl, \.off"):
        load_mesh(write(tmp_path / "m.xyz", "1 2 3"))


def test_truncated_ascii_ply(tmp_path):
    text = ASCII_PLY[: ASCII_PLY.index("3 1 3 2")]
    with pytest.raises(MeshReadError, match="t.ply: file is truncated.*1 of 2 face"):
        load_mesh(write(tmp_path / "t.ply", text))


def test_truncated_binary_ply(tmp_path):
    data = data_mesh("callicebus_ariadne.ply").read_bytes()
    (tmp_path / "cut.ply").write_bytes(data[: len(data) // 2])
    with pytest.raises(MeshReadError, match="cut.ply: file is truncated"):
        load_mesh(tmp_path / "cut.ply")


def test_garbage_is_a_read_error(tmp_path):
    with pytest.raises(MeshReadError, match="g.ply"):
        load_mesh(write(tmp_path / "g.ply", "this is not a mesh"))
    with pytest.raises(MeshReadError, match="g2.ply: malformed PLY"):
        load_mesh(write(tmp_path / "g2.ply", ASCII_PLY.replace("1.1", "one")))


def test_point_cloud_is_rejected(tmp_path):
    text = ASCII_PLY.replace("element face 2", "element face 0").split("3 0 1 2")[0]
    with pytest.raises(NoFacesError, match="p.ply: no faces"):
        load_mesh(write(tmp_path / "p.ply", text))


def test_nan_coordinates_are_rejected(tmp_path):
    with pytest.raises(InvalidCoordinatesError, match="nan.ply: 1 vertices have NaN"):
        load_mesh(write(tmp_path / "nan.ply", ASCII_PLY.replace("1.1", "nan")))
    with pytest.raises(InvalidCoordinatesError, match="inf.off"):
        load_mesh(write(tmp_path / "inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"))


def test_face_index_out_of_range(tmp_path):
    with pytest.raises(MeshReadError, match="refers to vertex 7"):
        load_mesh(write(tmp_path / "i.ply", ASCII_PLY.replace("3 1 3 2", "3 1 7 2")))


def test_save_ply_leaves_no_partial_file(tmp_path):
    mesh = Mesh(np.eye(3), np.array([[0, 1, 2]]))
    save_ply(tmp_path / "ok.ply", mesh)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.ply"]
