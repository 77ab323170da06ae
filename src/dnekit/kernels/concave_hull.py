"""Compiled concaveman: the same steps as `dnekit.metrics.concave_hull`'s readable version (which
the tests compare it with, and which mapbox's JavaScript was compared with), in arrays.

- the exact orientation sign: the double-precision determinant where its error bound
  decides, otherwise the determinant as an exact sum of products (Dekker's two-product,
  Knuth's two-sum, Shewchuk's expansion growth), whose largest component gives the sign;
- the monotone chain over the points outside the extremes' quadrilateral;
- rbush 1.4's R-tree of 16 entries a node, built by its Floyd-Rivest selection and
  condensed on each removal as rbush does; its nodes are rows of arrays (children,
  count, leaf, box, parent), the tree's shape computed first from the point count;
- tinyqueue's binary heap for the nearest-first search, the ring as linked arrays, and a
  first-in first-out queue of ring edges."""

from __future__ import annotations

import numpy as np
from numba import njit

from .orientation import orientation
from .rtree import NODE_SIZE, build_tree, count_nodes, remove_point


@njit(cache=True, nogil=True, inline="always")
def _point_segment(px, py, x, y, x2, y2):
    dx = x2 - x
    dy = y2 - y
    if dx != 0.0 or dy != 0.0:
        t = ((px - x) * dx + (py - y) * dy) / (dx * dx + dy * dy)
        if t > 1.0:
            x = x2
            y = y2
        elif t > 0.0:
            x += dx * t
            y += dy * t
    dx = px - x
    dy = py - y
    return dx * dx + dy * dy


@njit(cache=True, nogil=True)
def _segment_segment(x0, y0, x1, y1, x2, y2, x3, y3):
    ux = x1 - x0
    uy = y1 - y0
    vx = x3 - x2
    vy = y3 - y2
    wx = x0 - x2
    wy = y0 - y2
    a = ux * ux + uy * uy
    b = ux * vx + uy * vy
    c = vx * vx + vy * vy
    d = ux * wx + uy * wy
    e = vx * wx + vy * wy
    big_d = a * c - b * b
    s_d = big_d
    t_d = big_d
    if big_d == 0.0:
        s_n = 0.0
        s_d = 1.0
        t_n = e
        t_d = c
    else:
        s_n = b * e - c * d
        t_n = a * e - b * d
        if s_n < 0.0:
            s_n = 0.0
            t_n = e
            t_d = c
        elif s_n > s_d:
            s_n = s_d
            t_n = e + b
            t_d = c
    if t_n < 0.0:
        t_n = 0.0
        if -d < 0.0:
            s_n = 0.0
        elif -d > a:
            s_n = s_d
        else:
            s_n = -d
            s_d = a
    elif t_n > t_d:
        t_n = t_d
        if (-d + b) < 0.0:
            s_n = 0.0
        elif -d + b > a:
            s_n = s_d
        else:
            s_n = -d + b
            s_d = a
    sc = 0.0 if s_n == 0.0 else s_n / s_d
    tc = 0.0 if t_n == 0.0 else t_n / t_d
    cx = (1 - sc) * x0 + sc * x1
    cy = (1 - sc) * y0 + sc * y1
    cx2 = (1 - tc) * x2 + tc * x3
    cy2 = (1 - tc) * y2 + tc * y3
    dx = cx2 - cx
    dy = cy2 - cy
    return dx * dx + dy * dy


@njit(cache=True, nogil=True)
def _box_segment(ax, ay, bx, by, box):
    min_x, min_y, max_x, max_y = box[0], box[1], box[2], box[3]
    if (min_x <= ax <= max_x and min_y <= ay <= max_y) or (
        min_x <= bx <= max_x and min_y <= by <= max_y
    ):
        return 0.0
    d1 = _segment_segment(ax, ay, bx, by, min_x, min_y, max_x, min_y)
    if d1 == 0.0:
        return 0.0
    d2 = _segment_segment(ax, ay, bx, by, min_x, min_y, min_x, max_y)
    if d2 == 0.0:
        return 0.0
    d3 = _segment_segment(ax, ay, bx, by, max_x, min_y, max_x, max_y)
    if d3 == 0.0:
        return 0.0
    d4 = _segment_segment(ax, ay, bx, by, min_x, max_y, max_x, max_y)
    if d4 == 0.0:
        return 0.0
    return min(d1, d2, d3, d4)


@njit(cache=True, nogil=True)
def _crosses(first, second, ring_point, ring_next, ring_count, xs, ys):
    """concaveman's noIntersections(first, second) over every edge of the ring, negated."""
    px, py, qx, qy = xs[first], ys[first], xs[second], ys[second]
    low_x, high_x = min(px, qx), max(px, qx)
    low_y, high_y = min(py, qy), max(py, qy)
    for node in range(ring_count):
        start = ring_point[node]
        end = ring_point[ring_next[node]]
        if start == second or end == first:
            continue
        sx, sy, ex, ey = xs[start], ys[start], xs[end], ys[end]
        if min(sx, ex) > high_x or max(sx, ex) < low_x:
            continue
        if min(sy, ey) > high_y or max(sy, ey) < low_y:
            continue
        p_side = orientation(sx, sy, ex, ey, px, py) > 0
        q_side = orientation(sx, sy, ex, ey, qx, qy) > 0
        if p_side == q_side:
            continue
        s_side = orientation(px, py, qx, qy, sx, sy) > 0
        e_side = orientation(px, py, qx, qy, ex, ey) > 0
        if s_side != e_side:
            return True
    return False


@njit(cache=True, nogil=True)
def _heap_push(distances, entries, length, distance, entry):
    distances[length] = distance
    entries[length] = entry
    position = length
    while position > 0:
        up = (position - 1) // 2
        if distances[position] - distances[up] < 0:
            distances[position], distances[up] = distances[up], distances[position]
            entries[position], entries[up] = entries[up], entries[position]
            position = up
        else:
            break
    return length + 1


@njit(cache=True, nogil=True)
def _heap_pop(distances, entries, length):
    length -= 1
    distances[0] = distances[length]
    entries[0] = entries[length]
    position = 0
    while True:
        left = 2 * position + 1
        right = left + 1
        smallest = position
        if left < length and distances[left] - distances[smallest] < 0:
            smallest = left
        if right < length and distances[right] - distances[smallest] < 0:
            smallest = right
        if smallest == position:
            return length
        distances[smallest], distances[position] = distances[position], distances[smallest]
        entries[smallest], entries[position] = entries[position], entries[smallest]
        position = smallest


@njit(cache=True, nogil=True)
def _nearest_candidate(
    a,
    b,
    c,
    d,
    reach,
    root,
    tree,
    xs,
    ys,
    ring_point,
    ring_next,
    ring_count,
    heap_distances,
    heap_entries,
):
    """The point to dig into the ring's edge (b, c), between a -> b and c -> d: the nearest
    to the edge within `reach` (squared) that is nearer to it than to either neighbouring
    edge and whose two new edges cross none of the ring, searched nearest first through the
    tree (a heap of nodes and points); -1 where there is none."""
    children, counts, leaf, boxes = tree[0], tree[1], tree[2], tree[3]
    bx, by, cx, cy = xs[b], ys[b], xs[c], ys[c]
    candidate = -1
    length = 0
    current = root
    while current >= 0:
        for k in range(counts[current]):
            child = children[current, k]
            if leaf[current]:
                distance = _point_segment(xs[child], ys[child], bx, by, cx, cy)
                entry = -1 - child
            else:
                distance = _box_segment(bx, by, cx, cy, boxes[child])
                entry = child
            if distance > reach:
                continue
            length = _heap_push(heap_distances, heap_entries, length, distance, entry)
        while length > 0 and heap_entries[0] < 0:
            distance = heap_distances[0]
            point = -1 - heap_entries[0]
            length = _heap_pop(heap_distances, heap_entries, length)
            px, py = xs[point], ys[point]
            if (
                distance < _point_segment(px, py, xs[a], ys[a], bx, by)
                and distance < _point_segment(px, py, cx, cy, xs[d], ys[d])
                and not _crosses(b, point, ring_point, ring_next, ring_count, xs, ys)
                and not _crosses(c, point, ring_point, ring_next, ring_count, xs, ys)
            ):
                candidate = point
                break
        if candidate >= 0:
            break
        if length > 0:
            current = heap_entries[0]
            length = _heap_pop(heap_distances, heap_entries, length)
        else:
            current = -1
    return candidate


@njit(cache=True, nogil=True)
def _convex_ring(corners, n, tree, xs, ys):
    """The ring of the convex hull's corners as linked arrays (room for every point), each
    corner taken out of the tree, and the queue of its edges (every corner's, in order)."""
    n_corners = len(corners)
    capacity = n + n_corners + 1
    ring_point = np.empty(capacity, dtype=np.int64)
    ring_next = np.empty(capacity, dtype=np.int64)
    ring_prev = np.empty(capacity, dtype=np.int64)
    queue = np.empty(n_corners + 2 * n + 2, dtype=np.int64)
    for k in range(n_corners):
        remove_point(corners[k], tree, xs, ys)
        ring_point[k] = corners[k]
        ring_next[k] = (k + 1) % n_corners
        ring_prev[k] = (k - 1) % n_corners
        queue[k] = k
    return ring_point, ring_next, ring_prev, queue


@njit(cache=True, nogil=True)
def concave_hull(xs, ys, corners, concavity, length_threshold):
    """concaveman's concave hull from its convex hull `corners`: the ring's point indices,
    closed (see `dnekit.metrics.concave_hull.concave_hull`). Entries of the search heap are tree
    nodes (>= 0) or points (-1 - index)."""
    n = len(xs)
    n_nodes = count_nodes(n)
    children = np.empty((n_nodes, NODE_SIZE), dtype=np.int64)
    counts = np.zeros(n_nodes, dtype=np.int64)
    leaf = np.zeros(n_nodes, dtype=np.bool_)
    boxes = np.empty((n_nodes, 4))
    parent = np.full(n_nodes, -1, dtype=np.int64)
    point_leaf = np.empty(n, dtype=np.int64)
    tree = (children, counts, leaf, boxes, parent, point_leaf)
    root = build_tree(xs, ys, tree)
    n_corners = len(corners)
    ring_point, ring_next, ring_prev, queue = _convex_ring(corners, n, tree, xs, ys)
    ring_count = n_corners
    head = 0
    tail = n_corners
    heap_distances = np.empty(n_nodes + n + 1)
    heap_entries = np.empty(n_nodes + n + 1, dtype=np.int64)
    squared_concavity = concavity * concavity
    squared_threshold = length_threshold * length_threshold
    while head < tail:
        node = queue[head]
        head += 1
        b = ring_point[node]
        c = ring_point[ring_next[node]]
        a = ring_point[ring_prev[node]]
        d = ring_point[ring_next[ring_next[node]]]
        gap_x = xs[b] - xs[c]
        gap_y = ys[b] - ys[c]
        squared_length = gap_x * gap_x + gap_y * gap_y
        if squared_length < squared_threshold:
            continue
        reach = squared_length / squared_concavity
        candidate = _nearest_candidate(
            a,
            b,
            c,
            d,
            reach,
            root,
            tree,
            xs,
            ys,
            ring_point,
            ring_next,
            ring_count,
            heap_distances,
            heap_entries,
        )
        if candidate < 0:
            continue
        to_bx, to_by = xs[candidate] - xs[b], ys[candidate] - ys[b]
        to_cx, to_cy = xs[candidate] - xs[c], ys[candidate] - ys[c]
        to_b = to_bx * to_bx + to_by * to_by
        to_c = to_cx * to_cx + to_cy * to_cy
        if min(to_b, to_c) <= reach:
            new = ring_count
            ring_count += 1
            following = ring_next[node]
            ring_point[new] = candidate
            ring_next[new] = following
            ring_prev[new] = node
            ring_prev[following] = new
            ring_next[node] = new
            queue[tail] = node
            queue[tail + 1] = new
            tail += 2
            remove_point(candidate, tree, xs, ys)
    result = np.empty(ring_count + 1, dtype=np.int64)
    node = n_corners - 1
    for k in range(ring_count):
        result[k] = ring_point[node]
        node = ring_next[node]
    result[ring_count] = result[0]
    return result
