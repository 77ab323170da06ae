"""The Euclidean kernel: blocks of sources visiting the blocks of candidates that can come
within reach, nearest first."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .dijkstra import _pair_buffers
from .vector import _add_moments


@njit(cache=True, nogil=True)
def _euclidean_blocks(
    first,
    last,
    vertices,
    block_starts,
    block_centres,
    block_radii,
    coefficients,
    radii,
    log_threshold,
    sums,
):
    """The moments of the sources of blocks first .. last - 1 (see `euclidean_sums`)."""
    n = len(vertices)
    n_bandwidths = len(coefficients)
    n_blocks = len(block_starts) - 1
    largest = radii.max()
    cx = np.empty(n)
    cy = np.empty(n)
    cz = np.empty(n)
    squared, px, py, pz, weights = _pair_buffers(n)
    gap = np.empty(n_blocks)
    counts = np.empty(n_bandwidths, dtype=np.int64)
    for own in range(first, last):
        # The nearest two vertices of this block and of block b can be; the candidates
        # are gathered block by block, nearest first, so that each bandwidth's are a prefix.
        for b in range(n_blocks):
            dx = block_centres[b, 0] - block_centres[own, 0]
            dy = block_centres[b, 1] - block_centres[own, 1]
            dz = block_centres[b, 2] - block_centres[own, 2]
            gap[b] = math.sqrt(dx * dx + dy * dy + dz * dz) - block_radii[b] - block_radii[own]
        count = 0
        own_offset = 0
        counts[:] = 0
        for b in np.argsort(gap):
            if gap[b] > largest:
                break
            if b == own:
                own_offset = count
            for j in range(block_starts[b], block_starts[b + 1]):
                cx[count] = vertices[j, 0]
                cy[count] = vertices[j, 1]
                cz[count] = vertices[j, 2]
                count += 1
            for k in range(n_bandwidths):
                if gap[b] <= radii[k]:
                    counts[k] = count
        for source in range(block_starts[own], block_starts[own + 1]):
            x0 = vertices[source, 0]
            y0 = vertices[source, 1]
            z0 = vertices[source, 2]
            for t in range(count):
                px[t] = cx[t] - x0
                py[t] = cy[t] - y0
                pz[t] = cz[t] - z0
                squared[t] = px[t] * px[t] + py[t] * py[t] + pz[t] * pz[t]
            # The source's own entry: an infinite distance gives it weight 0.
            squared[own_offset + source - block_starts[own]] = np.inf
            _add_moments(
                source, squared, px, py, pz, counts, coefficients, log_threshold, weights, sums
            )
