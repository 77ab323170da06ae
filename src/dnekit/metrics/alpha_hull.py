"""The alpha hull of points in the plane as alphahull 2.5's `ahull()` traces it.

molaR 6.0's `RFI()` takes its footprint from `ahull()` (Pateiro-López and Rodríguez-Casal),
and stops or warns by looking at the arcs it returns (`dnekit.metrics.molar_footprint`), so
those arcs are reproduced here step by step, as alphahull computes them:

1. `delaunay_edges` (alphahull's `delvor`): every edge of the Delaunay triangulation once,
   with the circumcentres of the triangles on its two sides; an edge of the convex hull has
   one triangle, and a far point beyond the edge stands for the missing one (`dummycoor`);
2. `alpha_shape` (`ashape`): the alpha-extremes (every point with an empty circle larger
   than alpha through it) and the edges of the alpha shape;
3. the complement (alphahull's `complement`): the open balls of radius alpha, or larger
   circumcircles, and the half planes beyond hull edges, each touching one edge on one side;
4. the arcs (`ahull`): for each edge of the alpha shape with the complement on one side
   only, its smallest ball there, oriented by which end the arc leaves (`_one_sided_arcs`);
   arcs whose circles cross are cut there, which adds points after the given ones
   (`dnekit.metrics.alpha_arcs`); then the arcs are chained end to start, and
   alpha-extremes on no arc are appended as arcs from a point to itself.

interp's S-hull triangulation, which alphahull calls and which works in single precision,
is replaced by Shewchuk's Triangle (libigl's, exact predicates) on the points rounded to
single precision: the same triangles where no four points lie on one circle, and where
they do, the choice of diagonal changes no arc (both triangles have one circumcircle).
The order in which the two list their triangles differs; it orders the arcs, and where
arcs cross it decides which cut comes first. Otherwise the arithmetic is alphahull's and
interp's, operation by operation (the C library's acos, atan, cos and sin, as R calls
them), so that the decisions agree at near-ties too.
Indices here start at 0, where R's start at 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..numerics import libm
from .alpha_arcs import CutArcs, any_pair_acts, chained


@dataclass(frozen=True)
class DelaunayEdges:
    """alphahull's `delvor()` mesh: one row an edge, in its order."""

    ends: np.ndarray  # (m, 2) the edge's two points (ind1, ind2)
    first: np.ndarray  # (m, 2) circumcentre of the triangle that listed the edge first
    second: np.ndarray  # (m, 2) that of the triangle across, or the far point (hull edges)
    on_hull: np.ndarray  # (m,) bool: the edge has one triangle (alphahull's bp2)
    left_out: np.ndarray  # points left out: within 1e-13 of the extent of another


@dataclass(frozen=True)
class AlphaHull:
    """`ahull()`'s result: its arcs (centre x, centre y, radius, unit vector from the
    centre to the arc's middle, half its angle), each from point `ends[k, 0]` to point
    `ends[k, 1]` of `points` (the given points, then the points where arcs were cut), and
    `n_cuts` those added points."""

    arcs: np.ndarray  # (k, 6): c1, c2, r, v.x, v.y, theta
    ends: np.ndarray  # (k, 2): end1, end2
    points: np.ndarray  # alphahull's xahull
    n_cuts: int
    n_left_out: int = 0


def alpha_hull(points: np.ndarray, alpha: float) -> AlphaHull:
    """alphahull 2.5's `ahull(points, alpha = alpha)` (see the module's docstring).

    Raises
    ------
    MeshError
        Where alphahull stops with an error, with its reason: fewer than three points,
        all on one line, two points the same to R's 15 digits or in single precision, or
        one of its own failures.

    Examples
    --------
    >>> square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.55]])
    >>> alpha_hull(square, 10.0).ends.tolist()     # a large alpha: the convex hull
    [[2, 1], [1, 0], [0, 3], [3, 2]]
    >>> alpha_hull(square, 0.1).ends.tolist()      # too small: every point alone
    [[0, 0], [1, 1], [2, 2], [3, 3], [4, 4]]

    R gives the same arcs, chained from another first one ([0, 3]: the first edge of
    S-hull's first triangle), and lists the lone points in grDevices' chull order (1, 0,
    3, 2); neither changes molaR's stop, warning or area.
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    edges = delaunay_edges(points)
    extremes, shape = alpha_shape(edges, points, alpha)
    arcs, ends = _one_sided_arcs(edges, shape, points, alpha)
    cut = CutArcs(arcs, ends, points)
    if any_pair_acts(arcs, ends, cut.crossings):
        cut.run()
    elif len(arcs) == 1:
        cut.run()  # alphahull's failure on a single arc
    arcs, ends, cut_points = cut.result()
    order = chained(ends)
    arcs, ends = arcs[order], ends[order]
    alone = extremes[~np.isin(extremes, ends)]
    if len(alone):
        arcs = np.vstack([arcs, np.column_stack([points[alone], np.zeros((len(alone), 4))])])
        ends = np.vstack([ends, np.column_stack([alone, alone])])
    return AlphaHull(
        arcs, ends.astype(np.int64), cut_points, len(cut_points) - len(points), len(edges.left_out)
    )


def _refuse_duplicates(points: np.ndarray, rounded: np.ndarray) -> None:
    """interp's `tri.mesh()` refuses points whose x and y read the same as R prints them
    (15 significant digits), then S-hull points the same in single precision, in which it
    works. Points the same to 15 digits are the same in single precision: both are found
    among the latter."""
    key = rounded.view(np.int64).ravel()  # the two singles of a point as one integer
    order = np.argsort(key, kind="stable")
    twice = np.flatnonzero(key[order][1:] == key[order][:-1])
    if not len(twice):
        return
    first, second = sorted((int(order[twice[0]]), int(order[twice[0] + 1])))
    if all(f"{points[first, k]:.15g}" == f"{points[second, k]:.15g}" for k in (0, 1)):
        raise MeshError(
            "interp's tri.mesh: duplicate data points (points "
            f"{first} and {second} are the same to 15 digits)"
        )
    raise MeshError(
        "interp's tri.mesh: shull: duplicate points found (points "
        f"{first} and {second} are the same in single precision)"
    )


def _near_origin_twins(points: np.ndarray) -> np.ndarray:
    """Points within 1e-13 of the extent of an earlier one, which single precision still
    tells apart: only near the origin (a dome's apex over molaR's added origin)."""
    from scipy.spatial import cKDTree

    scale = float(np.abs(points).max()) or 1.0
    small = np.flatnonzero(np.abs(points).max(axis=1) < 1e-5 * scale)
    if len(small) < 2:
        return np.zeros(0, dtype=np.int64)
    pairs = cKDTree(points[small]).query_pairs(1e-13 * scale, output_type="ndarray")
    return np.unique(small[pairs.max(axis=1)]) if len(pairs) else np.zeros(0, dtype=np.int64)


def _triangulation(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The Delaunay triangles (counterclockwise, as interp lists them), the triangle
    across each corner's opposite edge (-1: none), and the points left out.

    S-hull works on the points rounded to single precision, so its triangles are those of
    the rounded points: Shewchuk's Triangle (libigl's, exact predicates) triangulates them.
    A point within 1e-13 of the extent of another (only possible near the origin) is left
    out: S-hull triangulates it in single precision, which is not reproduced."""
    import igl
    import igl.triangle

    if len(points) <= 2:
        raise MeshError("alphahull: at least three non-collinear points are required")
    rounded = points.astype(np.float32) + np.float32(0.0)  # -0.0 is 0.0 to S-hull
    _refuse_duplicates(points, rounded)
    left_out = _near_origin_twins(points)
    kept = np.setdiff1d(np.arange(len(points)), left_out)
    given = np.ascontiguousarray(rounded[kept], dtype=np.float64)
    made, corners, *_ = igl.triangle.triangulate(given, flags="Qc")
    if len(corners) == 0:
        raise MeshError("interp's tri.mesh: shull: linear structure, aborting")
    if len(made) != len(given):
        raise MeshError("Triangle added or dropped points: the triangulation is not the points'")
    adjacency, _ = igl.triangle_triangle_adjacency(corners)
    neighbours = adjacency[:, [1, 2, 0]]  # libigl's edge k runs from corner k to k + 1
    corners = kept[corners]
    clockwise = _cross(points[corners[:, 0]], points[corners[:, 1]], points[corners[:, 2]]) < 0
    corners[clockwise] = corners[clockwise][:, [0, 2, 1]]
    neighbours[clockwise] = neighbours[clockwise][:, [0, 2, 1]]
    return corners, neighbours, left_out


def delaunay_edges(points: np.ndarray) -> DelaunayEdges:
    """alphahull's `delvor()`: the Delaunay edges, each once, in its order (the triangles'
    first edges, then their second, then their third; a triangle's k-th edge is the one
    opposite its k-th corner), with interp's circumcentres and `dummycoor`'s far points."""
    corners, neighbours, left_out = _triangulation(points)
    centres = _interp_circumcentres(points, corners)
    triangles = np.arange(len(corners))
    rows = np.vstack(
        [
            np.column_stack(
                [corners[:, a], corners[:, b], triangles, neighbours[:, k], corners[:, k]]
            )
            for k, (a, b) in enumerate(((1, 2), (0, 2), (0, 1)))
        ]
    )
    low, high = np.minimum(rows[:, 0], rows[:, 1]), np.maximum(rows[:, 0], rows[:, 1])
    _, first = np.unique(low * len(points) + high, return_index=True)
    rows = rows[np.sort(first)]
    on_hull = rows[:, 3] < 0
    second = centres[np.where(on_hull, 0, rows[:, 3])]
    second[on_hull] = _far_points(points, rows[on_hull], centres)
    return DelaunayEdges(rows[:, :2], centres[rows[:, 2]], second, on_hull, left_out)


def _cross(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _interp_circumcentres(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """interp's `circum()` (which `delvor` calls): the circumcentre from barycentric
    weights made of the squared side lengths, in its order of operations."""
    x, y = points[corners, 0], points[corners, 1]

    def squared_side(i, j):
        length = np.sqrt(
            (x[:, j] - x[:, i]) * (x[:, j] - x[:, i]) + (y[:, j] - y[:, i]) * (y[:, j] - y[:, i])
        )
        return length * length

    aa, bb, cc = squared_side(0, 1), squared_side(1, 2), squared_side(2, 0)
    p = aa * (-aa + bb + cc)
    q = bb * (aa - bb + cc)
    r = cc * (aa + bb - cc)
    s = p + q + r
    p, q, r = p / s, q / s, r / s
    return np.column_stack(
        [q * x[:, 0] + r * x[:, 1] + p * x[:, 2], q * y[:, 0] + r * y[:, 1] + p * y[:, 2]]
    )


def _far_points(points: np.ndarray, rows: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """alphahull's `dummycoor()` for the hull edges: the circumcentre of the edge's own
    triangle moved across the edge, away from the hull, by the points' extent over the
    edge's length (its normal divided by the squared length)."""
    away = max(np.ptp(points[:, 0]), np.ptp(points[:, 1]))
    start, end, third = points[rows[:, 0]], points[rows[:, 1]], points[rows[:, 4]]
    along = end - start
    across = np.column_stack([along[:, 1], -along[:, 0]])
    norm = r_sums_of_squares(across)
    across = across / np.where(norm > 0, norm, 1.0)[:, None]
    # dummycoor asks whether the edge's middle moved a little along `across` lies in the
    # hull, which is where the edge's own triangle lies
    inward = _cross(start, end, third) < 0
    centre = centres[rows[:, 2]]
    return np.where(inward[:, None], centre - away * across, centre + away * across)


def r_sums_of_squares(vectors: np.ndarray) -> np.ndarray:
    """R's `sum(v^2)` of each row of two: the squares added in long double."""
    squares = vectors * vectors
    return (squares[:, 0].astype(np.longdouble) + squares[:, 1]).astype(np.float64)


def _distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """R's sqrt((x1 - x2)^2 + (y1 - y2)^2), row by row."""
    dx, dy = a[:, 0] - b[:, 0], a[:, 1] - b[:, 1]
    return np.sqrt(dx * dx + dy * dy)


def _between(first: np.ndarray, second: np.ndarray, middle: np.ndarray) -> np.ndarray:
    """alphahull's `rank(c(m1, m2, pm))[3] == 2` on x (on y where the two centres share
    their x): the edge's middle lies between the two centres (or all three are equal)."""
    vertical = first[:, 0] == second[:, 0]
    axis = np.where(vertical, 1, 0)
    rows = np.arange(len(first))
    a, b, m = first[rows, axis], second[rows, axis], middle[rows, axis]
    return ((np.minimum(a, b) < m) & (m < np.maximum(a, b))) | ((a == b) & (b == m))


def alpha_shape(
    edges: DelaunayEdges, points: np.ndarray, alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """alphahull's `ashape()`: the alpha-extremes (the points of the convex hull, then, in
    order, every other point on an empty circle of radius over alpha; R lists the hull's in
    grDevices' chull order, here they are in index order) and the rows of `edges` in the
    alpha shape (lmin <= alpha <= lmax)."""
    x1 = points[edges.ends[:, 0]]
    first = _distances(x1, edges.first)
    second = np.where(edges.on_hull, np.inf, _distances(x1, edges.second))
    on_boundary = np.zeros(len(points), dtype=bool)
    on_boundary[edges.ends[edges.on_hull].ravel()] = True
    corners = None
    if on_boundary.all():  # perhaps no point inside chull's hull (its corners only)
        from scipy.spatial import ConvexHull

        corners = ConvexHull(points).vertices
    if corners is not None and len(corners) == len(points):
        extreme = on_boundary  # alphahull takes chull's points alone
    else:  # the hull's points have an infinite circle: they are among these
        largest = np.full(len(points), -np.inf)
        for column in (0, 1):
            np.maximum.at(largest, edges.ends[:, column], np.maximum(first, second))
        extreme = alpha < largest
    extremes = np.concatenate(
        [np.flatnonzero(extreme & on_boundary), np.flatnonzero(extreme & ~on_boundary)]
    )
    candidate = extreme[edges.ends].all(axis=1)
    middle = 0.5 * (points[edges.ends[:, 0]] + points[edges.ends[:, 1]])
    half = _distances(points[edges.ends[:, 0]], points[edges.ends[:, 1]]) * 0.5
    between = _between(edges.first, edges.second, middle)
    low = np.minimum(first, second)
    low = np.where(between, np.minimum(low, half), low)
    high = np.maximum(first, second)
    high = np.where(between, np.maximum(high, half), high)
    return extremes, np.flatnonzero(candidate & (low <= alpha) & (alpha <= high))


def _rotated(vx, vy, angle):
    """alphahull's `rotation(v, theta)`: v turned clockwise by `angle`."""
    cos, sin = libm.cos(angle), libm.sin(angle)
    return cos * vx + sin * vy, -sin * vx + cos * vy


@dataclass(frozen=True)
class _Side:
    """What `complement()` computes of one side of each edge: the distance from the
    edge's first end to the side's centre (a circumcentre, or the far point of a hull
    edge), the distance from the edge's middle to it, and the unit vector from it to the
    middle (0 where they coincide)."""

    radius: np.ndarray
    to_middle: np.ndarray
    direction: np.ndarray


def _side(x1: np.ndarray, centre: np.ndarray, middle: np.ndarray) -> _Side:
    to_middle = _distances(centre, middle)
    safe = np.where(to_middle != 0, to_middle, 1.0)[:, None]
    direction = np.where(to_middle[:, None] != 0, (middle - centre) / safe, 0.0)
    return _Side(_distances(x1, centre), to_middle, direction)


def _one_sided_arcs(
    edges: DelaunayEdges, shape: np.ndarray, points: np.ndarray, alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """`ahull()`'s first arcs: for each edge of the alpha shape (in order) whose pieces of
    the complement lie on one side only, the smallest ball there (of radius alpha where one
    fits, else the triangle's circumcircle), with its two ends in the order the arc runs.

    `complement()` gives a side of an edge a ball of radius alpha (cases 1.2, 1.3.1, 2.2,
    2.3.1) where the side is open (its circumcircle larger than alpha, or beyond the hull)
    and alpha exceeds half the edge, the circumcircle itself (1.1, 2.1) where it is larger
    than alpha, and a hull edge its outer half plane; an edge with pieces on both sides is
    inside the complement and gets no arc."""
    ends = edges.ends[shape]
    x1, x2 = points[ends[:, 0]], points[ends[:, 1]]
    on_hull = edges.on_hull[shape]
    middle = (x1 + x2) * 0.5
    half = _distances(x1, x2) * 0.5
    room = alpha * alpha - half * half
    between = _between(edges.first[shape], edges.second[shape], middle)
    first, second = _side(x1, edges.first[shape], middle), _side(x1, edges.second[shape], middle)
    big = (first.radius > alpha, ~on_hull & (second.radius > alpha))
    fits = (room > 0) & between
    depth = alpha - np.sqrt(np.maximum(room, 0.0))
    ball = (
        big[0] & (room > 0) & (fits | (depth < second.radius - second.to_middle)),
        (big[1] | on_hull) & (room > 0) & (fits | (depth < first.radius - first.to_middle)),
    )
    on_first, on_second = big[0] | ball[0], big[1] | ball[1] | on_hull
    keep = on_first != on_second
    if (keep & on_second & ~big[1] & ~ball[1]).any():
        raise MeshError(
            "alphahull's ahull: replacement has length zero (a hull edge of the alpha "
            "shape with no ball of the complement beyond it)"
        )
    arcs = np.empty((len(ends), 6))
    for k, side in enumerate((first, second)):
        chosen = (on_first if k == 0 else ~on_first) & keep
        with np.errstate(divide="ignore", invalid="ignore"):
            small = np.sqrt(np.where(room > 0, room, 0.0))
            centre_of_ball = middle - small[:, None] * side.direction
            ball_arc = np.column_stack(
                [
                    centre_of_ball,
                    np.full(len(ends), alpha),
                    side.direction,
                    libm.arctan(half / small),
                ]
            )
            big_arc = np.column_stack(
                [
                    (edges.first if k == 0 else edges.second)[shape],
                    side.radius,
                    side.direction,
                    libm.arctan(half / side.to_middle),
                ]
            )
        arcs[chosen] = np.where(ball[k][chosen, None], ball_arc[chosen], big_arc[chosen])
    arcs, ends, x1, middle = arcs[keep], ends[keep], x1[keep], middle[keep]
    to_start = _rotated(arcs[:, 3], arcs[:, 4], arcs[:, 5])
    along = x1 - middle
    forward = along[:, 0] * to_start[0] + along[:, 1] * to_start[1] > 0
    return arcs, np.where(forward[:, None], ends, ends[:, ::-1])
