"""Simple analytic test surfaces: an icosphere and a triangulated grid."""

from __future__ import annotations

import numpy as np


def icosphere(subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Unit sphere from a subdivided icosahedron, faces wound outwards.

    Examples
    --------
    >>> V, F = icosphere(1)
    >>> V.shape, F.shape
    ((42, 3), (80, 3))
    """
    t = (1 + 5**0.5) / 2
    vertices = [
        [-1, t, 0],
        [1, t, 0],
        [-1, -t, 0],
        [1, -t, 0],
        [0, -1, t],
        [0, 1, t],
        [0, -1, -t],
        [0, 1, -t],
        [t, 0, -1],
        [t, 0, 1],
        [-t, 0, -1],
        [-t, 0, 1],
    ]
    faces = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ]
    vertices = [np.array(v, dtype=float) / np.linalg.norm(v) for v in vertices]

    def midpoint(a, b, cache):
        key = (min(a, b), max(a, b))
        if key not in cache:
            m = vertices[a] + vertices[b]
            vertices.append(m / np.linalg.norm(m))
            cache[key] = len(vertices) - 1
        return cache[key]

    for _ in range(subdivisions):
        cache: dict[tuple[int, int], int] = {}
        refined = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b, cache), midpoint(b, c, cache), midpoint(c, a, cache)
            refined += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = refined
    return np.array(vertices), np.array(faces, dtype=np.int64)


def grid(n: int = 10, size: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A flat n x n grid of squares in the XY plane, each split into two triangles, wound
    so that the normals point to +Z.

    Examples
    --------
    >>> V, F = grid(2)
    >>> V.shape, F.shape
    ((9, 3), (8, 3))
    """
    u = np.linspace(0.0, size, n + 1)
    x, y = np.meshgrid(u, u, indexing="xy")
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    index = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return vertices, faces


def revolution(radii, heights, segments: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """An open surface of revolution about Z: rings of the given radii at the given heights
    (the first radius 0 for an apex), `segments` vertices a ring, wound so that the normals
    point away from the axis and up, the last ring its boundary.

    Examples
    --------
    >>> V, F = revolution([0.0, 1.0], [1.0, 0.0], segments=4)     # a four-sided pyramid
    >>> V.shape, F.shape
    ((5, 3), (4, 3))
    """
    radii, heights = np.asarray(radii, float), np.asarray(heights, float)
    angles = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    apex = radii[0] == 0
    rings = range(1, len(radii)) if apex else range(len(radii))
    vertices = [[0.0, 0.0, heights[0]]] if apex else []
    start = {}
    for ring in rings:
        start[ring] = len(vertices)
        vertices += [
            [radii[ring] * np.cos(a), radii[ring] * np.sin(a), heights[ring]] for a in angles
        ]
    faces = []
    for ring in rings:
        for j in range(segments):
            a, b = start[ring] + j, start[ring] + (j + 1) % segments
            if ring == 1 and apex:
                faces.append([0, a, b])
            elif ring > 0 and (ring - 1) in start:
                c, d = start[ring - 1] + j, start[ring - 1] + (j + 1) % segments
                faces += [[c, a, b], [c, b, d]]
    return np.array(vertices), np.array(faces, dtype=np.int64)


def hemisphere(rings: int = 32, segments: int = 128) -> tuple[np.ndarray, np.ndarray]:
    """The upper unit hemisphere as a surface of revolution (apex on top, the equator its
    boundary).

    Examples
    --------
    >>> V, F = hemisphere(2, 8)
    >>> bool(np.allclose(np.linalg.norm(V, axis=1), 1.0)), round(float(V[:, 2].min()), 12)
    (True, 0.0)
    """
    polar = np.linspace(0.0, np.pi / 2, rings + 1)
    return revolution(np.sin(polar), np.cos(polar), segments)
