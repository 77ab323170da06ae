"""Upper bounds of points' squared distances to a triangle mesh, by greedy walks over its
faces, for `dnekit.prep`'s sampled Hausdorff distance: it asks libigl for the exact distance
of only those samples whose bound can still reach the largest distance found.

A bound is the squared distance from the point to a point of one of the mesh's triangles:
the point's projection onto the triangle's plane, its barycentric weights clamped into the
triangle (the nearest point where the projection falls inside, a point of the triangle in
every case), so it is never below the point's distance to the mesh by more than rounding;
which triangle is found decides only how tight it is. A walk starts from a triangle near a
neighbouring point and moves to the nearest of the faces around the corner nearest the
point while one is nearer."""

from __future__ import annotations

import numpy as np
from numba import njit


def triangle_frames(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Per face: its first corner a, its edges e1 = b - a and e2 = c - a and the inverse of
    their Gram matrix (three entries), (n, 12): what a bound needs of a triangle."""
    a = vertices[faces[:, 0]]
    e1 = vertices[faces[:, 1]] - a
    e2 = vertices[faces[:, 2]] - a
    g11 = np.einsum("ij,ij->i", e1, e1)
    g12 = np.einsum("ij,ij->i", e1, e2)
    g22 = np.einsum("ij,ij->i", e2, e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        det = g11 * g22 - g12 * g12  # 0 for a degenerate face: its weights become 0 below
        inverse = np.column_stack([g22 / det, -g12 / det, g11 / det])
    return np.ascontiguousarray(np.column_stack([a, e1, e2, inverse]))


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _to_triangle(px, py, pz, frames, t):
    """The squared distance from (px, py, pz) to triangle t's point at the clamped weights
    of the point's projection (see the module)."""
    f = frames[t]
    apx, apy, apz = px - f[0], py - f[1], pz - f[2]
    b1 = f[3] * apx + f[4] * apy + f[5] * apz
    b2 = f[6] * apx + f[7] * apy + f[8] * apz
    v = f[9] * b1 + f[10] * b2
    w = f[10] * b1 + f[11] * b2
    if not v >= 0.0:  # a NaN weight (a degenerate face) too
        v = 0.0
    if not w >= 0.0:
        w = 0.0
    total = v + w
    if total > 1.0:
        v /= total
        w /= total
    qx = apx - v * f[3] - w * f[6]
    qy = apy - v * f[4] - w * f[7]
    qz = apz - v * f[5] - w * f[8]
    return qx * qx + qy * qy + qz * qz


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _walk(px, py, pz, face, best, frames, faces, vertices, rings, floor):
    """From `face` (at squared distance `best`) towards the point, to the nearest of the
    faces around the face's corner nearest the point (`rings`: each vertex's faces, CSR)
    while one is nearer, or until the distance falls below `floor`: (face, squared
    distance). The faces around that corner include those across its two edges."""
    while best >= floor:
        corner = faces[face, 0]
        nearest = np.inf
        for c in range(3):
            v = faces[face, c]
            dx, dy, dz = px - vertices[v, 0], py - vertices[v, 1], pz - vertices[v, 2]
            d = dx * dx + dy * dy + dz * dz
            if d < nearest:
                nearest = d
                corner = v
        move = -1
        for k in range(rings[0][corner], rings[0][corner + 1]):
            neighbour = rings[1][k]
            d = _to_triangle(px, py, pz, frames, neighbour)
            if d < best:
                best = d
                move = neighbour
        if move < 0:
            break
        face = move
    return face, best


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _walk_from(points, u, start_face, frames, faces, vertices, rings, face, bound):
    """Point u's walk from `start_face` to the end, into face[u] and bound[u]."""
    p = points[u]
    face[u], bound[u] = _walk(
        p[0], p[1], p[2], start_face, _to_triangle(p[0], p[1], p[2], frames, start_face),
        frames, faces, vertices, rings, -np.inf,
    )  # fmt: skip


@njit(cache=True, nogil=True, error_model="numpy")
def vertex_bounds(
    points, roots, root_faces, vstart, varound, frames, faces, vertices, rings, face, bound
):
    """For every point reached from `roots` along the point set's edges (`vstart`,
    `varound`: its vertex adjacency, CSR): a face of the mesh near it and the squared
    distance to it (into `face`, `bound`; the others are left as they are). A root's walk
    starts at its face in `root_faces`, every other point's at the face of the point it was
    reached from (breadth first)."""
    n = len(points)
    seen = np.zeros(n, dtype=np.bool_)
    queue = np.empty(n, dtype=np.int64)
    for r in range(len(roots)):
        root = roots[r]
        if seen[root]:
            continue
        seen[root] = True
        _walk_from(points, root, root_faces[r], frames, faces, vertices, rings, face, bound)
        head = 0
        tail = 1
        queue[0] = root
        while head < tail:
            v = queue[head]
            head += 1
            for k in range(vstart[v], vstart[v + 1]):
                u = varound[k]
                if not seen[u]:
                    seen[u] = True
                    _walk_from(points, u, face[v], frames, faces, vertices, rings, face, bound)
                    queue[tail] = u
                    tail += 1


@njit(cache=True, nogil=True, error_model="numpy")
def lattice_bounds(
    points, point_faces, weights, vertex_face, frames, faces, vertices, rings, floor, bound
):
    """bound[f, l]: an upper bound of the squared distance to the mesh of the point with
    barycentric `weights[l]` on face f of the point set (`points`, `point_faces`), from a
    walk that starts at the face near its corner of the largest weight (`vertex_face`); a
    walk stops once below `floor` (such a point cannot reach the largest distance)."""
    for f in range(len(point_faces)):
        i, j, k = point_faces[f, 0], point_faces[f, 1], point_faces[f, 2]
        for lat in range(len(weights)):
            wi, wj, wk = weights[lat, 0], weights[lat, 1], weights[lat, 2]
            px = wi * points[i, 0] + wj * points[j, 0] + wk * points[k, 0]
            py = wi * points[i, 1] + wj * points[j, 1] + wk * points[k, 1]
            pz = wi * points[i, 2] + wj * points[j, 2] + wk * points[k, 2]
            # From the face near the corner of the largest weight.
            corner = i if wi >= wj and wi >= wk else (j if wj >= wk else k)
            at = vertex_face[corner]
            best = _to_triangle(px, py, pz, frames, at)
            bound[f, lat] = _walk(px, py, pz, at, best, frames, faces, vertices, rings, floor)[1]
