"""The compiled point-in-triangle test of `dnekit.metrics.rfi`'s exact footprint: which cells of the
plane cut along the outline a projected triangle covers, by exact orientation signs (the
answer GEOS's robust predicate gives, without building a polygon a candidate pair)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .orientation import orientation

# The exact sign's products stay clear of underflow and overflow where every coordinate is
# 0 or of a magnitude between these (the footprint works in a frame of unit extent).
SMALLEST = 1e-120
LARGEST = 1e120


@njit(cache=True, nogil=True, inline="always")
def _in_range(x):
    return x == 0.0 or SMALLEST <= abs(x) <= LARGEST


@njit(cache=True, nogil=True, inline="always")
def _point_in_triangle(c, px, py):
    """1 where (px, py) lies in the closed triangle c (3 x 2), 0 outside, -1 undecided (see
    `points_in_triangles`)."""
    exact = _in_range(px) and _in_range(py)
    for k in range(3):
        exact = exact and _in_range(c[k, 0]) and _in_range(c[k, 1])
    if not exact or orientation(c[0, 0], c[0, 1], c[1, 0], c[1, 1], c[2, 0], c[2, 1]) == 0:
        return -1
    first = orientation(c[0, 0], c[0, 1], c[1, 0], c[1, 1], px, py)
    second = orientation(c[1, 0], c[1, 1], c[2, 0], c[2, 1], px, py)
    third = orientation(c[2, 0], c[2, 1], c[0, 0], c[0, 1], px, py)
    negative = first < 0 or second < 0 or third < 0
    positive = first > 0 or second > 0 or third > 0
    return 0 if negative and positive else 1


@njit(cache=True, nogil=True)
def cover_cells(corners, points, by_x, first, counts, covered):
    """covered[cell] = True for every cell whose point lies in a triangle that holds it in
    its bounding box (edges included): triangle t's candidates are the points
    by_x[first[t] : first[t] + counts[t]] (those within its x range, the points sorted by
    x), kept where y is within its y range too. A cell once covered is not tested again.
    Returns the (triangle, cell) pairs `_point_in_triangle` could not decide, for GEOS."""
    undecided = np.empty((16, 2), dtype=np.int64)
    n_undecided = 0
    for t in range(len(corners)):
        c = corners[t]
        low = min(c[0, 1], c[1, 1], c[2, 1])
        high = max(c[0, 1], c[1, 1], c[2, 1])
        for j in range(first[t], first[t] + counts[t]):
            cell = by_x[j]
            if covered[cell]:
                continue
            py = points[cell, 1]
            if py < low or py > high:
                continue
            answer = _point_in_triangle(c, points[cell, 0], py)
            if answer == 1:
                covered[cell] = True
            elif answer < 0:
                if n_undecided == len(undecided):
                    grown = np.empty((2 * len(undecided), 2), dtype=np.int64)
                    grown[:n_undecided] = undecided
                    undecided = grown
                undecided[n_undecided, 0] = t
                undecided[n_undecided, 1] = cell
                n_undecided += 1
    return undecided[:n_undecided]


@njit(cache=True, nogil=True)
def points_in_triangles(corners, points, triangles, indices, out):
    """`cover_cells`' test pair by pair (how the tests check it against GEOS): out[t] = 1
    where points[indices[t]] lies in the closed triangle corners[triangles[t]] (3 x 2), 0
    where it lies outside, -1 where the triangle's corners are collinear (left to the
    caller: the sign test alone cannot place a point beyond a degenerate one), and -1
    where a coordinate is out of the range in which the sign is exact."""
    for t in range(len(triangles)):
        out[t] = _point_in_triangle(
            corners[triangles[t]], points[indices[t], 0], points[indices[t], 1]
        )
