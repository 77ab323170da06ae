"""Compiled concaveman: the same steps as `dnekit.concave_hull`'s readable version (which
the tests compare it with, and which mapbox's JavaScript was compared with), in arrays.

- the exact orientation sign: the double-precision determinant where its error bound
  decides, otherwise the determinant as an exact sum of products (Dekker's two-product,
  Knuth's two-sum, Shewchuk's expansion growth), whose largest component gives the sign;
- the monotone chain over the points outside the extremes' quadrilateral;
- rbush 1.4's R-tree of 16 entries a node, built by its Floyd-Rivest selection and
  condensed on each removal as rbush does; its nodes are rows of arrays (children,
  count, leaf, box, parent), the tree's shape computed first from the point count;
- tinyqueue's binary heap for the nearest-first search, the ring as linked arrays, and a
  first-in first-out queue of ring edges.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NODE_SIZE = 16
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
def _orientation(ax, ay, bx, by, cx, cy):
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
            _orientation(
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
            _orientation(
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


# ---- rbush 1.4's tree ---------------------------------------------------------------


@njit(cache=True, nogil=True)
def _shape(count, height):
    """How rbush's bulk load splits `count` items at a node of `height` (0: the root, whose
    height and fan-out it computes): (leaf?, height, items per child, items per column)."""
    size = NODE_SIZE
    if count <= size:
        return True, height, 0, 0
    if height == 0:
        height = int(math.ceil(math.log(count) / math.log(size)))
        size = int(math.ceil(count / size ** (height - 1)))
    per_child = int(math.ceil(count / size))
    return False, height, per_child, per_child * int(math.ceil(math.sqrt(size)))


@njit(cache=True, nogil=True)
def _count_nodes(count):
    """The number of nodes rbush's bulk load makes for `count` items (its shape depends on
    the counts only). Written without recursion, as every kernel here: numba's cache of a
    recursive function crashes when it is loaded again."""
    counts = [count]
    heights = [0]
    total = 0
    while counts:
        count = counts.pop()
        height = heights.pop()
        total += 1
        leaf, height, per_child, per_column = _shape(count, height)
        if leaf:
            continue
        for column in range(0, count, per_column):
            column_end = min(column + per_column, count)
            for start in range(column, column_end, per_child):
                counts.append(min(start + per_child, column_end) - start)
                heights.append(height - 1)
    return total


@njit(cache=True, nogil=True)
def _partition(items, left, right, k, key):
    """One step of Floyd and Rivest's selection as rbush (quickselect) writes it: around
    the value at k; returns the new (left, right)."""
    pivot = key[items[k]]
    i = left
    j = right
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
    return left, right


@njit(cache=True, nogil=True)
def _select(items, left, right, k, key):
    """rbush's select: the k-th smallest by `key` at k, smaller before, larger after. Its
    recursion (a select of a sample around k before each partition of a range of over 600)
    is a stack of ranges here: a range is partitioned once the sample of its current
    bounds has been selected."""
    lefts = [left]
    rights = [right]
    sampled = [False]
    while lefts:
        left, right = lefts[-1], rights[-1]
        if right <= left:
            lefts.pop()
            rights.pop()
            sampled.pop()
            continue
        if right - left > 600 and not sampled[-1]:
            sampled[-1] = True
            n = right - left + 1
            i = k - left + 1
            z = math.log(n)
            s = 0.5 * math.exp(2 * z / 3)
            sign = -1.0 if i - n / 2 < 0 else 1.0
            sd = 0.5 * math.sqrt(z * s * (n - s) / n) * sign
            lefts.append(max(left, int(math.floor(k - i * s / n + sd))))
            rights.append(min(right, int(math.floor(k + (n - i) * s / n + sd))))
            sampled.append(False)
            continue
        left, right = _partition(items, left, right, k, key)
        lefts[-1], rights[-1] = left, right
        sampled[-1] = False


@njit(cache=True, nogil=True)
def _multi_select(items, left, right, group, key):
    stack = np.empty(2 * (right - left + 2) + 4, dtype=np.int64)
    stack[0] = left
    stack[1] = right
    top = 2
    while top > 0:
        right = stack[top - 1]
        left = stack[top - 2]
        top -= 2
        if right - left <= group:
            continue
        middle = left + int(math.ceil((right - left) / group / 2)) * group
        _select(items, left, right, middle, key)
        stack[top] = left
        stack[top + 1] = middle
        stack[top + 2] = middle
        stack[top + 3] = right
        top += 4


@njit(cache=True, nogil=True)
def _fit(node, children, counts, leaf, boxes, xs, ys):
    min_x = min_y = np.inf
    max_x = max_y = -np.inf
    for k in range(counts[node]):
        child = children[node, k]
        if leaf[node]:
            low_x = high_x = xs[child]
            low_y = high_y = ys[child]
        else:
            low_x, low_y, high_x, high_y = boxes[child]
        min_x = min(min_x, low_x)
        min_y = min(min_y, low_y)
        max_x = max(max_x, high_x)
        max_y = max(max_y, high_y)
    boxes[node, 0] = min_x
    boxes[node, 1] = min_y
    boxes[node, 2] = max_x
    boxes[node, 3] = max_y


@njit(cache=True, nogil=True)
def _build(xs, ys, tree):
    """rbush's bulk load (OMT) of every point: each node's items in groups by x, each group
    by y, in order; the nodes are made from a stack instead of recursively (sibling ranges
    are disjoint, so the order of making them changes nothing). Returns the root."""
    children, counts, leaf, boxes, parent, point_leaf = tree
    items = np.arange(len(xs))
    starts = [0]
    ends = [len(xs) - 1]
    heights = [0]
    nodes = [0]
    made = 1
    order = []
    while starts:
        left, right, node = starts.pop(), ends.pop(), nodes.pop()
        is_leaf, height, per_child, per_column = _shape(right - left + 1, heights.pop())
        order.append(node)
        leaf[node] = is_leaf
        if is_leaf:
            counts[node] = right - left + 1
            for k in range(right - left + 1):
                children[node, k] = items[left + k]
                point_leaf[items[left + k]] = node
            continue
        _multi_select(items, left, right, per_column, xs)
        for column in range(left, right + 1, per_column):
            column_end = min(column + per_column - 1, right)
            _multi_select(items, column, column_end, per_child, ys)
            for start in range(column, column_end + 1, per_child):
                child = made
                made += 1
                parent[child] = node
                children[node, counts[node]] = child
                counts[node] += 1
                starts.append(start)
                ends.append(min(start + per_child - 1, column_end))
                heights.append(height - 1)
                nodes.append(child)
    # Boxes from the leaves up: every node comes after its parent in `order`.
    for position in range(len(order) - 1, -1, -1):
        _fit(order[position], children, counts, leaf, boxes, xs, ys)
    return 0


@njit(cache=True, nogil=True)
def _remove(point, tree, xs, ys):
    """rbush's remove: the point out of its leaf (order kept), empty nodes out of their
    parents, every box on the way up refitted; returns the root's new state (-1: empty)."""
    children, counts, leaf, boxes, parent, point_leaf = tree
    node = point_leaf[point]
    if node < 0:
        return  # already out (a point twice among the corners), as rbush finds nothing
    point_leaf[point] = -1
    position = 0
    while children[node, position] != point:
        position += 1
    for k in range(position, counts[node] - 1):
        children[node, k] = children[node, k + 1]
    counts[node] -= 1
    while node >= 0:
        up = parent[node]
        if counts[node] > 0:
            _fit(node, children, counts, leaf, boxes, xs, ys)
        elif up >= 0:
            position = 0
            while children[up, position] != node:
                position += 1
            for k in range(position, counts[up] - 1):
                children[up, k] = children[up, k + 1]
            counts[up] -= 1
        else:
            # rbush clears the tree: an empty leaf as root.
            leaf[node] = True
            _fit(node, children, counts, leaf, boxes, xs, ys)
        node = up


# ---- distances, in concaveman's order of operations ---------------------------------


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


# ---- the ring and the search ---------------------------------------------------------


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
        p_side = _orientation(sx, sy, ex, ey, px, py) > 0
        q_side = _orientation(sx, sy, ex, ey, qx, qy) > 0
        if p_side == q_side:
            continue
        s_side = _orientation(px, py, qx, qy, sx, sy) > 0
        e_side = _orientation(px, py, qx, qy, ex, ey) > 0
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
def concave_hull(xs, ys, corners, concavity, length_threshold):
    """concaveman's concave hull from its convex hull `corners`: the ring's point indices,
    closed (see `dnekit.concave_hull.concave_hull`). Entries of the search heap are tree
    nodes (>= 0) or points (-1 - index)."""
    n = len(xs)
    n_nodes = _count_nodes(n)
    children = np.empty((n_nodes, NODE_SIZE), dtype=np.int64)
    counts = np.zeros(n_nodes, dtype=np.int64)
    leaf = np.zeros(n_nodes, dtype=np.bool_)
    boxes = np.empty((n_nodes, 4))
    parent = np.full(n_nodes, -1, dtype=np.int64)
    point_leaf = np.empty(n, dtype=np.int64)
    tree = (children, counts, leaf, boxes, parent, point_leaf)
    root = _build(xs, ys, tree)
    n_corners = len(corners)
    capacity = n + n_corners + 1
    ring_point = np.empty(capacity, dtype=np.int64)
    ring_next = np.empty(capacity, dtype=np.int64)
    ring_prev = np.empty(capacity, dtype=np.int64)
    for k in range(n_corners):
        _remove(corners[k], tree, xs, ys)
        ring_point[k] = corners[k]
        ring_next[k] = (k + 1) % n_corners
        ring_prev[k] = (k - 1) % n_corners
    ring_count = n_corners
    queue = np.empty(n_corners + 2 * n + 2, dtype=np.int64)
    head = 0
    tail = 0
    for k in range(n_corners):
        queue[tail] = k
        tail += 1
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
        if candidate < 0:
            continue
        to_bx, to_by = xs[candidate] - bx, ys[candidate] - by
        to_cx, to_cy = xs[candidate] - cx, ys[candidate] - cy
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
            _remove(candidate, tree, xs, ys)
    result = np.empty(ring_count + 1, dtype=np.int64)
    node = n_corners - 1
    for k in range(ring_count):
        result[k] = ring_point[node]
        node = ring_next[node]
    result[ring_count] = result[0]
    return result
