"""Compiled kernels of ariaDNE's pair work: the weighted moments of every vertex.

For each vertex i (a "source") and each bandwidth eps_k, the kernels return

    sum_j w_ijk * [1, p, p_a p_b for the six (a, b)],   p = x_j - x_i,
    w_ijk = exp(-d_ij^2 / eps_k^2), kept only where w_ijk > threshold,

over every vertex j other than i, with d geodesic (shortest path along mesh edges) or
Euclidean, as an (n_bandwidths, n, 10) array. They compute what the NumPy engine of
`dnekit.ariadne` computes (the reference the tests compare them with), source by source
and without n-wide rows:

- geodesic: a Dijkstra from the source that stops at the largest bandwidth's truncation
  radius and settles vertices in increasing distance, so that each bandwidth's pairs are a
  prefix of the settled list;
- Euclidean: vertices come in a spatially coherent order, cut into small blocks with a
  bounding sphere each; a block of sources visits only the blocks that can come within
  reach, nearest first, so that each bandwidth's candidates are a prefix again.

Offsets p are taken directly from the source (no shift of origin, so no cancellation).
Each source's sums are computed by one thread in a fixed order and written to its own row:
the result does not depend on the number of threads at all. The kernels release the GIL;
`geodesic_sums` and `euclidean_sums` hand batches of sources to Python threads.

Why a hand-written exp: numba compiles math.exp to a call of the C library's exp, one
element at a time (about 7 ns here), because the Intel SVML that would vectorize it is not
in the PyPI build of llvmlite. The weights are most of the arithmetic, so `_exp` below,
a textbook exp (Cody-Waite reduction by ln 2, degree-13 Taylor polynomial, 2^k built from
its bits), is written without calls or branches so that the compiler vectorizes the weight
loop (about 1.2 ns a weight; within 1 ulp of NumPy's exp on the range used).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

_LOG2E = 1.4426950408889634
# ln 2 split so that k * _LN2_HI is exact for |k| < 2^11 (fdlibm's constants).
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
# Weights below exp(-708), 300 orders of magnitude under the rounding of a sum of weights
# (which is at least 1), count as 0: so 2^k stays a normal number.
_EXP_FLOOR = -708.0
_TAYLOR = tuple(1.0 / math.factorial(k) for k in range(14))
# Sources (geodesic) and blocks of sources (Euclidean) per batch of work: a few tens of
# milliseconds on a 10,000-vertex tooth.
GEODESIC_BATCH = 64
EUCLIDEAN_BATCH = 4


@intrinsic
def _power_of_two(typing_context, exponent):
    """2.0 ** exponent for an int64 exponent from -1022 to 1023, built from its bits."""

    def codegen(context, builder, signature, arguments):
        biased = builder.add(arguments[0], ir.Constant(ir.IntType(64), 1023))
        bits = builder.shl(biased, ir.Constant(ir.IntType(64), 52))
        return builder.bitcast(bits, ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(inline="always")
def _exp(x):
    """exp(x) for _EXP_FLOOR <= x <= 0, branch-free (vectorizable)."""
    k = np.floor(x * _LOG2E + 0.5)
    r = (x - k * _LN2_HI) - k * _LN2_LO
    p = _TAYLOR[13]
    p = p * r + _TAYLOR[12]
    p = p * r + _TAYLOR[11]
    p = p * r + _TAYLOR[10]
    p = p * r + _TAYLOR[9]
    p = p * r + _TAYLOR[8]
    p = p * r + _TAYLOR[7]
    p = p * r + _TAYLOR[6]
    p = p * r + _TAYLOR[5]
    p = p * r + _TAYLOR[4]
    p = p * r + _TAYLOR[3]
    p = p * r + _TAYLOR[2]
    p = p * r + 1.0
    p = p * r + 1.0
    return p * _power_of_two(np.int64(k))


# "contract" lets the compiler fuse multiply-adds (each then rounds once: more exact).
@njit(cache=True, nogil=True, fastmath={"contract"})
def _weights(squared, count, coefficient, log_threshold, out):
    """out[t] = exp(-squared[t] * coefficient) where that exceeds the threshold, else 0."""
    floor = max(log_threshold, _EXP_FLOOR)
    for t in range(count):
        exponent = -squared[t] * coefficient
        kept = exponent > floor
        out[t] = _exp(exponent if kept else floor) if kept else 0.0


# Reassociation lets the compiler keep several partial sums per moment (vectorized).
@njit(cache=True, nogil=True, fastmath={"reassoc", "contract", "nsz"})
def _moments(weights, px, py, pz, count, out):
    """out[0:10] = sum over t < count of weights[t] * [1, p, p_a p_b], p = (px, py, pz)[t]."""
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = s9 = 0.0
    for t in range(count):
        w = weights[t]
        x = px[t]
        y = py[t]
        z = pz[t]
        wx = w * x
        wy = w * y
        wz = w * z
        s0 += w
        s1 += wx
        s2 += wy
        s3 += wz
        s4 += wx * x
        s5 += wx * y
        s6 += wx * z
        s7 += wy * y
        s8 += wy * z
        s9 += wz * z
    out[0] = s0
    out[1] = s1
    out[2] = s2
    out[3] = s3
    out[4] = s4
    out[5] = s5
    out[6] = s6
    out[7] = s7
    out[8] = s8
    out[9] = s9


@njit(cache=True, nogil=True)
def _add_moments(source, squared, px, py, pz, counts, coefficients, log_threshold, weights,
                 sums):
    """sums[k, source] = bandwidth k's moments over the first counts[k] candidates."""
    for k in range(len(coefficients)):
        _weights(squared, counts[k], coefficients[k], log_threshold, weights)
        _moments(weights, px, py, pz, counts[k], sums[k, source])


@njit(cache=True, nogil=True)
def _ball_by_heap(source, indptr, indices, lengths, radius, distance, heap_key, heap_vertex,
                  settled, settled_distance):
    """Dijkstra from `source` within `radius` with a binary heap; returns how many it settled.

    settled[:count] are those vertices in increasing distance, settled_distance their
    distances. `distance` must be inf everywhere on entry and is left so. The heap is lazy:
    a vertex may sit in it several times, only the entry matching its distance counts.
    """
    distance[source] = 0.0
    heap_key[0] = 0.0
    heap_vertex[0] = source
    size = 1
    count = 0
    while size > 0:
        key = heap_key[0]
        vertex = heap_vertex[0]
        # Pop: move the last entry to the root and sift it down.
        size -= 1
        if size > 0:
            last_key = heap_key[size]
            last_vertex = heap_vertex[size]
            hole = 0
            while True:
                child = 2 * hole + 1
                if child >= size:
                    break
                if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                    child += 1
                if heap_key[child] >= last_key:
                    break
                heap_key[hole] = heap_key[child]
                heap_vertex[hole] = heap_vertex[child]
                hole = child
            heap_key[hole] = last_key
            heap_vertex[hole] = last_vertex
        if key != distance[vertex]:
            continue  # stale: the vertex was reached by a shorter path, or is settled
        settled[count] = vertex
        settled_distance[count] = key
        count += 1
        # Settled: later entries of this vertex and relaxations towards it fail.
        distance[vertex] = -1.0
        for e in range(indptr[vertex], indptr[vertex + 1]):
            neighbour = indices[e]
            candidate = key + lengths[e]
            if candidate < distance[neighbour] and candidate <= radius:
                distance[neighbour] = candidate
                hole = size
                size += 1
                while hole > 0:
                    parent = (hole - 1) >> 1
                    if heap_key[parent] <= candidate:
                        break
                    heap_key[hole] = heap_key[parent]
                    heap_vertex[hole] = heap_vertex[parent]
                    hole = parent
                heap_key[hole] = candidate
                heap_vertex[hole] = neighbour
    for t in range(count):
        distance[settled[t]] = np.inf
    return count


@njit(cache=True, nogil=True)
def _ball_by_buckets(source, indptr, indices, lengths, radius, width, distance, head,
                     entry_next, entry_vertex, entry_key, better_vertex, better_key, settled,
                     settled_distance, bucket_end):
    """Dijkstra from `source` within `radius` with a bucket queue; returns how many it settled.

    Bucket b holds the tentative distances in [b * width, (b + 1) * width). With `width`
    below the shortest edge, no vertex of a bucket can shorten the path to another of the
    same bucket, so a bucket's vertices are all final when it is reached and can be taken
    in any order: the distances are Dijkstra's, with no heap to keep. settled[:count] come
    bucket by bucket; bucket_end[b] is how many were settled up to bucket b. Buckets are
    linked lists of entries, lazy as in `_ball_by_heap`. `distance` must be inf and `head`
    -1 everywhere on entry; both are left so. better_vertex and better_key are scratch
    space as long as the largest vertex degree.
    """
    inverse_width = 1.0 / width
    distance[source] = 0.0
    entry_vertex[0] = source
    entry_key[0] = 0.0
    entry_next[0] = -1
    head[0] = 0
    n_entries = 1
    pending = 1
    count = 0
    bucket = 0
    while pending > 0:
        entry = head[bucket]
        while entry != -1:
            head[bucket] = entry_next[entry]
            pending -= 1
            vertex = entry_vertex[entry]
            key = entry_key[entry]
            if key == distance[vertex]:
                settled[count] = vertex
                settled_distance[count] = key
                count += 1
                distance[vertex] = -1.0
                # First the neighbours it brings nearer, without a branch (whether it
                # does is hard to predict), then their entries.
                n_better = 0
                for e in range(indptr[vertex], indptr[vertex + 1]):
                    neighbour = indices[e]
                    candidate = key + lengths[e]
                    better_vertex[n_better] = neighbour
                    better_key[n_better] = candidate
                    n_better += (candidate < distance[neighbour]) & (candidate <= radius)
                for b in range(n_better):
                    neighbour = better_vertex[b]
                    candidate = better_key[b]
                    distance[neighbour] = candidate
                    target = int(candidate * inverse_width)
                    entry_vertex[n_entries] = neighbour
                    entry_key[n_entries] = candidate
                    entry_next[n_entries] = head[target]
                    head[target] = n_entries
                    n_entries += 1
                pending += n_better
            entry = head[bucket]
        bucket_end[bucket] = count
        bucket += 1
    bucket_end[bucket:] = count
    for t in range(count):
        distance[settled[t]] = np.inf
    return count


@njit(cache=True, nogil=True)
def dijkstra_scratch(n, indptr, indices, n_buckets):
    """The work arrays of `_ball_by_buckets` (and, first five of them, `_ball_by_heap`) for
    a graph of n vertices: distance, entry key / vertex / next (or heap key / vertex),
    bucket heads, bucket ends, the two better-neighbour buffers, settled vertices and their
    distances. A vertex's entries come from its relaxations, so there are at most as many as
    directed edges, plus the source's."""
    # Vertex numbers are unsigned: numba then skips its test for a negative (wrapped-around)
    # index at every array access, about a fifth of the Dijkstra's time (signdne_high,
    # roofline_ariadne.py: 42 ns against 52 ns a settled vertex). Entry links keep -1 as
    # their end, so stay signed.
    largest_degree = np.max(indptr[1:] - indptr[:-1]) if n > 0 else 0
    return (np.full(n, np.inf), np.empty(len(indices) + 1),
            np.empty(len(indices) + 1, dtype=np.uint32),
            np.empty(len(indices) + 1, dtype=np.int32),
            np.full(n_buckets, -1, dtype=np.int32), np.empty(n_buckets, dtype=np.int32),
            np.empty(largest_degree, dtype=np.uint32), np.empty(largest_degree),
            np.empty(n, dtype=np.uint32), np.empty(n))


@njit(cache=True, nogil=True)
def _pair_buffers(n):
    """Squared distances, offsets (x, y, z) and weights of up to n candidates: rows of one
    block, each contiguous."""
    buffers = np.empty((5, n))
    return buffers[0], buffers[1], buffers[2], buffers[3], buffers[4]


@njit(cache=True, nogil=True)
def _geodesic_sources(first, last, vertices, indptr, indices, lengths, coefficients, radii,
                      log_threshold, bucket_width, sums):
    """The moments of sources first .. last - 1 (see `geodesic_sums`)."""
    n = len(vertices)
    n_bandwidths = len(coefficients)
    largest = radii.max()
    n_buckets = int(largest / bucket_width) + 2 if bucket_width > 0 else 1
    (distance, entry_key, entry_vertex, entry_next, head, bucket_end, better_vertex,
     better_key, settled, settled_distance) = dijkstra_scratch(n, indptr, indices, n_buckets)
    squared, px, py, pz, weights = _pair_buffers(n)
    counts = np.empty(n_bandwidths, dtype=np.int64)
    for source in range(first, last):
        if bucket_width > 0:
            count = _ball_by_buckets(source, indptr, indices, lengths, largest, bucket_width,
                                     distance, head, entry_next, entry_vertex, entry_key,
                                     better_vertex, better_key, settled, settled_distance,
                                     bucket_end)
            # Bandwidth k's pairs all lie in the buckets up to the one of its radius.
            for k in range(n_bandwidths):
                counts[k] = bucket_end[min(int(radii[k] / bucket_width), n_buckets - 1)] - 1
        else:
            count = _ball_by_heap(source, indptr, indices, lengths, largest, distance,
                                  entry_key, entry_vertex, settled, settled_distance)
            for k in range(n_bandwidths):
                counts[k] = np.searchsorted(settled_distance[1:count], radii[k], side="right")
        # The source itself is settled first (distance 0); its pairs come after it.
        x0 = vertices[source, 0]
        y0 = vertices[source, 1]
        z0 = vertices[source, 2]
        for t in range(count - 1):
            j = settled[t + 1]
            squared[t] = settled_distance[t + 1] * settled_distance[t + 1]
            px[t] = vertices[j, 0] - x0
            py[t] = vertices[j, 1] - y0
            pz[t] = vertices[j, 2] - z0
        _add_moments(source, squared, px, py, pz, counts, coefficients, log_threshold,
                     weights, sums)


@njit(cache=True, nogil=True)
def _euclidean_blocks(first, last, vertices, block_starts, block_centres, block_radii,
                      coefficients, radii, log_threshold, sums):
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
            _add_moments(source, squared, px, py, pz, counts, coefficients, log_threshold,
                         weights, sums)


def _in_batches(function, n_tasks, batch, arguments, workers, shape):
    """Run function(first, last, *arguments, sums) over tasks 0 .. n_tasks - 1 in batches,
    on `workers` threads, and return sums (zeroed first).

    Batches keep an interrupt prompt: a running kernel cannot be stopped, so on Ctrl-C or
    SIGTERM the batches not started are cancelled and the running ones (a fraction of a
    second each) are waited for.
    """
    sums = np.zeros(shape)
    batches = [(first, min(first + batch, n_tasks)) for first in range(0, n_tasks, batch)]
    threads = max(1, min(workers, len(batches)))
    if threads == 1:
        for first, last in batches:
            function(first, last, *arguments, sums)
        return sums
    with ThreadPoolExecutor(threads) as pool:
        # Each batch writes its own rows of sums; .result() re-raises a batch's error.
        futures = [pool.submit(function, first, last, *arguments, sums)
                   for first, last in batches]
        try:
            for future in futures:
                future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return sums


def geodesic_sums(vertices, indptr, indices, lengths, coefficients, radii, log_threshold,
                  bucket_width, workers=1):
    """Weighted moments over geodesic neighbours, as an (n_bandwidths, n, 10) array.

    Parameters
    ----------
    vertices : (n, 3) float64, C-contiguous
    indptr, indices, lengths : the edge graph in CSR form (uint32, uint32, float64)
    coefficients : (n_bandwidths,) 1 / eps_k^2
    radii : (n_bandwidths,) bandwidth k's pairs lie within radii[k] (its truncation
        radius, or inf); each Dijkstra stops at the largest
    log_threshold : float, weights not above exp(log_threshold) are left out
    bucket_width : float, below every edge length for the bucket queue; 0 for the heap
    workers : int, threads
    """
    arguments = (vertices, indptr, indices, lengths, coefficients, radii, log_threshold,
                 bucket_width)
    return _in_batches(_geodesic_sources, len(vertices), GEODESIC_BATCH, arguments, workers,
                       (len(coefficients), len(vertices), 10))


def euclidean_sums(vertices, block_starts, block_centres, block_radii, coefficients, radii,
                   log_threshold, workers=1):
    """Weighted moments over Euclidean neighbours, as an (n_bandwidths, n, 10) array.

    Vertices must be in a spatially coherent order; block b is vertices
    block_starts[b]..block_starts[b + 1] - 1, inside the sphere (block_centres[b],
    block_radii[b]). The other arguments are those of `geodesic_sums`.
    """
    arguments = (vertices, block_starts, block_centres, block_radii, coefficients, radii,
                 log_threshold)
    return _in_batches(_euclidean_blocks, len(block_starts) - 1, EUCLIDEAN_BATCH, arguments,
                       workers, (len(coefficients), len(vertices), 10))
