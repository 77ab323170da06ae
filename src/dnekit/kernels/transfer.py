"""The compiled inner loops of the turn search of `dnekit.prep.correspondence.best_turn`: the
target's surface read bilinearly from its grid, and the sums of the Procrustes misfit.

Each is the same arithmetic in the same order as the NumPy code it replaces (tested bit for
bit against it, `tests/test_correspondence.py`): NumPy sums along a strided axis one element
after another, and a whole contiguous array pairwise (`_pairwise_sum`, its algorithm).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# NumPy's pairwise summation: blocks of at most this many elements summed eight partial
# sums at a time, longer runs split in two (numpy/_core/src/umath/loops_utils.h.src).
_PAIRWISE_BLOCK = 128


@njit(cache=True, nogil=True)
def grid_points(grid, points, out):
    """out[t] = the grid (cells + 1, cells + 1, 3) read bilinearly at the disk point
    points[t] (clipped to the square [-1, 1]^2), as `CrownMap.grid_points` reads it."""
    cells = grid.shape[0] - 1
    half = cells / 2
    for t in range(len(points)):
        pu = (min(max(points[t, 0], -1.0), 1.0) + 1.0) * half
        pv = (min(max(points[t, 1], -1.0), 1.0) + 1.0) * half
        i = min(np.int64(pu), cells - 1)
        j = min(np.int64(pv), cells - 1)
        fu = pu - i
        fv = pv - j
        for d in range(3):
            lower = grid[i, j, d] * (1 - fv) + grid[i, j + 1, d] * fv
            upper = grid[i + 1, j, d] * (1 - fv) + grid[i + 1, j + 1, d] * fv
            out[t, d] = lower * (1 - fu) + upper * fu


@njit(cache=True, nogil=True)
def _block_sum(values, start, n):
    """sum(values[start:start + n]) for n <= _PAIRWISE_BLOCK, as NumPy sums a block: in
    turn below 8 elements, else eight partial sums added in a fixed tree, then the rest."""
    if n < 8:
        total = 0.0
        for k in range(n):
            total += values[start + k]
        return total
    r = values[start : start + 8].copy()
    full = n - n % 8
    for k in range(8, full, 8):
        for lane in range(8):
            r[lane] += values[start + k + lane]
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for k in range(full, n):
        total += values[start + k]
    return total


@njit(cache=True, nogil=True)
def _pairwise_sum(values, start, n):
    """sum(values[start:start + n]) in NumPy's pairwise order: a run longer than a block is
    split at half its length (rounded down to a multiple of 8) and its halves' sums added.
    Walked with a stack of its own, since numba's cache cannot reload a recursive function."""
    if n <= _PAIRWISE_BLOCK:
        return _block_sum(values, start, n)
    starts = np.empty(192, dtype=np.int64)
    counts = np.empty(192, dtype=np.int64)
    split = np.zeros(192, dtype=np.bool_)
    sums = np.empty(192)
    top = 0
    n_sums = 0
    starts[0], counts[0] = start, n
    while top >= 0:
        s, m, done = starts[top], counts[top], split[top]
        top -= 1
        if m <= _PAIRWISE_BLOCK:
            sums[n_sums] = _block_sum(values, s, m)
            n_sums += 1
        elif done:
            n_sums -= 1
            sums[n_sums - 1] = sums[n_sums - 1] + sums[n_sums]
        else:
            first = m // 2
            first -= first % 8
            # Popped in reverse: the left half is summed first, the two then added.
            for entry_start, entry_count, entry_split in (
                (s, m, True),
                (s + first, m - first, False),
                (s, first, False),
            ):
                top += 1
                starts[top], counts[top], split[top] = entry_start, entry_count, entry_split
    return sums[0]


@njit(cache=True, nogil=True)
def misfit_sums(x, targets, grams, spreads, scratch):
    """For each target point set (turns, points, 3), centred by its mean: the Gram matrix
    (x^T y)^T (x^T y) of the centred source x and the centred target y, and sum(y * y);
    `scratch` holds 3 * points doubles. As `correspondence._misfits` computes them."""
    n = x.shape[0]
    for k in range(len(targets)):
        target = targets[k]
        mean = np.zeros(3)
        for d in range(3):
            total = target[0, d]
            for r in range(1, n):
                total += target[r, d]
            mean[d] = total / n
        for r in range(n):
            for d in range(3):
                y = target[r, d] - mean[d]
                scratch[3 * r + d] = y
        cross = np.zeros((3, 3))
        for a in range(3):
            for b in range(3):
                total = x[0, a] * scratch[b]
                for r in range(1, n):
                    total += x[r, a] * scratch[3 * r + b]
                cross[a, b] = total
        for a in range(3):
            for b in range(3):
                total = cross[0, a] * cross[0, b]
                for r in range(1, 3):
                    total += cross[r, a] * cross[r, b]
                grams[k, a, b] = total
        for t in range(3 * n):
            scratch[t] = scratch[t] * scratch[t]
        spreads[k] = _pairwise_sum(scratch, 0, 3 * n)
