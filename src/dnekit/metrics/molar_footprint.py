"""molaR 6.0's RFI footprint: its points, the alpha hull it traces, its two stops, its
warning, its area, and `findA()`'s search for an alpha.

molaR's `RFI()` centres the vertices, adds the origin as one more point, drops each point
whose x and whose y both occur earlier (not necessarily in one point), and does so twice:
in the file's units (the area's frame) and scaled so that molaR's centroid size
(`molar_centroid_size`) is 100 (the hull's frame, in which alpha is given). It traces
alphahull's `ahull()` (`dnekit.metrics.alpha_hull`) in the scaled frame, then

- stops with "alpha adjustment required" where an arc's start repeats (two boundaries
  through one point) or an arc runs from a point to itself (a point on no arc);
- warns that the area is possibly over-estimated where a point of an arc lies strictly
  inside a triangle (origin, arc start, arc end); its barycentric test stops R instead
  ("missing value where TRUE/FALSE needed") where such a triangle is flat;
- sums the areas of those triangles, taken in the file's units from the points with the
  hull's indices, by its Gram determinant, in long double: where the two frames dropped
  different points the indices do not match, and where arcs were cut (indices past the
  points) R stops ("subscript out of bounds"). All of this is reproduced, so that dnekit
  stops, warns and measures where molaR does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..mesh.geometry import first_occurrences, molar_centroid_size
from ..numerics.rstats import r_mean, r_sum
from .alpha_hull import alpha_hull, r_sums_of_squares

# molaR 6.0 RFI()'s default alpha, in its scaled frame (the vignette's prose says 0.06; the
# vignette's own example uses 0.08).
MOLAR_ALPHA = 0.075

STOP = "alpha adjustment required"
REPEATED_START = "two arcs of the alpha hull start at one point"
ALONE = "a point of the alpha hull is on no arc"


@dataclass(frozen=True)
class AlphaFootprint:
    """molaR's footprint: the area of the fan of triangles from the origin to each arc of
    the alpha hull (NaN where molaR stops), the arcs (vertex index pairs into the mesh; -1
    for molaR's added origin and for points where arcs were cut), whether and why molaR
    stops, and whether it warns of an over-estimate."""

    area: float
    arcs: np.ndarray
    stops: bool
    over_estimated: bool
    n_dropped_distinct: int = 0
    reason: str = ""
    n_left_out: int = 0  # points left out of the triangulation (see `alpha_hull`)

    @property
    def adjustment_needed(self) -> bool:
        return self.stops or self.over_estimated


def duplicated(values: np.ndarray) -> np.ndarray:
    """R's duplicated(): True for a value seen earlier in the array."""
    _, first = np.unique(values, return_index=True)
    seen = np.ones(len(values), dtype=bool)
    seen[first] = False
    return seen


def _centred_with_origin(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """molaR's centred vertices with the origin appended, and which of them its duplicate
    test keeps."""
    centred = vertices - np.array([r_mean(vertices[:, k]) for k in range(3)])
    centred = np.vstack([centred, np.zeros(3)])
    return centred, ~(duplicated(centred[:, 0]) & duplicated(centred[:, 1]))


@dataclass(frozen=True)
class MolarPoints:
    """The two point sets of molaR's RFI: `scaled` (the hull's, 2D), `flat` (the area's,
    2D, in the file's units), the mesh vertex of each scaled point (-1: the origin), and
    how many vertices the duplicate test dropped although no other vertex lies at their
    XY position."""

    scaled: np.ndarray
    flat: np.ndarray
    vertex: np.ndarray
    n_dropped_distinct: int


def molar_points(vertices: np.ndarray) -> MolarPoints:
    vertices = np.asarray(vertices, dtype=np.float64)
    flat, flat_kept = _centred_with_origin(vertices)
    scaled, kept = _centred_with_origin(vertices / molar_centroid_size(vertices) * 100)
    vertex = np.r_[np.arange(len(vertices)), -1]
    first, _ = first_occurrences(scaled[:, :2])
    repeated = np.ones(len(scaled), dtype=bool)
    repeated[first] = False
    return MolarPoints(
        scaled[kept, :2],
        flat[flat_kept, :2],
        vertex[kept],
        int((~kept & ~repeated).sum()),
    )


def _warning_test(points: np.ndarray, ends: np.ndarray, origin: int) -> bool:
    """molaR's barycentric test, point by point (sorted) and triangle by triangle (in the
    arcs' order): True at the first point strictly inside a triangle; a comparison with
    NaN (a flat triangle) is R's NA, which stops R unless another test of the three is
    false."""
    if origin >= len(points):
        raise MeshError("molaR's RFI: subscript out of bounds (its origin is past the points)")
    tri1 = points[origin]
    tri2, tri3 = points[ends[:, 0]], points[ends[:, 1]]
    denominator = (tri2[:, 1] - tri3[:, 1]) * (tri1[0] - tri3[:, 0]) + (tri3[:, 0] - tri2[:, 0]) * (
        tri1[1] - tri3[:, 1]
    )
    for chunk in np.array_split(np.unique(ends), max(1, len(np.unique(ends)) // 256)):
        p = points[chunk][:, None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            a = (
                (tri2[:, 1] - tri3[:, 1]) * (p[..., 0] - tri3[:, 0])
                + (tri3[:, 0] - tri2[:, 0]) * (p[..., 1] - tri3[:, 1])
            ) / denominator
            b = (
                (tri3[:, 1] - tri1[1]) * (p[..., 0] - tri3[:, 0])
                + (tri1[0] - tri3[:, 0]) * (p[..., 1] - tri3[:, 1])
            ) / denominator
            g = 1 - a - b
        tests = np.stack([a, b, g])
        false = (tests <= 0).any(axis=0)  # NaN <= 0 is False: only a real "not above 0"
        unknown = np.isnan(tests).any(axis=0)
        decided = np.flatnonzero(~false)
        if len(decided):
            if unknown.ravel()[decided[0]]:
                raise MeshError("molaR's RFI: missing value where TRUE/FALSE needed")
            return True
    return False


def _stop_reason(ends: np.ndarray) -> str:
    """molaR's two stops, in its order, with what each found."""
    if len(np.unique(ends[:, 0])) != len(ends):
        return f"{STOP} ({REPEATED_START})"
    if (ends[:, 0] == ends[:, 1]).any():
        return f"{STOP} ({ALONE})"
    return ""


def _fan_area(flat: np.ndarray, ends: np.ndarray) -> float:
    """molaR's area: 0.5 sqrt(|det G|) of each triangle (origin, start, end), G the Gram
    matrix of the two points, added in order as R adds."""
    if ends.max() >= len(flat):
        raise MeshError("molaR's RFI: subscript out of bounds (arcs were cut: new points)")
    start, end = flat[ends[:, 0]], flat[ends[:, 1]]
    g11, g22 = r_sums_of_squares(start), r_sums_of_squares(end)
    g12 = ((start[:, 0] * end[:, 0]).astype(np.longdouble) + start[:, 1] * end[:, 1]).astype(
        np.float64
    )
    return r_sum(0.5 * np.sqrt(np.abs(g11 * g22 - g12 * g12)))


def alpha_hull_footprint(vertices: np.ndarray, alpha: float = MOLAR_ALPHA) -> AlphaFootprint:
    """The 2D footprint molaR 6.0's `RFI()` measures, from the mesh's vertices as molaR
    reads them (see the module's docstring): its area in the file's units, or where molaR
    stops, NaN and molaR's reason."""
    points = molar_points(vertices)
    try:
        hull = alpha_hull(points.scaled, alpha)
        reason = _stop_reason(hull.ends)
    except MeshError as error:
        hull, reason = None, str(error)
    vertex = np.r_[points.vertex, np.full(hull.n_cuts if hull else 0, -1)]
    arcs = vertex[hull.ends] if hull is not None else np.zeros((0, 2), dtype=np.int64)
    warned, area = False, math.nan
    if not reason:
        try:
            warned = _warning_test(hull.points, hull.ends, len(points.flat) - 1)
            area = _fan_area(points.flat, hull.ends)
        except MeshError as error:
            reason = str(error)
    return AlphaFootprint(
        area=area if not reason else math.nan,
        arcs=arcs,
        stops=bool(reason),
        over_estimated=warned and not reason,
        n_dropped_distinct=points.n_dropped_distinct,
        reason=reason,
        n_left_out=hull.n_left_out if hull is not None else 0,
    )


def find_alpha(vertices: np.ndarray, alpha: float = MOLAR_ALPHA) -> float:
    """molaR 6.0's `findA()` (`RFI(findAlpha = TRUE)`): from `alpha`, steps of 0.01 up while
    the hull makes molaR stop, of 0.001 up while it warns of an over-estimate, then back down
    by 0.005 towards the smallest alpha that passes, in molaR's own arithmetic (its tests of
    equality between sums of steps included), in at most 99 hulls.

    Raises
    ------
    MeshError
        Where findA stops: "alpha search failed after 100 attempts", or an error of
        alphahull or of findA's barycentric test (molaR's RFI then uses the alpha it was
        given).
    """
    return find_alpha_of_points(molar_points(vertices).scaled, alpha)


def find_alpha_of_points(points: np.ndarray, alpha: float = MOLAR_ALPHA) -> float:
    """`find_alpha` of molaR's points as given (2D, in its scaled frame; the last is the
    one its barycentric test takes as the origin)."""
    current, high, low = alpha, alpha + 1, 0.0
    for attempt in range(1, 101):
        if attempt == 100:
            raise MeshError("alpha search failed after 100 attempts (molaR's findA)")
        hull = alpha_hull(points, current)
        if _stop_reason(hull.ends):
            low, current = current, current + 0.01
            if current > high:
                current = current - 0.009
            continue
        if _warning_test(hull.points, hull.ends, len(points) - 1):
            low, current = current, current + 0.001
            continue
        if low == current - 0.001:
            break
        high, current = current, current - 0.005
        if current <= low:
            current = low + 0.001
        if current <= 0:
            current = 0.000001
        if current == high:
            break
    return current
