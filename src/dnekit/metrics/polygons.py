"""Polygons in the plane as doolkit's footprints need them: numbers rounded as R's jsonlite
hands them to JavaScript, exact orientation tests (Shewchuk's filter, then exact
fractions), the convex hull (Andrew's monotone chain) and the area of a ring."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

JSONLITE_DIGITS = 4

# Shewchuk's bound on the rounding error of the two-product orientation determinant.
ORIENTATION_ERROR_BOUND = (3.0 + 16.0 * 2.0**-53) * 2.0**-53


def jsonlite_rounded(values: np.ndarray, digits: int = JSONLITE_DIGITS) -> np.ndarray:
    """The numbers as they reach JavaScript from R's `jsonlite::toJSON(x)` (its default of 4
    decimal digits): modp_dtoa2's rounding (half to odd, and up from .0) for magnitudes in
    (1e-5, 2^31 - 1), `%.Ng` with N = ceil(min(15, max(1, log10(x)) + digits)) significant
    digits otherwise (jsonlite 1.8's num_to_char).

    Examples
    --------
    >>> jsonlite_rounded(np.array([0.0, 1.23456, 1.03125, 1.21875, 7.5e-6])).tolist()
    [0.0, 1.2346, 1.0312, 1.2188, 7.5e-06]
    """
    shape = np.shape(values)
    values = np.asarray(values, dtype=np.float64).ravel()
    scale = 10**digits
    magnitude = np.abs(values)
    fixed = (magnitude > 1e-5) & (magnitude < 2147483647)
    whole = np.floor(magnitude)
    scaled = (magnitude - whole) * scale
    fraction = np.floor(scaled)
    rest = scaled - fraction
    odd_or_zero = (fraction == 0) | (fraction % 2 == 1)
    up = (rest > 0.5) | ((rest == 0.5) & odd_or_zero)
    fraction = fraction + up
    # A fraction rounded up to a whole unit carries into the whole part (0.99996 -> 1).
    carry = up & (rest > 0.5) & (fraction >= scale)
    whole = np.where(carry, whole + 1, whole)
    fraction = np.where(carry, 0, fraction)
    # The decimal text whole.fraction read back as a double: an exact integer over a power
    # of ten, divided once, is the correctly rounded value of that text.
    rounded = np.copysign((whole * scale + fraction) / scale, values)
    result = np.where(fixed, rounded, values)
    for index in np.flatnonzero(~fixed & np.isfinite(values) & (values != 0)):
        value = float(values[index])
        significant = int(np.ceil(min(15.0, max(1.0, np.log10(value)) + digits)))
        result[index] = float(f"{value:.{significant}g}")
    return result.reshape(shape)


def orientation_sign(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The exact sign of (a_y - c_y)(b_x - c_x) - (a_x - c_x)(b_y - c_y) for rows of points
    (robust-orientation's orient3: positive where a, b, c turn clockwise).

    Examples
    --------
    >>> a, b, c = np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]])
    >>> orientation_sign(a, b, c).tolist(), orientation_sign(a, c, b).tolist()
    ([1], [-1])
    """
    a, b, c = (np.atleast_2d(np.asarray(point, dtype=np.float64)) for point in (a, b, c))
    a, b, c = np.broadcast_arrays(a, b, c)
    left = (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0])
    right = (a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1])
    determinant = left - right
    sign = np.sign(determinant).astype(np.int64)
    doubtful = np.abs(determinant) < ORIENTATION_ERROR_BOUND * (np.abs(left) + np.abs(right))
    for k in np.flatnonzero(doubtful):
        ax, ay, bx, by, cx, cy = (Fraction(float(v)) for v in (*a[k], *b[k], *c[k]))
        exact = (ay - cy) * (bx - cx) - (ax - cx) * (by - cy)
        sign[k] = (exact > 0) - (exact < 0)
    return sign


def _inside_quadrilateral(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """point-in-polygon's ray casting (as concaveman culls with it), for every point."""
    x, y = points[:, 0], points[:, 1]
    inside = np.zeros(len(points), dtype=bool)
    for i in range(len(corners)):
        xi, yi = corners[i]
        xj, yj = corners[i - 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = ((yi > y) != (yj > y)) & (x < (xj - xi) * (y - yi) / (yj - yi) + xi)
        inside ^= crossing
    return inside


def convex_hull_order(points: np.ndarray, engine: str = "compiled") -> np.ndarray:
    """Indices of the convex hull's corners in the order concaveman 1.1 starts from: the
    points outside the quadrilateral of the extreme points (first leftmost, first lowest,
    first rightmost, first highest), sorted by x then y (stably), the monotone chain of
    monotone-convex-hull-2d with robust-orientation's signs (collinear points dropped):
    from the leftmost point along the top, back along the bottom.

    Examples
    --------
    >>> square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    >>> convex_hull_order(square).tolist()
    [0, 3, 2, 1]
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    # The first extreme point of each kind, as the JavaScript's strict comparisons keep it.
    extremes = [
        int(np.argmin(points[:, 0])),
        int(np.argmin(points[:, 1])),
        int(np.argmax(points[:, 0])),
        int(np.argmax(points[:, 1])),
    ]
    outside = np.flatnonzero(~_inside_quadrilateral(points, points[extremes]))
    # The four extremes come first, then every point outside their quadrilateral (some of
    # them again): at least four entries, as in the JavaScript.
    filtered = np.concatenate([np.array(extremes), outside])
    order = filtered[np.lexsort((points[filtered, 1], points[filtered, 0]))]
    if engine == "compiled":
        from ..kernels.orientation import convex_hull_order as compiled_chain

        return compiled_chain(points[:, 0].copy(), points[:, 1].copy(), order)
    xy = points.tolist()
    lower, upper = [int(k) for k in order[:2]], [int(k) for k in order[:2]]
    for index in order[2:].tolist():
        point = xy[index]
        while len(lower) > 1 and _orientation(xy[lower[-2]], xy[lower[-1]], point) <= 0:
            lower.pop()
        lower.append(index)
        while len(upper) > 1 and _orientation(xy[upper[-2]], xy[upper[-1]], point) >= 0:
            upper.pop()
        upper.append(index)
    return np.array(lower + upper[-2:0:-1], dtype=np.int64)


def _orientation(a, b, c) -> int:
    """`orientation_sign` of one triple of (x, y) lists, in plain Python (the monotone
    chain calls it twice a point)."""
    left = (a[1] - c[1]) * (b[0] - c[0])
    right = (a[0] - c[0]) * (b[1] - c[1])
    determinant = left - right
    if abs(determinant) >= ORIENTATION_ERROR_BOUND * (abs(left) + abs(right)):
        return (determinant > 0) - (determinant < 0)
    ax, ay, bx, by, cx, cy = (Fraction(v) for v in (*a, *b, *c))
    exact = (ay - cy) * (bx - cx) - (ax - cx) * (by - cy)
    return (exact > 0) - (exact < 0)


def polygon_area(ring: np.ndarray) -> float:
    """Unsigned area of a closed polygon (rows of 2D points, the first repeated last).

    Examples
    --------
    >>> polygon_area(np.array([[0.0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]))
    2.0
    """
    x, y = ring[:, 0], ring[:, 1]
    return abs(float((x[:-1] * y[1:] - x[1:] * y[:-1]).sum())) / 2
