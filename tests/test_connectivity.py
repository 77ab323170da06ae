"""Answers kept by a mesh's faces (`dnekit.mesh.connectivity`): the same as computed afresh,
safe to change, and never an answer for other faces."""

import numpy as np

from dnekit.mesh import connectivity
from dnekit.mesh.geometry import boundary_edges, boundary_faces, edge_face_groups, edges
from dnekit.mesh.shapes import grid
from dnekit.metrics.opc import face_adjacency


def test_a_kept_answer_is_the_fresh_one_and_a_caller_may_change_it():
    _, faces = grid(6)
    first = boundary_edges(faces)
    assert len(first) == 24  # the 6 x 6 squares' rim
    first[:] = -1  # the caller's own copy
    again = boundary_edges(faces.copy())
    assert again.min() >= 0
    np.testing.assert_array_equal(again, boundary_edges.__wrapped__(faces))
    adjacency = face_adjacency(faces)
    adjacency.pairs[:] = 0
    np.testing.assert_array_equal(
        face_adjacency(faces).pairs, face_adjacency.__wrapped__(faces).pairs
    )


def test_other_faces_get_their_own_answer():
    _, faces = grid(4)
    before = edges(faces)
    changed = faces.copy()
    changed[0] = changed[0, ::-1]  # the same edges
    np.testing.assert_array_equal(edges(changed), before)
    changed = faces[1:]  # one face fewer: the corner's outer edge goes
    assert len(edges(changed)) == len(before) - 1 and [0, 1] not in edges(changed).tolist()
    assert edges(faces.astype(np.int32)).dtype == np.int32
    # The options are part of the key.
    n = int(faces.max()) + 1
    assert boundary_faces(faces, n, "leg").sum() > boundary_faces(faces, n, "none").sum() == 0
    assert boundary_faces(faces, n, mode="none").sum() == 0


def test_a_mask_that_keeps_every_face_is_the_kept_answer_and_others_are_not():
    _, faces = grid(4)
    whole = edge_face_groups(faces)
    for got, expected in zip(
        edge_face_groups(faces, np.ones(len(faces), bool)), whole, strict=True
    ):
        np.testing.assert_array_equal(got, expected)
    usable = np.arange(len(faces)) > 0
    _, owners, _ = edge_face_groups(faces, usable)
    assert len(owners) == 3 * (len(faces) - 1) and 0 not in owners


def test_only_the_last_meshes_and_only_small_ones_are_kept(monkeypatch):
    calls = []

    @connectivity.by_faces
    def corners(faces):
        calls.append(len(faces))
        return np.unique(faces)

    meshes = [grid(k)[1] for k in range(3, 3 + connectivity.CACHED_MESHES + 1)]
    for faces in meshes:
        corners(faces)
    corners(meshes[-1])
    assert len(calls) == len(meshes)
    corners(meshes[0])  # pushed out by the later ones
    assert len(calls) == len(meshes) + 1
    monkeypatch.setattr(connectivity, "MAX_CACHED_FACES", 10)
    corners(meshes[-1])
    corners(meshes[-1])
    assert len(calls) == len(meshes) + 3
