"""Where arcs of alphahull's alpha hull cross: `ahull()`'s loop over every pair of arcs
whose circles cross at two points, which shortens two arcs that overlap at a shared end and
splits two arcs that cross, adding the points where they meet; its shortcut, the same
decisions for every pair at once where none acts; and the arcs' order (`chained`).

Decisions follow alphahull 2.5's code operation by operation (the C library's acos, cos,
sin and atan, as R calls them; R's stable sort of four angles; its recycling comparison
where an angle is NaN), so that they agree with it at near-ties too."""

from __future__ import annotations

import math
from collections import defaultdict, deque

import numpy as np

from ..errors import MeshError
from ..numerics import libm


def _circle_crossings(arcs: np.ndarray) -> list[np.ndarray]:
    """For each arc, the other arcs whose circles cross its circle at two points, by
    alphahull's `inter()` (candidates from a k-d tree of the centres)."""
    from scipy.spatial import cKDTree

    n = len(arcs)
    centres, radii = arcs[:, :2], arcs[:, 2]
    tree = cKDTree(centres)
    pairs = [np.zeros((0, 2), dtype=np.int64)]
    small = radii <= np.median(radii) if n else radii.astype(bool)
    reach = 2 * float(radii[small].max()) * (1 + 1e-9) if small.any() else 0.0
    if small.any():
        found = tree.query_pairs(reach, output_type="ndarray")
        pairs.append(found[small[found].all(axis=1)])
    for large in np.flatnonzero(~small):
        near = np.array(
            tree.query_ball_point(centres[large], (radii[large] + radii.max()) * (1 + 1e-9))
        )
        near = near[(near != large) & (small[near] | (near > large))] if len(near) else near
        pairs.append(np.column_stack([np.full(len(near), large), near]).astype(np.int64))
    pairs = np.vstack(pairs)
    a, b = pairs[:, 0], pairs[:, 1]
    dx, dy = centres[b, 0] - centres[a, 0], centres[b, 1] - centres[a, 1]
    d = np.sqrt(dx * dx + dy * dy)
    r1, r2 = radii[a], radii[b]
    gap = np.maximum(r1, r2) - np.minimum(r1, r2)
    two = ~((d == 0) & (r1 == r2)) & ~(d > r1 + r2) & ~(d <= gap) & (d != r1 + r2)
    a, b = a[two], b[two]
    both = np.concatenate([a, b]), np.concatenate([b, a])
    order = np.lexsort((both[1], both[0]))
    starts = np.searchsorted(both[0][order], np.arange(n + 1))
    partners = both[1][order]
    return [partners[starts[k] : starts[k + 1]] for k in range(n)]


def _acos(value: float) -> float:
    return math.acos(value) if -1.0 <= value <= 1.0 else math.nan


def _angle_from_x(vx: float, vy: float) -> float:
    """alphahull's angle of a unit vector from the x axis, in [0, 2 pi)."""
    return _acos(vx) if vy >= 0 else 2 * math.pi - _acos(vx)


def _turned(vx: float, vy: float, angle: float) -> tuple[float, float]:
    cos, sin = math.cos(angle), math.sin(angle)
    return cos * vx + sin * vy, -sin * vx + cos * vy


NAMES = ("theta1", "theta2", "beta1", "beta2")
# The orders of the four angles that alphahull's loop tests (its `order == c(...)`).
ORDERS = {
    "touch_before": ("beta1", "beta2", "theta1", "theta2"),
    "inner": ("theta1", "beta1", "beta2", "theta2"),
    "unclear_before": ("beta1", "theta1", "beta2", "theta2"),
    "touch_after": ("theta1", "theta2", "beta1", "beta2"),
    "unclear_after": ("theta1", "beta1", "theta2", "beta2"),
}
# Two arcs sharing an end, one starting where the other ends: (touching, overlapping,
# unclear, and the two angles whose gap decides the unclear case).
_SHARED_START = (
    *(ORDERS[k] for k in ("touch_before", "inner", "unclear_before")),
    "theta1",
    "beta1",
)
_SHARED_END = (*(ORDERS[k] for k in ("touch_after", "inner", "unclear_after")), "theta2", "beta2")


def _same_order(order: list[str], pattern: tuple[str, ...]) -> bool:
    """R's `all(order == pattern)`, recycling the shorter (sort() drops NaN angles)."""
    if not order:
        return True
    length = max(len(order), len(pattern))
    return all(order[k % len(order)] == pattern[k % len(pattern)] for k in range(length))


def _limits(theta: float, from_x: float, toward: tuple[float, float], spread: float):
    """The arc's two limits (-theta, theta) and the two crossings (beta1, beta2) as angles
    about the arc's middle, and their names in increasing order (R's stable sort)."""
    turned = _turned(toward[0], toward[1], from_x)
    if math.isnan(turned[1]):
        raise MeshError("alphahull's ahull: missing value where TRUE/FALSE needed")
    angle = _acos(turned[0]) if turned[1] >= 0 else -_acos(turned[0])
    angles = dict(zip(NAMES, (-theta, theta, angle - spread, angle + spread), strict=True))
    present = [name for name in NAMES if not math.isnan(angles[name])]
    return angles, sorted(present, key=angles.__getitem__)


def _r_norm(x: float, y: float) -> float:
    """R's sqrt(sum(v^2)) of a vector of two (the squares added in long double)."""
    return math.sqrt(float(np.longdouble(x * x) + np.longdouble(y * y)))


class CutArcs:
    """`ahull()`'s loop over every ordered pair of arcs whose circles cross at two points:
    where two arcs that share an end overlap, both are shortened to meet at a new point;
    where two arcs cross, each is split in two at the crossings. Pairs whose circles do
    not cross at two points do nothing there, so only those are visited, in alphahull's
    order, and arcs added by a split are visited too (a split keeps the circle)."""

    def __init__(self, arcs: np.ndarray, ends: np.ndarray, points: np.ndarray):
        self.given = (arcs, ends, points)
        self.arcs = [list(row) for row in arcs.tolist()]
        self.ends = [list(row) for row in ends.tolist()]
        self.points: list[tuple[float, float]] = []  # the points added, after the given
        self.n_given = len(points)
        self.circle = list(range(len(arcs)))  # arc -> the original arc whose circle it has
        self.on_circle = [[k] for k in range(len(arcs))]
        self.crossings = _circle_crossings(arcs) if len(arcs) else []

    def run(self) -> None:
        if len(self.arcs) == 1:
            raise MeshError(
                "alphahull's ahull fails on a hull of one arc (R: attempt to set 'colnames' "
                "on an object with less than two dimensions)"
            )
        watch = 0
        while watch < len(self.arcs):
            partners = set(self.crossings[self.circle[watch]].tolist())
            visit = sorted(k for c in partners for k in self.on_circle[c])
            position = 0
            while position < len(visit):
                j = visit[position]
                added = self._pair(watch, j, first_pair=(watch, j) == (0, 1))
                visit.extend(k for k in added if self.circle[k] in partners)
                position += 1
            watch += 1

    def result(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The arcs, their ends and the points (the given, then those added)."""
        arcs, ends, points = self.given
        if len(self.arcs) == len(arcs) and not self.points:
            arcs = np.array(self.arcs, dtype=np.float64).reshape(-1, 6)
            return arcs, np.array(self.ends, dtype=np.int64).reshape(-1, 2), points
        added = np.array(self.points, dtype=np.float64).reshape(-1, 2)
        return (
            np.array(self.arcs, dtype=np.float64).reshape(-1, 6),
            np.array(self.ends, dtype=np.int64).reshape(-1, 2),
            np.vstack([points, added]),
        )

    def _pair(self, watch: int, j: int, first_pair: bool) -> list[int]:
        """One step of the loop: what alphahull does with the arcs `watch` and `j`."""
        (c11, c12, r1, vx, vy, theta), (c21, c22, r2) = self.arcs[watch], self.arcs[j][:3]
        d = math.sqrt((c21 - c11) * (c21 - c11) + (c22 - c12) * (c22 - c12))
        near = ((d * d - r2 * r2) + r1 * r1) / (2 * d)
        toward, spread = ((c21 - c11) / d, (c22 - c12) / d), _acos(near / r1)
        from_x = _angle_from_x(vx, vy)
        angles, order = _limits(theta, from_x, toward, spread)
        mine, theirs = self.ends[watch], self.ends[j]
        shared = [theirs.index(e) + 1 if e in theirs else 0 for e in mine]
        if sum(shared) == 3:
            raise MeshError(
                "alphahull's ahull: subscript out of bounds (two arcs on the same two points)"
            )
        if sum(shared):
            if mine[0] == theirs[1]:
                patterns = _SHARED_START
            elif mine[1] == theirs[0]:
                patterns = _SHARED_END
            else:
                return []
            case = _overlap_case(order, angles, patterns)
            if case is None and first_pair:
                raise MeshError("alphahull's ahull: object 'case' not found")
            if case == 2:
                self._meet(watch, j, angles, from_x, at_start=mine[0] == theirs[1])
            return []
        inner = ORDERS["inner"]
        if not _same_order(order, inner):
            return []
        far = d - near
        back = (-toward[0], -toward[1])
        their_from_x = _angle_from_x(*self.arcs[j][3:5])
        _, their_order = _limits(self.arcs[j][5], their_from_x, back, _acos(far / r2))
        if not _same_order(their_order, inner):
            return []
        return self._split(watch, j, angles, from_x)

    def _add_point(self, watch: int, angle: float, turn: float) -> int:
        """A new point on the circle of `watch`, at `angle` from a unit vector `turn`."""
        c1, c2, r = self.arcs[watch][:3]
        vx, vy = _turned(1.0, 0.0, turn)
        px, py = _turned(vx, vy, angle)
        self.points.append((c1 + r * px, c2 + r * py))
        return self.n_given + len(self.points) - 1

    def _point(self, k: int) -> tuple[float, float]:
        if k < self.n_given:
            return tuple(self.given[2][k].tolist())
        return self.points[k - self.n_given]

    def _aimed(self, j: int, new: int, other: int) -> list[float]:
        """Arc j's unit vector and half angle once it runs between points `new` and
        `other`, as alphahull recomputes them."""
        (nx, ny), (ox, oy) = self._point(new), self._point(other)
        mx, my = (nx + ox) * 0.5, (ny + oy) * 0.5
        half = _r_norm(mx - ox, my - oy)
        vx, vy = mx - self.arcs[j][0], my - self.arcs[j][1]
        length = _r_norm(vx, vy)
        return [vx / length, vy / length, math.atan(half / length)]

    def _meet(self, watch: int, j: int, angles: dict, from_x: float, at_start: bool) -> None:
        """Two arcs that share an end and overlap: both end at a new point between."""
        theta = self.arcs[watch][5]
        if at_start:  # j ends where watch starts
            middle = (angles["theta2"] - angles["beta2"]) / 2
            turn, angle, mine, theirs = -theta + middle - from_x, middle, 0, 1
        else:
            middle = (angles["beta1"] - angles["theta1"]) / 2
            turn, angle, mine, theirs = theta - middle - from_x, -middle, 1, 0
        new = self._add_point(watch, angle, turn)
        vx, vy = _turned(1.0, 0.0, turn)
        self.arcs[watch][3:6] = [vx, vy, middle]
        self.ends[watch][mine] = new
        self.arcs[j][3:6] = self._aimed(j, new, self.ends[j][1 - theirs])
        self.ends[j][theirs] = new

    def _split(self, watch: int, j: int, angles: dict, from_x: float) -> list[int]:
        """Two arcs that cross: each is cut in two at the crossings (two new points), the
        second halves appended as new arcs."""
        c1, c2, r, _, _, theta = self.arcs[watch]
        middle = (angles["beta1"] - angles["theta1"]) / 2
        middle2 = (angles["theta2"] - angles["beta2"]) / 2
        turn, turn2 = theta - middle - from_x, -theta + middle2 - from_x
        first = self._add_point(watch, -middle, turn)
        second = self._add_point(watch, middle2, turn2)
        self.arcs[watch][3:6] = [*_turned(1.0, 0.0, turn), middle]
        self._append(
            watch, [c1, c2, r, *_turned(1.0, 0.0, turn2), middle2], [second, self.ends[watch][1]]
        )
        self.ends[watch][1] = first
        start = self.ends[j][0]
        self.ends[j][0] = first
        self.arcs[j][3:6] = self._aimed(j, first, self.ends[j][1])
        self._append(j, [*self.arcs[j][:3], *self._aimed(j, second, start)], [start, second])
        return [len(self.arcs) - 2, len(self.arcs) - 1]

    def _append(self, like: int, arc: list[float], ends: list[int]) -> None:
        self.arcs.append(arc)
        self.ends.append(ends)
        self.circle.append(self.circle[like])
        self.on_circle[self.circle[like]].append(len(self.arcs) - 1)


def _overlap_case(order: list[str], angles: dict, patterns: tuple) -> int | None:
    """alphahull's case for two arcs sharing an end: 1 (they only touch), 2 (they overlap),
    None (neither: alphahull leaves its `case` as it was)."""
    touching, overlapping, unclear, first, second = patterns
    if _same_order(order, touching):
        return 1
    if _same_order(order, overlapping):
        return 2
    if _same_order(order, unclear):
        control = (angles[first] - angles[second]) / 2
        if math.isnan(control):
            raise MeshError("alphahull's ahull: missing value where TRUE/FALSE needed")
        return 2 if abs(control) < 1e-5 else 1
    return None


def chained(ends: np.ndarray) -> np.ndarray:
    """`ahull()`'s order of the arcs: from the first, each followed by the first remaining
    arc that starts where it ends; where none does, the first remaining arc."""
    n = len(ends)
    starting = defaultdict(deque)
    for k, start in enumerate(ends[:, 0].tolist()):
        starting[start].append(k)
    used = np.zeros(n, dtype=bool)
    order: list[int] = []
    next_unused = 0
    while len(order) < n:
        while used[next_unused]:
            next_unused += 1
        current = next_unused
        while current is not None:
            used[current] = True
            order.append(current)
            queue = starting[int(ends[current, 1])]
            while queue and used[queue[0]]:
                queue.popleft()
            current = queue[0] if queue else None
    return np.array(order, dtype=np.int64)


# ORDERS as positions in NAMES, for np.argsort's rows
_PATTERNS = {name: tuple(NAMES.index(n) for n in order) for name, order in ORDERS.items()}


def _orders(theta, from_x, toward_x, toward_y, spread):
    """`_limits` of many pairs at once: the four angles and whether each order of
    `_PATTERNS` is theirs (NaN angles flagged)."""
    cos, sin = libm.cos(from_x), libm.sin(from_x)
    turned_x, turned_y = cos * toward_x + sin * toward_y, -sin * toward_x + cos * toward_y
    angle = np.where(turned_y >= 0, libm.arccos(turned_x), -libm.arccos(turned_x))
    angles = np.column_stack([-theta, theta, angle - spread, angle + spread])
    order = np.argsort(angles, axis=1, kind="stable")
    matches = {name: (order == pattern).all(axis=1) for name, pattern in _PATTERNS.items()}
    return angles, matches, np.isnan(angles).any(axis=1) | np.isnan(turned_y)


def _from_x(vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    return np.where(vy >= 0, libm.arccos(vx), 2 * math.pi - libm.arccos(vx))


def any_pair_acts(arcs: np.ndarray, ends: np.ndarray, crossings: list[np.ndarray]) -> bool:
    """Whether any pair of `_CutArcs`' loop would change an arc, or stop alphahull, with
    the arcs as they are: the loop's decisions for every pair at once, in the same
    arithmetic. Where none would, the loop changes nothing and need not run (it is the
    usual case: alphahull cuts arcs only where the hull is about to fail anyway)."""
    if len(arcs) < 2:
        return False
    watch = np.repeat(np.arange(len(arcs)), [len(c) for c in crossings])
    j = np.concatenate(crossings) if len(watch) else np.zeros(0, dtype=np.int64)
    if not len(j):
        return False
    (c11, c12, r1, vx, vy, theta), (c21, c22, r2) = arcs[watch].T, arcs[j][:, :3].T
    d = np.sqrt((c21 - c11) * (c21 - c11) + (c22 - c12) * (c22 - c12))
    near = ((d * d - r2 * r2) + r1 * r1) / (2 * d)
    toward_x, toward_y = (c21 - c11) / d, (c22 - c12) / d
    angles, mine, unknown = _orders(
        theta, _from_x(vx, vy), toward_x, toward_y, libm.arccos(near / r1)
    )
    (m0, m1), (t0, t1) = ends[watch].T, ends[j].T
    both = ((m0 == t0) | (m0 == t1)) & ((m1 == t0) | (m1 == t1))
    before, after = m0 == t1, ~(m0 == t1) & (m1 == t0)
    shared = (m0 == t0) | (m0 == t1) | (m1 == t0) | (m1 == t1)
    control_before = np.abs((angles[:, 0] - angles[:, 2]) / 2) < 1e-5
    control_after = np.abs((angles[:, 1] - angles[:, 3]) / 2) < 1e-5
    overlap = (before & (mine["inner"] | (mine["unclear_before"] & control_before))) | (
        after & (mine["inner"] | (mine["unclear_after"] & control_after))
    )
    undecided = (before & ~mine["touch_before"] & ~mine["inner"] & ~mine["unclear_before"]) | (
        after & ~mine["touch_after"] & ~mine["inner"] & ~mine["unclear_after"]
    )
    first = (watch == 0) & (j == 1)
    crossing = ~shared & mine["inner"]
    if crossing.any():
        k = np.flatnonzero(crossing)
        _, theirs, their_unknown = _orders(
            arcs[j[k], 5],
            _from_x(arcs[j[k], 3], arcs[j[k], 4]),
            -toward_x[k],
            -toward_y[k],
            libm.arccos((d[k] - near[k]) / r2[k]),
        )
        crossing[k] = theirs["inner"] | their_unknown
    return bool((overlap | both | unknown | crossing | (first & undecided)).any())
