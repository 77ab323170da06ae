"""Real teeth with the damage real scans carry, made from tests/data's molar_Tooth: a pinched
fold (one edge carrying four faces in two consistently wound pairs, as in three molars of a
published prosimian collection), a bow-tie vertex, flipped and repeated faces; and a Möbius
strip, a surface no winding can orient."""

from __future__ import annotations

import numpy as np

from conftest import data_mesh
from dnekit import Mesh, load_mesh


def tooth() -> Mesh:
    return load_mesh(data_mesh("molar_Tooth.ply"))


def interior_edge(mesh: Mesh) -> tuple[int, int, np.ndarray]:
    """An edge far from the margin (its two faces' vertices all interior), and its faces."""
    from dnekit.mesh.geometry import boundary_vertices

    on_border = boundary_vertices(mesh.faces, mesh.n_vertices)
    top = np.argsort(-mesh.vertices[:, 2])
    for vertex in top:
        faces = np.flatnonzero((mesh.faces == vertex).any(axis=1))
        for face in faces:
            row = mesh.faces[face]
            k = int(np.flatnonzero(row == vertex)[0])
            other = int(row[(k + 1) % 3])
            pair = faces[(mesh.faces[faces] == other).any(axis=1)]
            if len(pair) == 2 and not on_border[mesh.faces[pair]].any():
                return int(vertex), other, pair
    raise AssertionError("no interior edge")


def folded_tooth() -> Mesh:
    """The tooth with a pinched fold: a small tent of two faces raised on one interior edge
    (u, v), wound like the surface: four faces on that edge, two consistent pairs."""
    mesh = tooth()
    u, v, _ = interior_edge(mesh)
    middle = 0.5 * (mesh.vertices[u] + mesh.vertices[v])
    length = np.linalg.norm(mesh.vertices[u] - mesh.vertices[v])
    across = np.cross(mesh.vertices[v] - mesh.vertices[u], [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    p = middle + length * (0.3 * across + np.array([0, 0, 0.6]))
    q = middle + length * (-0.3 * across + np.array([0, 0, 0.6]))
    n = mesh.n_vertices
    # One tent face runs u -> v, the other v -> u: a consistent pair, as the tooth's two are.
    tent = np.array([[u, v, n], [v, u, n + 1]])
    return Mesh(np.vstack([mesh.vertices, p, q]), np.vstack([mesh.faces, tent]), path="folded")


def bowtie_tooth() -> Mesh:
    """The tooth with a small fan of two faces touching it at one interior vertex only."""
    mesh = tooth()
    u, _, _ = interior_edge(mesh)
    n = mesh.n_vertices
    base = mesh.vertices[u]
    extra = base + np.array([[0.05, 0.0, 0.3], [0.0, 0.05, 0.3], [-0.05, 0.0, 0.3]])
    fan = np.array([[u, n, n + 1], [u, n + 1, n + 2]])
    return Mesh(np.vstack([mesh.vertices, extra]), np.vstack([mesh.faces, fan]), path="bowtie")


def flipped_tooth(share: float = 0.05, seed: int = 3) -> tuple[Mesh, int]:
    """The tooth with `share` of its faces wound the other way, and how many."""
    mesh = tooth()
    faces = mesh.faces.copy()
    flipped = np.random.default_rng(seed).choice(len(faces), int(share * len(faces)), False)
    faces[flipped] = faces[flipped][:, ::-1]
    return Mesh(mesh.vertices, faces, path="flipped"), len(flipped)


def duplicated_tooth(count: int = 40, seed: int = 4) -> Mesh:
    """The tooth with `count` faces repeated at the end (their corners rotated)."""
    mesh = tooth()
    repeated = np.random.default_rng(seed).choice(mesh.n_faces, count, replace=False)
    faces = np.vstack([mesh.faces, mesh.faces[repeated][:, [1, 2, 0]]])
    return Mesh(mesh.vertices, faces, path="duplicated")


def mobius(segments: int = 24, width: float = 0.3) -> Mesh:
    """A Möbius strip: a band of `segments` quads, each two triangles, its ends joined with
    a half twist, so that the band has one side."""
    angles = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    rows = []
    for side in (-1.0, 1.0):
        offset = side * width * np.cos(angles / 2)
        rows.append(
            np.column_stack(
                [
                    (1 + offset) * np.cos(angles),
                    (1 + offset) * np.sin(angles),
                    side * width * np.sin(angles / 2),
                ]
            )
        )
    vertices = np.vstack(rows)  # 0..s-1 one edge of the band, s..2s-1 the other
    faces = []
    for k in range(segments):
        a, b = k, k + segments
        if k + 1 < segments:
            c, d = k + 1, k + 1 + segments
        else:  # the half twist: the band's two edges swap
            c, d = segments, 0
        faces += [[a, c, b], [b, c, d]]
    return Mesh(vertices, np.array(faces), path="mobius")


def sphere() -> Mesh:
    from dnekit.mesh.shapes import icosphere

    return Mesh(*icosphere(3), path="sphere")
