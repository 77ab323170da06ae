"""Constructed non-manifold surfaces for the conformance of doolkit's pairing of faces
(tests/data/networks/nonmanifold_*.ply; tools/networks_reference.R measures them with the
released doolkit):

- fin: a wavy sheet with a strip of faces standing on one of its inner grid lines (three
  faces on each of that line's edges);
- cross: two wavy sheets crossing along a shared inner line (four faces on each edge);
- book: three sheets meeting at one boundary line, like the pages of an open book (three
  faces on each edge of it).

    ./run python tools/nonmanifold_cases.py tests/data/networks
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import save_ply


def sheet(n: int, corner, along, across, bump: float = 0.15, phase: float = 0.0):
    """An n x n grid of squares (two triangles each) spanned by `along` and `across` from
    `corner`, lifted by a wave normal to both."""
    corner, along, across = (np.asarray(v, dtype=float) for v in (corner, along, across))
    normal = np.cross(along, across)
    normal /= np.linalg.norm(normal)
    u, v = np.meshgrid(np.arange(n + 1) / n, np.arange(n + 1) / n, indexing="ij")
    wave = bump * np.sin(3 * u + phase) * np.cos(2 * v - phase)
    points = corner + u[..., None] * along + v[..., None] * across + wave[..., None] * normal
    index = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return points.reshape(-1, 3), faces


def merged(*parts):
    """The parts as one mesh, vertices at the same position (to 1e-12) made one."""
    vertices = np.concatenate([p[0] for p in parts])
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    faces = np.concatenate([p[1] + o for p, o in zip(parts, offsets, strict=True)])
    keys = np.round(vertices / 1e-9).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    renumber = np.empty(len(order), dtype=np.int64)
    renumber[order] = np.arange(len(order))
    return Mesh(vertices[first[order]], renumber[inverse.reshape(-1)][faces])


def cases() -> dict[str, Mesh]:
    n = 12
    # the fin stands on the floor's grid line x = 0.5, where the floor is made flat
    flat_floor = sheet(n, (0, 0, 0), (1, 0, 0), (0, 1, 0), bump=0.0)
    fin = sheet(n, (0.5, 0, 0), (0, 1, 0), (0, 0, 0.5), bump=0.0)
    lifted = flat_floor[0].copy()
    lifted[:, 2] = 0.1 * np.sin(7 * lifted[:, 0]) * np.cos(5 * lifted[:, 1])
    lifted[np.isclose(flat_floor[0][:, 0], 0.5), 2] = 0.0
    fin_points = fin[0].copy()
    fin_points[:, 0] += 0.05 * np.sin(9 * fin_points[:, 2]) * np.cos(4 * fin_points[:, 1])
    fin_points[np.isclose(fin[0][:, 2], 0.0), 0] = 0.5
    first_fin = merged((lifted, flat_floor[1]), (fin_points[: (n + 1) * 7], fin[1][: n * 6]))
    # cross: a second sheet across the floor's line y = 0.5, standing at 60 degrees
    tilt = np.array([0.0, 0.5, 0.5 * np.sqrt(3)])
    upper = sheet(n, (0, 0.5, 0), (1, 0, 0), tilt, bump=0.0)
    lower = sheet(n, (0, 0.5, 0), (1, 0, 0), -tilt, bump=0.0)
    bumped = [part[0].copy() for part in (upper, lower)]
    for points in bumped:
        free = ~np.isclose(points[:, 1], 0.5) | ~np.isclose(points[:, 2], 0.0)
        points[free, 2] += 0.08 * np.sin(6 * points[free, 0])
    crossed = lifted.copy()
    crossed[np.isclose(flat_floor[0][:, 1], 0.5), 2] = 0.0
    cross = merged((crossed, flat_floor[1]), (bumped[0], upper[1]), (bumped[1], lower[1][:, ::-1]))
    # book: three pages on the line x = 0, z = 0 (along y)
    pages = []
    for k, angle in enumerate((0.2, 1.3, 2.5)):
        direction = (np.cos(angle), 0.0, np.sin(angle))
        points, faces = sheet(n, (0, 0, 0), direction, (0, 1, 0), bump=0.0)
        u = np.linalg.norm(points[:, [0, 2]], axis=1)
        normal = np.array([-np.sin(angle), 0.0, np.cos(angle)])
        points = points + (0.1 * np.sin(5 * u + k) * u)[:, None] * normal
        pages.append((points, faces))
    book = merged(*pages)
    return {"fin": first_fin, "cross": cross, "book": book}


def main() -> None:
    folder = Path(sys.argv[1])
    folder.mkdir(parents=True, exist_ok=True)
    for name, mesh in cases().items():
        save_ply(folder / f"nonmanifold_{name}.ply", mesh)
        print(name, mesh.n_vertices, mesh.n_faces)


if __name__ == "__main__":
    main()
