"""Per-face and per-vertex building blocks over (vertices, faces) arrays."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .connectivity import by_faces

if TYPE_CHECKING:
    import scipy.sparse as sp


def face_cross_products(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(b - a) x (c - a) for every face; its length is twice the face area.

    Examples
    --------
    >>> V = np.array([[0., 0, 0], [1, 0, 0], [0, 1, 0]]); F = np.array([[0, 1, 2]])
    >>> face_cross_products(V, F).tolist()
    [[0.0, 0.0, 1.0]]
    """
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def face_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Face areas by Heron's formula, as the original ariaDNE code computes them.

    Examples
    --------
    >>> V = np.array([[0., 0, 0], [3, 0, 0], [0, 4, 0]]); F = np.array([[0, 1, 2]])
    >>> face_areas(V, F).tolist()
    [6.0]
    """
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    la = np.linalg.norm(b - c, axis=1)
    lb = np.linalg.norm(c - a, axis=1)
    lc = np.linalg.norm(a - b, axis=1)
    s = (la + lb + lc) / 2
    # Rounding can make the product slightly negative for needle-like faces.
    return np.sqrt(np.maximum(s * (s - la) * (s - lb) * (s - lc), 0.0))


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit face normals, oriented by the face winding (counter-clockwise seen from outside).

    Faces of zero area get a zero normal.
    """
    cross = face_cross_products(vertices, faces)
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    return np.divide(cross, length, out=np.zeros_like(cross), where=length > 0)


def normalize_rows(vectors: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length; zero rows stay zero."""
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


def vertex_face_sums(faces: np.ndarray, values: np.ndarray, n_vertices: int) -> np.ndarray:
    """For every vertex, the sum of `values` (one row per face) over the faces that hold it."""
    values = np.asarray(values, dtype=np.float64)
    flat = values.reshape(len(faces), -1)
    out = np.zeros((n_vertices, flat.shape[1]))
    for column in range(flat.shape[1]):
        weights = np.repeat(flat[:, column], 3)
        out[:, column] = np.bincount(faces.reshape(-1), weights=weights, minlength=n_vertices)
    return out.reshape((n_vertices,) + values.shape[1:])


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Normalized sum of the unit normals of the adjacent faces (no area weighting)."""
    return normalize_rows(vertex_face_sums(faces, face_normals(vertices, faces), len(vertices)))


def vertex_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """One third of the summed (Heron) areas of the faces around each vertex."""
    return vertex_face_sums(faces, face_areas(vertices, faces), len(vertices)) / 3


def vertex_face_counts(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """How many faces hold each vertex."""
    return np.bincount(faces.reshape(-1), minlength=n_vertices)


def _edge_keys(faces: np.ndarray) -> tuple[np.ndarray, int]:
    """Every face corner pair as one integer key, smaller index first (1-D sorts are much
    faster than sorting rows)."""
    pairs = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    width = int(faces.max()) + 1 if faces.size else 1
    return pairs.min(axis=1) * width + pairs.max(axis=1), width


@by_faces
def edges(faces: np.ndarray) -> np.ndarray:
    """The unique undirected edges, as (k, 2) rows with the smaller index first, sorted."""
    keys, width = _edge_keys(faces)
    unique, _ = sorted_unique_counts(keys)
    return np.column_stack([unique // width, unique % width])


def sorted_unique_counts(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct integer keys, sorted, and how often each occurs: np.unique's result by a
    sort and a comparison (its hash table is several times slower on the millions of keys
    of a raw scan).

    Examples
    --------
    >>> [a.tolist() for a in sorted_unique_counts(np.array([5, 1, 5, 3, 5]))]
    [[1, 3, 5], [1, 1, 3]]
    """
    if len(keys) == 0:
        return keys, np.zeros(0, dtype=np.int64)
    keys = np.sort(keys)
    starts = np.flatnonzero(np.concatenate([[True], keys[1:] != keys[:-1]]))
    return keys[starts], np.diff(np.append(starts, len(keys)))


def edge_graph(vertices: np.ndarray, faces: np.ndarray) -> sp.csr_matrix:
    """Symmetric sparse matrix of edge lengths: the graph for geodesic distances.

    Edges of zero length (coincident vertices) are kept as explicit zeros, which
    scipy.sparse.csgraph treats as edges.
    """
    import scipy.sparse as sp

    pairs = edges(faces)
    lengths = np.linalg.norm(vertices[pairs[:, 0]] - vertices[pairs[:, 1]], axis=1)
    n = len(vertices)
    rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
    cols = np.concatenate([pairs[:, 1], pairs[:, 0]])
    graph = sp.csr_matrix((np.concatenate([lengths, lengths]), (rows, cols)), shape=(n, n))
    graph.sort_indices()
    return graph


def first_occurrences(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For the distinct rows in lexicographic order, the index of each one's first
    occurrence, and for every row the number of its distinct row: what np.unique(rows,
    axis=0, return_index=True, return_inverse=True) gives after the unique rows, by one
    stable lexicographic sort (np.unique is several times slower on a raw scan's rows).

    Examples
    --------
    >>> rows = np.array([[1, 2, 3], [0, 1, 2], [1, 2, 3], [0, 1, 4]])
    >>> [a.tolist() for a in first_occurrences(rows)]
    [[1, 3, 0], [2, 0, 2, 1]]
    """
    if len(rows) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    # Stable: each row's first occurrence comes first among its equals.
    order = np.lexsort(rows.T[::-1])
    ordered = rows[order]
    starts = np.ones(len(rows), dtype=bool)
    starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    inverse = np.empty(len(rows), dtype=np.int64)
    inverse[order] = np.cumsum(starts) - 1
    return order[starts], inverse


def edge_face_groups(
    faces: np.ndarray, usable: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every edge with the faces around it, by one sort of integer edge keys.

    Parameters
    ----------
    faces : (m, 3) int array
    usable : optional (m,) bool mask; the other faces are left out

    Returns
    -------
    edges : (k, 2) int array, the distinct edges, smaller index first, sorted
    owners : the face of every edge-face incidence, grouped by edge in `edges`' order
    starts : (k,) int array, where each edge's group begins in `owners`

    Examples
    --------
    >>> edges, owners, starts = edge_face_groups(np.array([[0, 1, 2], [2, 1, 3]]))
    >>> edges[2].tolist(), sorted(owners[starts[2]:starts[3]].tolist())   # the shared edge
    ([1, 2], [0, 1])
    """
    if usable is None or usable.all():
        return _edge_face_groups(faces)
    keys, width = _edge_keys(faces)
    owners = np.tile(np.arange(len(faces)), 3)
    keys, owners = keys[usable[owners]], owners[usable[owners]]
    return _grouped(keys, owners, width)


@by_faces
def _edge_face_groups(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    keys, width = _edge_keys(faces)
    return _grouped(keys, np.tile(np.arange(len(faces)), 3), width)


def _grouped(keys, owners, width):
    """`edge_face_groups`' answer from the incidences' edge keys and faces."""
    order = np.argsort(keys, kind="stable")
    keys, owners = keys[order], owners[order]
    starts = np.flatnonzero(np.concatenate([[True], keys[1:] != keys[:-1]]))
    distinct = keys[starts]
    return np.column_stack([distinct // width, distinct % width]), owners, starts


@by_faces
def longest_boundary_loop(faces: np.ndarray) -> np.ndarray:
    """Vertex indices of the boundary loop with the most vertices, in libigl's order
    (`igl.boundary_loop`: from the loop's smallest vertex, along the faces' winding; the
    first of equally long loops by that vertex); empty without a boundary.

    Where every boundary vertex has one boundary edge in and one out, and no edge has more
    than two faces, each loop is a cycle of the successor map and is found from it (igl
    builds the whole face adjacency, 2 s on a raw scan); other meshes are left to libigl.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)
    >>> longest_boundary_loop(F).tolist()
    [0, 1, 2, 3, 7, 11, 15, 14, 13, 12, 8, 4]
    """
    faces = np.asarray(faces, dtype=np.int64)
    tails = faces.ravel()
    heads = faces[:, [1, 2, 0]].ravel()
    width = int(faces.max()) + 1 if faces.size else 1
    keys = np.minimum(tails, heads) * width + np.maximum(tails, heads)
    unique, counts = sorted_unique_counts(keys)
    singles = unique[counts == 1]
    if len(singles) == 0:
        return np.zeros(0, dtype=np.int64)
    # Few keys are boundary ones: a binary search is cheaper than np.isin's sort.
    found = singles[np.minimum(np.searchsorted(singles, keys), len(singles) - 1)] == keys
    tails, heads = tails[found], heads[found]
    vertices = np.unique(tails)
    simple = len(vertices) == len(tails) and np.array_equal(vertices, np.unique(heads))
    if not simple or (tails == heads).any() or counts.max() > 2:
        import igl

        return np.asarray(igl.boundary_loop(np.ascontiguousarray(faces)), dtype=np.int64)
    successor = np.full(width, -1, dtype=np.int64)
    successor[tails] = heads
    position = np.searchsorted(vertices, successor[vertices])
    n = len(vertices)
    # Labels follow the smallest vertex of each loop, as igl's discovery does.
    _, labels = component_labels(n, np.arange(n), position)
    sizes = np.bincount(labels)
    start = int(vertices[np.flatnonzero(labels == sizes.argmax())[0]])
    loop = np.empty(int(sizes.max()), dtype=np.int64)
    vertex = start
    for k in range(len(loop)):
        loop[k] = vertex
        vertex = successor[vertex]
    return loop


@by_faces
def boundary_edges(faces: np.ndarray) -> np.ndarray:
    """Edges that belong to exactly one face, as (k, 2) rows with the smaller index first."""
    keys, width = _edge_keys(faces)
    unique, counts = sorted_unique_counts(keys)
    single = unique[counts == 1]
    return np.column_stack([single // width, single % width])


def boundary_vertices(faces: np.ndarray, n_vertices: int) -> np.ndarray:
    """Boolean mask of the vertices on a boundary edge."""
    mask = np.zeros(n_vertices, dtype=bool)
    mask[boundary_edges(faces).reshape(-1)] = True
    return mask


@by_faces
def boundary_faces(faces: np.ndarray, n_vertices: int, mode: str) -> np.ndarray:
    """Boolean mask of the faces on the boundary: with a vertex on it (``vertex``, molaR's
    default), with an edge on it (``leg``), or none (``none``).

    Examples
    --------
    >>> F = np.array([[0, 1, 2], [1, 3, 2], [2, 3, 4]])
    >>> boundary_faces(F, 5, "leg").tolist(), boundary_faces(F, 5, "none").tolist()
    ([True, True, True], [False, False, False])
    """
    if mode == "none":
        return np.zeros(len(faces), dtype=bool)
    if mode == "vertex":
        return boundary_vertices(faces, n_vertices)[faces].any(axis=1)
    keys = boundary_edges(faces)
    on_boundary = np.zeros(len(faces), dtype=bool)
    if len(keys):
        width = int(max(faces.max(), keys.max())) + 1
        table = keys[:, 0] * width + keys[:, 1]
        for a, b in ((0, 1), (1, 2), (2, 0)):
            side = np.sort(faces[:, [a, b]], axis=1)
            on_boundary |= np.isin(side[:, 0] * width + side[:, 1], table)
    return on_boundary


@by_faces
def connected_components(faces: np.ndarray, n_vertices: int) -> tuple[int, np.ndarray]:
    """Number of edge-connected components and the component label of each vertex (an
    unreferenced vertex is a component of its own)."""
    pairs = edges(faces)
    return component_labels(n_vertices, pairs[:, 0], pairs[:, 1])


def component_labels(n: int, first: np.ndarray, second: np.ndarray) -> tuple[int, np.ndarray]:
    """The connected components of the graph on nodes 0..n-1 with edges first[k]-second[k]:
    their number and each node's label, components numbered by their smallest node (as
    scipy's connected_components numbers them), by NumPy alone.

    Union by hooking each root onto the smallest root an edge joins it to, then pointer
    jumping until every node points at its root; edges already inside one component drop
    out, so each round is cheaper than the last (scipy.sparse.csgraph costs a command 0.1 to
    0.3 s to import, more than a 10,000-face mesh's whole check).

    Examples
    --------
    >>> count, labels = component_labels(6, np.array([4, 1, 5]), np.array([2, 3, 3]))
    >>> count, labels.tolist()
    (3, [0, 1, 2, 1, 2, 1])
    """
    parent = np.arange(n)
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    while len(first):
        a, b = parent[first], parent[second]
        apart = a != b
        if not apart.any():
            break
        first, second, a, b = first[apart], second[apart], a[apart], b[apart]
        # Roots only: each root takes the smallest root it is joined to (the smallest, not
        # any: otherwise a large component meeting many small ones would take one a round).
        np.minimum.at(parent, np.maximum(a, b), np.minimum(a, b))
        while True:
            jumped = parent[parent]
            if (jumped == parent).all():
                break
            parent = jumped
    roots, labels = np.unique(parent, return_inverse=True)
    return len(roots), labels


def molar_centroid_size(vertices: np.ndarray) -> float:
    """The "centroid size" molaR 6.0's `cSize()` computes, which RFI's alpha hull and ARC
    scale the mesh by.

    molaR hands its function the 3 x n vertex matrix, whose columns are vertices, and
    centres each column: every vertex on the mean of its own three coordinates, not every
    axis on the mesh's mean. The result depends on where the mesh lies (a translation
    changes it), unlike a true centroid size; molaR's RFI and ARC inherit that.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> round(molar_centroid_size(V), 6), round(molar_centroid_size(V + [0, 0, 3]), 6)
    (1.154701, 3.91578)
    """
    centred = vertices - vertices.mean(axis=1, keepdims=True)
    return float(np.sqrt((centred * centred).sum()))


def unit_extent(vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """The vertices centred on their mean and divided by their largest coordinate, and that
    divisor: a frame in which cross products neither overflow nor underflow, for the
    measures that do not depend on scale (normals, angles, ratios of areas).

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [2e200, 0, 0], [0, 1e200, 0]])
    >>> scaled, scale = unit_extent(V)
    >>> float(np.abs(scaled).max()), f"{scale:.6g}"
    (1.0, '1.33333e+200')
    """
    centred = vertices - vertices.mean(axis=0)
    scale = float(np.abs(centred).max()) if centred.size else 0.0
    if not (np.isfinite(scale) and scale > 0):
        return centred, 1.0
    return centred / scale, scale


def rotation_about_z(angle: float) -> np.ndarray:
    """The 3 × 3 matrix turning points by `angle` radians about the z axis (counter-clockwise
    seen from +z); points turn as ``rows_times(vertices, R)``.

    Examples
    --------
    >>> np.round(rows_times(np.array([[1.0, 0, 0]]), rotation_about_z(np.pi / 2)), 12).tolist()
    [[0.0, 1.0, 0.0]]
    """
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rows_times(rows: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``rows @ matrix.T`` (each row, as a column vector, multiplied by `matrix`), every
    entry summed in the order of the columns.

    NumPy hands ``@`` to OpenBLAS, whose kernels, chosen by the processor, add the products
    in different orders (and fuse some of them): the same product differs in the last bits
    between machines. Here each entry is sum_k rows[:, k] * matrix[:, k], added in turn.

    Examples
    --------
    >>> rows_times(np.array([[1.0, 2.0]]), np.array([[1.0, 0.0], [3.0, 4.0], [0.5, 0.5]]))
    array([[ 1. , 11. ,  1.5]])
    """
    rows = np.asarray(rows, dtype=np.float64)
    matrix = np.asarray(matrix, dtype=np.float64)
    out = rows[:, :1] * matrix[:, 0]
    for k in range(1, rows.shape[1]):
        out = out + rows[:, k : k + 1] * matrix[:, k]
    return out


def matrix_product(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``first @ second`` for matrices with few rows and columns (the inner dimension may be
    long: ``x.T @ y`` of point sets), every entry summed by NumPy's own reduction, in an
    order that does not depend on the processor (see `rows_times`).

    Examples
    --------
    >>> matrix_product(np.array([[1.0, 2.0]]), np.array([[3.0], [4.0]])).tolist()
    [[11.0]]
    """
    first = np.asarray(first, dtype=np.float64)
    second = np.asarray(second, dtype=np.float64)
    return (first[:, :, None] * second[None, :, :]).sum(axis=1)


def dot(first: np.ndarray, second: np.ndarray) -> float:
    """The dot product of two vectors by NumPy's own summation (``first @ second`` and a
    1-d np.linalg.norm go through BLAS; see `rows_times`)."""
    return float(np.multiply(np.ravel(first), np.ravel(second)).sum())


def norm(vector: np.ndarray) -> float:
    """The Euclidean length of one vector, summed in turn (see `dot`)."""
    return math.sqrt(dot(vector, vector))


def unit_area_frame(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, float]:
    """(centre, scale) of the frame in which the surface has area 1: the vertices' mean, and
    1 / sqrt(area) of the centred surface (ariaDNE's frame, in which its bandwidth is
    defined); a point p of the mesh is ``(p - centre) * scale`` there. A surface of zero
    area gives scale inf.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)
    >>> unit_area_frame(2 * V, F)[1]
    0.5
    """
    centre = vertices.mean(axis=0)
    area = face_areas(vertices - centre, faces).sum()
    with np.errstate(divide="ignore"):
        return centre, float(1.0 / np.sqrt(area))


def drop_unreferenced(
    vertices: np.ndarray, faces: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The vertices some face uses, the faces renumbered to them, and the kept vertices'
    numbers in the input (in increasing order).

    Examples
    --------
    >>> V = np.arange(12.0).reshape(4, 3)
    >>> kept, F, used = drop_unreferenced(V, np.array([[0, 2, 3]]))
    >>> F.tolist(), used.tolist()
    ([[0, 1, 2]], [0, 2, 3])
    """
    used = np.unique(faces)
    index = np.full(len(vertices), -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    return vertices[used], index[faces], used
