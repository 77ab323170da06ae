"""The compiled point-in-triangle test of `dnekit.rfi`'s exact footprint: which cells of the
plane cut along the outline a projected triangle covers, by exact orientation signs (the
answer GEOS's robust predicate gives, without building a polygon a candidate pair)."""

from __future__ import annotations

from numba import njit

from .concave_hull import _orientation

# The exact sign's products stay clear of underflow and overflow where every coordinate is
# 0 or of a magnitude between these (the footprint works in a frame of unit extent).
SMALLEST = 1e-120
LARGEST = 1e120


@njit(cache=True, nogil=True, inline="always")
def _in_range(x):
    return x == 0.0 or SMALLEST <= abs(x) <= LARGEST


@njit(cache=True, nogil=True)
def points_in_triangles(corners, points, triangles, indices, out):
    """out[t] = 1 where points[indices[t]] lies in the closed triangle corners[triangles[t]]
    (3 x 2), 0 where it lies outside, -1 where the triangle's corners are collinear (left
    to the caller: the sign test alone cannot place a point beyond a degenerate one), and
    -1 where a coordinate is out of the range in which the sign is exact."""
    for t in range(len(triangles)):
        c = corners[triangles[t]]
        px = points[indices[t], 0]
        py = points[indices[t], 1]
        exact = _in_range(px) and _in_range(py)
        for k in range(3):
            exact = exact and _in_range(c[k, 0]) and _in_range(c[k, 1])
        if not exact or _orientation(c[0, 0], c[0, 1], c[1, 0], c[1, 1], c[2, 0], c[2, 1]) == 0:
            out[t] = -1
            continue
        first = _orientation(c[0, 0], c[0, 1], c[1, 0], c[1, 1], px, py)
        second = _orientation(c[1, 0], c[1, 1], c[2, 0], c[2, 1], px, py)
        third = _orientation(c[2, 0], c[2, 1], c[0, 0], c[0, 1], px, py)
        negative = first < 0 or second < 0 or third < 0
        positive = first > 0 or second > 0 or third > 0
        out[t] = 0 if negative and positive else 1
