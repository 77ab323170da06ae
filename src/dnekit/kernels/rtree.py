"""rbush 1.4's R-tree of points, compiled: 16 entries a node, built by its Floyd-Rivest
selection and condensed on each removal as rbush does; its nodes are rows of arrays
(children, count, leaf, box, parent), the tree's shape computed first from the point count."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NODE_SIZE = 16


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
def count_nodes(count):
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
def build_tree(xs, ys, tree):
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
def remove_point(point, tree, xs, ys):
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
