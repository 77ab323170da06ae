"""Concave hulls of points in the plane, as concaveman draws them, and doolkit's footprints.

doolkit 1.42's `area2d(mesh, method = "concave")`, its default footprint on Linux, is the
area of `concaveman::concaveman()` of the projected vertices: the R package concaveman runs
mapbox's JavaScript concaveman 1.1 (concavity 2, no length threshold) through V8. The
algorithm (the "digging" of Park and Oh 2012, as mapbox implements it):

1. the convex hull (Andrew's monotone chain, after culling the points inside the
   quadrilateral of the four extreme points), as a ring of edges, each in a first-in
   first-out queue;
2. for the edge (b, c) at the head of the queue, with neighbours a -> b and c -> d on the
   ring: the point p nearest to the segment (b, c) among those not yet on the ring, within
   squared distance |bc|^2 / concavity^2, that is strictly nearer to (b, c) than to (a, b)
   and to (c, d), and whose segments b-p and p-c cross no edge of the ring;
3. if p is within that distance of b or c, it joins the ring between b and c and both new
   edges go to the back of the queue; otherwise the edge stays.

What decides agreement to many digits is how R hands the points over: `jsonlite::toJSON`
with its default of 4 decimal digits (`jsonlite_rounded`), after doolkit has moved the
footprint to start at 0 in X and Y. The hull is then traced on the rounded points, and its
area is that of the rounded polygon. Orientation tests are exact, as robust-orientation's
are; distances follow the JavaScript's order of operations."""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..errors import ParameterError
from ..presets import check_choice
from .polygons import convex_hull_order, orientation_sign

CONCAVITY = 2.0

LENGTH_THRESHOLD = 0.0

# concaveman indexes the points in an R-tree (rbush 1.4, 16 entries a node) and searches it
# by a box-to-segment distance that is wrong for a box of zero width or height (the box of
# a single point, say): the search then skips points it should see. Its choices, and so the
# hull, depend on that, so the tree is built and searched here as rbush builds it.
TREE_NODE_SIZE = 16


class _TreeNode:
    __slots__ = ("children", "leaf", "box", "parent")

    def __init__(self, children, leaf):
        self.children = children
        self.leaf = leaf
        self.box = None
        self.parent = None


class _PointTree:
    """rbush 1.4's R-tree of points (`load` and `remove` only, as concaveman uses it)."""

    def __init__(self, xs: list[float], ys: list[float]):
        self.xs, self.ys = xs, ys
        self.leaf_of: dict[int, _TreeNode] = {}
        items = list(range(len(xs)))
        self.root = self._build(items, 0, len(items) - 1, 0) if items else _TreeNode([], True)
        if not items:
            self.root.box = [math.inf, math.inf, -math.inf, -math.inf]

    def _leaf(self, children: list[int]) -> _TreeNode:
        node = _TreeNode(children, True)
        for point in children:
            self.leaf_of[point] = node
        self._fit(node)
        return node

    def _fit(self, node: _TreeNode) -> None:
        if node.leaf:
            xs = [self.xs[k] for k in node.children]
            ys = [self.ys[k] for k in node.children]
        else:
            xs = [c.box[0] for c in node.children] + [c.box[2] for c in node.children]
            ys = [c.box[1] for c in node.children] + [c.box[3] for c in node.children]
        node.box = (
            [min(xs), min(ys), max(xs), max(ys)]
            if xs
            else [math.inf, math.inf, -math.inf, -math.inf]
        )

    def _build(self, items: list[int], left: int, right: int, height: int) -> _TreeNode:
        count = right - left + 1
        size = TREE_NODE_SIZE
        if count <= size:
            return self._leaf(items[left : right + 1])
        if not height:
            height = math.ceil(math.log(count) / math.log(size))
            size = math.ceil(count / size ** (height - 1))
        node = _TreeNode([], False)
        per_child = math.ceil(count / size)
        per_column = per_child * math.ceil(math.sqrt(size))
        _multi_select(items, left, right, per_column, self.xs)
        for column in range(left, right + 1, per_column):
            column_end = min(column + per_column - 1, right)
            _multi_select(items, column, column_end, per_child, self.ys)
            for start in range(column, column_end + 1, per_child):
                child = self._build(
                    items, start, min(start + per_child - 1, column_end), height - 1
                )
                child.parent = node
                node.children.append(child)
        self._fit(node)
        return node

    def remove(self, point: int) -> None:
        node = self.leaf_of.pop(point, None)
        if node is None:
            return  # already out (a point twice among the corners): rbush finds nothing
        node.children.remove(point)
        while node is not None:
            parent = node.parent
            if node.children:
                self._fit(node)
            elif parent is not None:
                parent.children.remove(node)
            else:
                self.root = _TreeNode([], True)
                self._fit(self.root)
            node = parent


def _multi_select(items: list[int], left: int, right: int, group: int, key: list[float]) -> None:
    """rbush's multiSelect: groups of `group` items, the groups in order of `key`."""
    stack = [left, right]
    while stack:
        right = stack.pop()
        left = stack.pop()
        if right - left <= group:
            continue
        middle = left + math.ceil((right - left) / group / 2) * group
        _select(items, left, right, middle, key)
        stack.extend((left, middle, middle, right))


def _select(items: list[int], left: int, right: int, k: int, key: list[float]) -> None:
    """Floyd and Rivest's selection as rbush (quickselect) writes it: the k-th smallest by
    `key` at k, smaller ones before it, larger after (ties placed as its swaps place them)."""
    while right > left:
        if right - left > 600:
            n = right - left + 1
            i = k - left + 1
            z = math.log(n)
            s = 0.5 * math.exp(2 * z / 3)
            sd = 0.5 * math.sqrt(z * s * (n - s) / n) * (-1 if i - n / 2 < 0 else 1)
            new_left = max(left, math.floor(k - i * s / n + sd))
            new_right = min(right, math.floor(k + (n - i) * s / n + sd))
            _select(items, new_left, new_right, k, key)
        pivot = key[items[k]]
        i, j = left, right
        items[left], items[k] = items[k], items[left]
        if key[items[right]] > pivot:
            items[left], items[right] = items[right], items[left]
        while i < j:
            items[i], items[j] = items[j], items[i]
            i += 1
            j -= 1
            while key[items[i]] < pivot:
                i += 1
            while key[items[j]] > pivot:
                j -= 1
        if key[items[left]] == pivot:
            items[left], items[j] = items[j], items[left]
        else:
            j += 1
            items[j], items[right] = items[right], items[j]
        if j <= k:
            left = j + 1
        if k <= j:
            right = j - 1


class _Queue:
    """tinyqueue 1.2's binary heap of (distance, entry); its order among equal distances
    decides between points at the same distance."""

    def __init__(self):
        self.data: list = []

    def __len__(self):
        return len(self.data)

    def push(self, item) -> None:
        data = self.data
        data.append(item)
        position = len(data) - 1
        while position > 0:
            parent = (position - 1) // 2
            if data[position][0] - data[parent][0] < 0:
                data[parent], data[position] = data[position], data[parent]
                position = parent
            else:
                break

    def pop(self):
        data = self.data
        top = data[0]
        data[0] = data[-1]
        data.pop()
        position, length = 0, len(data)
        while True:
            left = 2 * position + 1
            right = left + 1
            smallest = position
            if left < length and data[left][0] - data[smallest][0] < 0:
                smallest = left
            if right < length and data[right][0] - data[smallest][0] < 0:
                smallest = right
            if smallest == position:
                return top
            data[smallest], data[position] = data[position], data[smallest]
            position = smallest


def _point_segment_distance(px, py, x, y, x2, y2) -> float:
    """concaveman's sqSegDist for one point, in its order of operations."""
    dx, dy = x2 - x, y2 - y
    if dx != 0 or dy != 0:
        t = ((px - x) * dx + (py - y) * dy) / (dx * dx + dy * dy)
        if t > 1:
            x, y = x2, y2
        elif t > 0:
            x += dx * t
            y += dy * t
    dx, dy = px - x, py - y
    return dx * dx + dy * dy


def _segment_segment_distance(x0, y0, x1, y1, x2, y2, x3, y3) -> float:
    """concaveman's sqSegSegDist (Dan Sunday's segment distance), quirks included: a
    second segment of zero length gives the distance to the first one's start."""
    ux, uy = x1 - x0, y1 - y0
    vx, vy = x3 - x2, y3 - y2
    wx, wy = x0 - x2, y0 - y2
    a = ux * ux + uy * uy
    b = ux * vx + uy * vy
    c = vx * vx + vy * vy
    d = ux * wx + uy * wy
    e = vx * wx + vy * wy
    D = a * c - b * b
    sD = tD = D
    if D == 0:
        sN, sD, tN, tD = 0.0, 1.0, e, c
    else:
        sN = b * e - c * d
        tN = a * e - b * d
        if sN < 0:
            sN, tN, tD = 0.0, e, c
        elif sN > sD:
            sN, tN, tD = sD, e + b, c
    if tN < 0.0:
        tN = 0.0
        if -d < 0.0:
            sN = 0.0
        elif -d > a:
            sN = sD
        else:
            sN, sD = -d, a
    elif tN > tD:
        tN = tD
        if (-d + b) < 0.0:
            sN = 0
        elif -d + b > a:
            sN = sD
        else:
            sN, sD = -d + b, a
    sc = 0 if sN == 0 else sN / sD
    tc = 0 if tN == 0 else tN / tD
    cx = (1 - sc) * x0 + sc * x1
    cy = (1 - sc) * y0 + sc * y1
    cx2 = (1 - tc) * x2 + tc * x3
    cy2 = (1 - tc) * y2 + tc * y3
    dx, dy = cx2 - cx, cy2 - cy
    return dx * dx + dy * dy


def _box_segment_distance(ax, ay, bx, by, box) -> float:
    """concaveman's sqSegBoxDist: 0 when an end of the segment lies in the box, otherwise
    the least distance to the box's four sides."""
    min_x, min_y, max_x, max_y = box
    if (min_x <= ax <= max_x and min_y <= ay <= max_y) or (
        min_x <= bx <= max_x and min_y <= by <= max_y
    ):
        return 0.0
    sides = (
        (min_x, min_y, max_x, min_y),
        (min_x, min_y, min_x, max_y),
        (max_x, min_y, max_x, max_y),
        (min_x, max_y, max_x, max_y),
    )
    distances = []
    for side in sides:
        distance = _segment_segment_distance(ax, ay, bx, by, *side)
        if distance == 0:
            return 0.0
        distances.append(distance)
    return min(distances)


class _Ring:
    """The hull as a ring of nodes: node k is the edge from point `point[k]` to the point of
    node `next[k]`. Every edge of the ring is tested for crossings (concaveman keeps them
    all in a second R-tree, whose search gives the same edges as a box test)."""

    def __init__(self, points: np.ndarray, corners: np.ndarray):
        self.points = points
        self.point = [int(k) for k in corners]
        n = len(corners)
        self.next = [(k + 1) % n for k in range(n)]
        self.prev = [(k - 1) % n for k in range(n)]
        capacity = max(2 * n, 64)
        self.starts = np.zeros((capacity, 2))
        self.ends = np.zeros((capacity, 2))
        self.start_index = np.zeros(capacity, dtype=np.int64)
        self.end_index = np.zeros(capacity, dtype=np.int64)
        for node in range(n):
            self._set_edge(node)

    def __len__(self):
        return len(self.point)

    def _set_edge(self, node: int) -> None:
        start, end = self.point[node], self.point[self.next[node]]
        self.start_index[node], self.end_index[node] = start, end
        self.starts[node], self.ends[node] = self.points[start], self.points[end]

    def insert_after(self, node: int, point: int) -> int:
        new = len(self.point)
        if new == len(self.starts):
            self.starts = np.concatenate([self.starts, np.zeros_like(self.starts)])
            self.ends = np.concatenate([self.ends, np.zeros_like(self.ends)])
            self.start_index = np.concatenate([self.start_index, np.zeros_like(self.start_index)])
            self.end_index = np.concatenate([self.end_index, np.zeros_like(self.end_index)])
        following = self.next[node]
        self.point.append(point)
        self.next.append(following)
        self.prev.append(node)
        self.prev[following] = new
        self.next[node] = new
        self._set_edge(node)
        self._set_edge(new)
        return new

    def crosses(self, first: int, second: int) -> bool:
        """Whether the segment from point `first` to point `second` crosses an edge of the
        ring, by concaveman's test: an edge ending at `first` or starting at `second` is
        not tested, and a touch counts on one side only."""
        count = len(self.point)
        p, q = self.points[first], self.points[second]
        starts, ends = self.starts[:count], self.ends[:count]
        low, high = np.minimum(p, q), np.maximum(p, q)
        near = (
            (np.minimum(starts, ends) <= high).all(axis=1)
            & (np.maximum(starts, ends) >= low).all(axis=1)
            & (self.start_index[:count] != second)
            & (self.end_index[:count] != first)
        )
        candidates = np.flatnonzero(near)
        if len(candidates) == 0:
            return False
        s, e = starts[candidates], ends[candidates]
        p_rows, q_rows = np.broadcast_to(p, s.shape), np.broadcast_to(q, s.shape)
        p_side = orientation_sign(s, e, p_rows) > 0
        q_side = orientation_sign(s, e, q_rows) > 0
        s_side = orientation_sign(p_rows, q_rows, s) > 0
        e_side = orientation_sign(p_rows, q_rows, e) > 0
        return bool(((p_side != q_side) & (s_side != e_side)).any())


ENGINES = ("compiled", "python")


def concave_hull(
    points: np.ndarray,
    concavity: float = CONCAVITY,
    length_threshold: float = LENGTH_THRESHOLD,
    engine: str = "compiled",
) -> np.ndarray:
    """Indices of concaveman's concave hull of 2D points, as a closed ring (the first index
    repeated at the end), in concaveman's order (see the module's docstring).

    Parameters
    ----------
    points : (n, 2) array
    concavity : float
        concaveman's relative concavity (2, its default; larger is closer to convex).
    length_threshold : float
        Edges shorter than this are not dug into (0, its default).
    engine : "compiled" (`dnekit.kernels.concave_hull`) or "python" (the readable
        version here, which the compiled one is tested against); the same indices.

    Examples
    --------
    >>> notched = np.array([[0.0, 0], [4, 0], [4, 2], [3, 2], [1.5, 1.5], [1, 2], [0, 2]])
    >>> concave_hull(notched).tolist()        # the notch at (1.5, 1.5) is dug out
    [1, 0, 6, 5, 4, 3, 2, 1]
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ParameterError(f"concave_hull takes (n, 2) points, got shape {points.shape}")
    if not np.isfinite(points).all():
        raise ParameterError("concave_hull takes finite coordinates")
    check_choice("engine", engine, ENGINES)
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    concavity = max(0.0, float(concavity))
    corners = convex_hull_order(points, engine)
    if engine == "compiled":
        from ..kernels.concave_hull import concave_hull as compiled_hull

        return compiled_hull(
            points[:, 0].copy(), points[:, 1].copy(), corners, concavity, float(length_threshold)
        )
    xs, ys = points[:, 0].tolist(), points[:, 1].tolist()
    tree = _PointTree(xs, ys)
    for corner in corners.tolist():
        tree.remove(corner)
    ring = _Ring(points, corners)
    queue = deque(range(len(ring)))
    squared_concavity = concavity * concavity
    squared_threshold = length_threshold * length_threshold
    while queue:
        node = queue.popleft()
        b, c = ring.point[node], ring.point[ring.next[node]]
        dx, dy = xs[b] - xs[c], ys[b] - ys[c]
        squared_length = dx * dx + dy * dy
        if squared_length < squared_threshold:
            continue
        reach = squared_length / squared_concavity
        candidate = _candidate(ring, tree, node, reach)
        if candidate is None:
            continue
        to_bx, to_by = xs[candidate] - xs[b], ys[candidate] - ys[b]
        to_cx, to_cy = xs[candidate] - xs[c], ys[candidate] - ys[c]
        to_b, to_c = to_bx * to_bx + to_by * to_by, to_cx * to_cx + to_cy * to_cy
        if min(to_b, to_c) <= reach:
            queue.append(node)
            queue.append(ring.insert_after(node, candidate))
            tree.remove(candidate)
    order, node = [], len(corners) - 1
    for _ in range(len(ring)):
        order.append(ring.point[node])
        node = ring.next[node]
    order.append(order[0])
    return np.array(order, dtype=np.int64)


def _candidate(ring: _Ring, tree: _PointTree, node: int, reach: float) -> int | None:
    """The point concaveman's findCandidate gives for the edge of `node`, or None: the
    tree searched nearest first by distance to the edge (b, c), the first point strictly
    nearer to it than to the neighbouring edges (a, b) and (c, d) whose segments to b and
    c cross no edge of the ring."""
    xs, ys = tree.xs, tree.ys
    a = ring.point[ring.prev[node]]
    b, c = ring.point[node], ring.point[ring.next[node]]
    d = ring.point[ring.next[ring.next[node]]]
    ax, ay, bx, by, cx, cy, dx, dy = xs[a], ys[a], xs[b], ys[b], xs[c], ys[c], xs[d], ys[d]
    queue = _Queue()
    current = tree.root
    while current is not None:
        for child in current.children:
            if current.leaf:
                distance = _point_segment_distance(xs[child], ys[child], bx, by, cx, cy)
            else:
                distance = _box_segment_distance(bx, by, cx, cy, child.box)
            if distance > reach:
                continue
            queue.push((distance, child))
        while len(queue) and not isinstance(queue.data[0][1], _TreeNode):
            distance, point = queue.pop()
            px, py = xs[point], ys[point]
            if (
                distance < _point_segment_distance(px, py, ax, ay, bx, by)
                and distance < _point_segment_distance(px, py, cx, cy, dx, dy)
                and not ring.crosses(b, point)
                and not ring.crosses(c, point)
            ):
                return point
        current = queue.pop()[1] if len(queue) else None
    return None
