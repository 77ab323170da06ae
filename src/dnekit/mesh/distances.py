"""Distances from a block of query vertices to the vertices after it, within a radius.

Nothing here builds an n x n matrix: the caller takes the query vertices in blocks of
consecutive indices, and each block yields the distances from its vertices to every vertex
with an index at least the block's first (the upper part of the symmetric distance matrix;
the caller uses each pair for both of its vertices). Vertices should be in a spatially
coherent order (see `spatial_order`) so that a block is a compact patch of the surface.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ..presets import check_choice
from .geometry import edge_graph

DISTANCES = ("geodesic", "euclidean")


def spatial_order(vertices: np.ndarray, group: int = 16) -> np.ndarray:
    """A permutation of the vertices that keeps near vertices near in the order.

    It is the leaf order of a k-d tree whose every split falls on a multiple of `group`
    from the start of its part, so that each run of `group` consecutive vertices (from
    index 0) is one leaf, a compact patch: the geodesic kernel takes its sources that many
    at a time, and the Euclidean one its blocks. Each part is split across its widest
    extent; one sort a level (parts first, then the coordinate) does all parts at once.

    Examples
    --------
    >>> points = np.column_stack([np.arange(8.0), np.zeros(8), np.zeros(8)])[::-1]
    >>> [sorted(points[spatial_order(points, 2)[i:i + 2], 0].tolist()) for i in (0, 2, 4, 6)]
    [[0.0, 1.0], [2.0, 3.0], [4.0, 5.0], [6.0, 7.0]]
    """
    n = len(vertices)
    order = np.arange(n)
    starts = np.array([0])
    while True:
        sizes = np.diff(np.append(starts, n))
        split = sizes > group
        if not split.any():
            return order
        coordinates = vertices[order]
        part = np.repeat(np.arange(len(starts)), sizes)
        extent = np.maximum.reduceat(coordinates, starts) - np.minimum.reduceat(coordinates, starts)
        key = coordinates[np.arange(n), np.argmax(extent, axis=1)[part]]
        # Parts that are single leaves already keep their order.
        key = np.where(split[part], key, np.arange(n))
        order = order[np.lexsort((key, part))]
        middles = starts[split] + group * -(-sizes[split] // (2 * group))
        starts = np.sort(np.concatenate([starts, middles]))


def upper_distance_blocks(
    vertices: np.ndarray,
    faces: np.ndarray,
    radius: float,
    distance: str,
    blocks: list[tuple[int, int]],
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Yield (start, stop, distances) with distances[a, b] = d(start + a, start + b).

    Parameters
    ----------
    vertices, faces : arrays of the mesh
    radius : float
        Distances at or beyond it may be reported as inf; ``np.inf`` computes them all.
    distance : "geodesic" or "euclidean"
        Geodesic: shortest path along mesh edges weighted by their Euclidean length
        (Dijkstra); vertices of other components are unreachable (inf).
    blocks : list of (start, stop)
        The blocks of query vertices start..stop-1.

    Examples
    --------
    >>> V = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]]); F = np.array([[0, 1, 2]])
    >>> [d.shape for _, _, d in upper_distance_blocks(V, F, np.inf, "geodesic", [(0, 2), (2, 3)])]
    [(2, 3), (1, 1)]
    """
    check_choice("distance", distance, DISTANCES)
    # Imported here: only the NumPy engine needs them, and scipy.spatial alone costs every
    # process that starts dnekit about 80 ms.
    from scipy.sparse.csgraph import dijkstra
    from scipy.spatial.distance import cdist

    graph = edge_graph(vertices, faces) if distance == "geodesic" else None
    for start, stop in blocks:
        if graph is not None:
            rows = dijkstra(graph, directed=True, indices=np.arange(start, stop), limit=radius)
            yield start, stop, rows[:, start:]
        else:
            yield start, stop, cdist(vertices[start:stop], vertices[start:])
