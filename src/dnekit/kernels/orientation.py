"""The exact orientation sign of three points in the plane, compiled: the double-precision
determinant where its error bound decides, otherwise the determinant as an exact sum of
products (Dekker's two-product, Knuth's two-sum, Shewchuk's expansion growth); and the
monotone chain (convex hull) over the points outside the extremes' quadrilateral."""

from __future__ import annotations

import numpy as np
from numba import njit

SPLITTER = 134217729.0  # 2^27 + 1: Dekker's split of a double into two halves

ERROR_BOUND = (3.0 + 16.0 * 2.0**-53) * 2.0**-53


@njit(cache=True, nogil=True, inline="always")
def _two_sum(a, b):
    x = a + b
    bv = x - a
    av = x - bv
    return x, (a - av) + (b - bv)


@njit(cache=True, nogil=True, inline="always")
def _two_product(a, b):
    x = a * b
    c = SPLITTER * a
    a_high = c - (c - a)
    a_low = a - a_high
    d = SPLITTER * b
    b_high = d - (d - b)
    b_low = b - b_high
    error = x - a_high * b_high - a_low * b_high - a_high * b_low
    return x, a_low * b_low - error


@njit(cache=True, nogil=True)
def _exact_orientation(ax, ay, bx, by, cx, cy):
    """The sign of (ay - cy)(bx - cx) - (ax - cx)(by - cy), exactly."""
    terms = np.empty(16)
    first = _two_sum(ay, -cy)
    second = _two_sum(bx, -cx)
    third = _two_sum(ax, -cx)
    fourth = _two_sum(by, -cy)
    k = 0
    for u in first:
        for v in second:
            high, low = _two_product(u, v)
            terms[k] = high
            terms[k + 1] = low
            k += 2
    for u in third:
        for v in fourth:
            high, low = _two_product(u, v)
            terms[k] = -high
            terms[k + 1] = -low
            k += 2
    expansion = np.zeros(17)
    length = 0
    for term in terms:
        carry = term
        kept = 0
        for i in range(length):
            carry, small = _two_sum(carry, expansion[i])
            if small != 0.0:
                expansion[kept] = small
                kept += 1
        expansion[kept] = carry
        length = kept + 1
    for i in range(length - 1, -1, -1):
        if expansion[i] > 0.0:
            return 1
        if expansion[i] < 0.0:
            return -1
    return 0


@njit(cache=True, nogil=True)
def orientation(ax, ay, bx, by, cx, cy):
    left = (ay - cy) * (bx - cx)
    right = (ax - cx) * (by - cy)
    determinant = left - right
    if abs(determinant) >= ERROR_BOUND * (abs(left) + abs(right)):
        if determinant > 0.0:
            return 1
        if determinant < 0.0:
            return -1
        return 0
    return _exact_orientation(ax, ay, bx, by, cx, cy)


@njit(cache=True, nogil=True)
def convex_hull_order(xs, ys, order):
    """The monotone chain over `order` (the filtered points sorted by x then y)."""
    n = len(order)
    lower = np.empty(n, dtype=np.int64)
    upper = np.empty(n, dtype=np.int64)
    lower[0] = upper[0] = order[0]
    lower[1] = upper[1] = order[1]
    n_lower = n_upper = 2
    for position in range(2, n):
        index = order[position]
        px, py = xs[index], ys[index]
        while n_lower > 1 and (
            orientation(
                xs[lower[n_lower - 2]],
                ys[lower[n_lower - 2]],
                xs[lower[n_lower - 1]],
                ys[lower[n_lower - 1]],
                px,
                py,
            )
            <= 0
        ):
            n_lower -= 1
        lower[n_lower] = index
        n_lower += 1
        while n_upper > 1 and (
            orientation(
                xs[upper[n_upper - 2]],
                ys[upper[n_upper - 2]],
                xs[upper[n_upper - 1]],
                ys[upper[n_upper - 1]],
                px,
                py,
            )
            >= 0
        ):
            n_upper -= 1
        upper[n_upper] = index
        n_upper += 1
    result = np.empty(n_lower + n_upper - 2, dtype=np.int64)
    result[:n_lower] = lower[:n_lower]
    k = n_lower
    for j in range(n_upper - 2, 0, -1):
        result[k] = upper[j]
        k += 1
    return result
