"""A literal, slow ariaDNE: the test oracle for the engine.

Written from the definition (issue 2, item 6) and the reference code's conventions, one
vertex at a time, with a dense distance matrix and no truncation. It shares no code with
dnekit's engine beyond taking an already cleaned, unit-area mesh.
"""

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial.distance import pdist, squareform


def oracle_ariadne(vertices, faces, bandwidths, distance="geodesic", cut_thresh=0.0, at=None):
    """Return (total, curvature, local energy) per bandwidth, computed literally.

    With `at` (vertex indices), curvature is computed only at those vertices (the others
    are NaN, and so is the total): each vertex's value is its own computation over the
    whole mesh, so a sample checks large meshes in a fraction of the time.
    """
    n = len(vertices)
    at = np.arange(n) if at is None else np.asarray(at)
    face_normal = np.zeros((len(faces), 3))
    face_area = np.zeros(len(faces))
    for f, (a, b, c) in enumerate(faces):
        cross = np.cross(vertices[b] - vertices[a], vertices[c] - vertices[a])
        face_normal[f] = cross / np.linalg.norm(cross)
        la = np.linalg.norm(vertices[b] - vertices[c])
        lb = np.linalg.norm(vertices[c] - vertices[a])
        lc = np.linalg.norm(vertices[a] - vertices[b])
        s = (la + lb + lc) / 2
        face_area[f] = np.sqrt(max(s * (s - la) * (s - lb) * (s - lc), 0.0))
    normal = np.zeros((n, 3))
    area = np.zeros(n)
    for f, corners in enumerate(faces):
        for v in corners:
            normal[v] += face_normal[f]
            area[v] += face_area[f] / 3
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)

    if distance == "geodesic":
        rows, cols, lengths = [], [], []
        for a, b, c in faces:
            for i, j in ((a, b), (b, c), (c, a)):
                rows += [i, j]
                cols += [j, i]
                lengths += [np.linalg.norm(vertices[i] - vertices[j])] * 2
        graph = csr_matrix((lengths, (rows, cols)), shape=(n, n))
        # Repeated (i, j) entries are summed by csr_matrix: keep one length per edge.
        graph.data[:] = np.linalg.norm(
            vertices[np.repeat(np.arange(n), np.diff(graph.indptr))] - vertices[graph.indices],
            axis=1,
        )
        dist = dijkstra(graph, directed=False, indices=at)
    else:
        dist = squareform(pdist(vertices))[at]

    bandwidths = np.asarray(bandwidths, dtype=float)
    curvature = np.full((len(bandwidths), n), np.nan)
    for row, i in enumerate(at):
        p = vertices[i] - vertices
        kernel = np.exp(-(dist[row] ** 2)[None, :] / bandwidths[:, None] ** 2)
        # Weights not above cut_thresh are left out; a zero weight adds nothing.
        w = np.where(kernel > cut_thresh, kernel, 0.0)
        # Row k of w @ products is sum_j w_kj p_ja p_jb for the nine (a, b).
        products = (p[:, :, None] * p[:, None, :]).reshape(n, 9)
        covariance = (w @ products).reshape(-1, 3, 3) / w.sum(axis=1)[:, None, None]
        eigenvalues, eigenvectors = np.linalg.eigh(covariance)
        for k in range(len(bandwidths)):
            candidates = np.hstack([eigenvectors[k], -eigenvectors[k]])
            best = int(np.argmin(((normal[i][:, None] - candidates) ** 2).sum(axis=0)))
            curvature[k, i] = eigenvalues[k, best % 3] / eigenvalues[k].sum()
    return [((c * area).sum(), c, c * area) for c in curvature]
