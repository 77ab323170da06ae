"""Compiled kernels of ariaDNE's pair work: the weighted moments of every vertex.

For each vertex i (a "source") and each bandwidth eps_k, the kernels return

    sum_j w_ijk * [1, p, p_a p_b for the six (a, b)],   p = x_j - x_i,
    w_ijk = exp(-d_ij^2 / eps_k^2), kept only where w_ijk > threshold,

over every vertex j other than i, with d geodesic (shortest path along mesh edges) or
Euclidean, as an (n_bandwidths, n, 10) array. They compute what the NumPy engine of
`dnekit.ariadne` computes (the reference the tests compare them with), each source's sums
apart and without n-wide rows:

- geodesic: the distances from 16 neighbouring sources at once, one lane of a vector
  each, by sweeps over a window around them in order of distance from their centre (see
  `_patch_distances`), so that each bandwidth's pairs lie in a prefix of the window; or,
  where a patch cannot be done so, a Dijkstra from each source that stops at the largest
  bandwidth's truncation radius and settles vertices in increasing distance, so that each
  bandwidth's pairs are a prefix of the settled list;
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
its bits), is written without calls or branches, and `_weights_at` evaluates it eight
weights at a time in vector instructions (about 0.6 ns a weight; within 1 ulp of NumPy's exp
on the range used).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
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
# Geodesic sources per patch, one lane of a vector of doubles each (see _patch_distances).
LANES = 16
# A batch of patches makes work arrays as long as the mesh (counted: about 270 bytes a vertex;
# measured: 1.8 ms at 64,000 vertices): large meshes get larger batches, at most about this
# many a mesh.
GEODESIC_MAX_BATCHES = 256
# Each source of a patch first gets its exact distances out to this many times the patch's
# reach by a Dijkstra of its own: the centre's order is least like the source's own near
# the source, and mistakes there would spread outward (signdne_high, six bandwidths: 0.2 %
# of the window's lanes corrected by the backward sweep, the worklist then visiting 2 %;
# in single tuning runs, seeds half as far took 1.4-1.5 times as long, twice as far 1.0-1.6).
SEED_REACH = 1.0


@intrinsic
def _power_of_two(typing_context, exponent):
    """2.0 ** exponent for an int64 exponent from -1022 to 1023, built from its bits."""

    def codegen(context, builder, signature, arguments):
        biased = builder.add(arguments[0], ir.Constant(ir.IntType(64), 1023))
        bits = builder.shl(biased, ir.Constant(ir.IntType(64), 52))
        return builder.bitcast(bits, ir.DoubleType())

    return types.float64(types.int64), codegen


def _lanes_at(context, builder, array_type, array, start, width=LANES):
    """Pointer to the `width` doubles of a 1-d float64 array from index `start`, as one
    vector."""
    data = context.make_array(array_type)(context, builder, array).data
    lanes = ir.VectorType(ir.DoubleType(), width)
    return builder.bitcast(builder.gep(data, [start]), lanes.as_pointer())


def _splat(builder, value, width):
    """A vector of `width` copies of the double `value`."""
    lanes = ir.VectorType(ir.DoubleType(), width)
    one = builder.insert_element(
        ir.Constant(lanes, ir.Undefined), value, ir.Constant(ir.IntType(32), 0)
    )
    return builder.shuffle_vector(
        one,
        ir.Constant(lanes, ir.Undefined),
        ir.Constant(ir.VectorType(ir.IntType(32), width), [0] * width),
    )


@intrinsic
def _relax_lanes(typing_context, d, target, source, length):
    """d[target + k] = min(d[target + k], d[source + k] + length) for the LANES lanes k.

    Written as one vector operation because numba leaves the same loop scalar: it unrolls
    a loop of constant length, and turns off LLVM's vectorizer of straight-line code.
    """

    def codegen(context, builder, signature, arguments):
        to = _lanes_at(context, builder, signature.args[0], arguments[0], arguments[1])
        row = _lanes_at(context, builder, signature.args[0], arguments[0], arguments[2])
        current = builder.load(to, align=8)
        length = _splat(builder, arguments[3], LANES)
        candidate = builder.fadd(builder.load(row, align=8), length)
        shorter = builder.fcmp_ordered("<", candidate, current)
        builder.store(builder.select(shorter, candidate, current), to, align=8)
        return context.get_dummy_value()

    return types.void(d, types.intp, types.intp, types.float64), codegen


def _lanes_and_buffer(context, builder, signature, arguments):
    """For (array, start, buffer) arguments: the lanes of array from start, and of buffer."""
    at = _lanes_at(context, builder, signature.args[0], arguments[0], arguments[1])
    buffer = _lanes_at(
        context, builder, signature.args[2], arguments[2], ir.Constant(ir.IntType(64), 0)
    )
    return at, buffer


@intrinsic
def _copy_lanes(typing_context, source, start, target):
    """target[0:LANES] = source[start:start + LANES]."""

    def codegen(context, builder, signature, arguments):
        origin, to = _lanes_and_buffer(context, builder, signature, arguments)
        builder.store(builder.load(origin, align=8), to, align=8)
        return context.get_dummy_value()

    return types.void(source, types.intp, target), codegen


@intrinsic
def _lanes_below(typing_context, d, start, before):
    """The lanes k with d[start + k] < before[k], as the bits of an integer."""

    def codegen(context, builder, signature, arguments):
        now, then = _lanes_and_buffer(context, builder, signature, arguments)
        below = builder.fcmp_ordered("<", builder.load(now, align=8), builder.load(then, align=8))
        return builder.zext(builder.bitcast(below, ir.IntType(LANES)), ir.IntType(64))

    return types.int64(d, types.intp, before), codegen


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


# Weights are computed this many at a time, as one vector (see `_weights_at`).
WEIGHT_WIDTH = 8


@intrinsic
def _weights_at(typing_context, squared, start, coefficient, floor, out):
    """out[start + k] = exp(-squared[start + k] * coefficient) where that exponent exceeds
    `floor`, else 0, for the WEIGHT_WIDTH elements k: `_exp` on a vector.

    Written in LLVM's vector instructions because LLVM's cost model vectorizes the loop of
    `_exp` only four doubles wide on this kind of processor, where eight (one AVX-512
    register) take a third less time (0.61 against 0.91 ns a weight); on a processor with
    narrower registers LLVM splits the vector. The operations are those the compiler makes
    of `_exp` with contraction (the same multiply-adds), so the weights are the same bits.
    """

    def codegen(context, builder, signature, arguments):
        vector = ir.VectorType(ir.DoubleType(), WEIGHT_WIDTH)
        integers = ir.VectorType(ir.IntType(64), WEIGHT_WIDTH)
        # fmuladd: fused where the processor has a fused multiply-add, as contraction does
        # in the scalar `_exp` (llvm.fma would be a slow library call where it has none).
        fma = cgutils.get_or_insert_function(
            builder.module,
            ir.FunctionType(vector, [vector] * 3),
            f"llvm.fmuladd.v{WEIGHT_WIDTH}f64",
        )
        floor_of = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(vector, [vector]), f"llvm.floor.v{WEIGHT_WIDTH}f64"
        )

        def at(k):
            return _lanes_at(
                context, builder, signature.args[k], arguments[k], arguments[1], WEIGHT_WIDTH
            )

        def constant(value):
            return ir.Constant(vector, [value] * WEIGHT_WIDTH)

        squares = builder.load(at(0), align=8)
        exponent = builder.fmul(builder.fneg(squares), _splat(builder, arguments[2], WEIGHT_WIDTH))
        low = _splat(builder, arguments[3], WEIGHT_WIDTH)
        kept = builder.fcmp_ordered(">", exponent, low)
        x = builder.select(kept, exponent, low)
        k = builder.call(floor_of, [builder.call(fma, [x, constant(_LOG2E), constant(0.5)])])
        minus_k = builder.fneg(k)
        r = builder.call(fma, [minus_k, constant(_LN2_HI), x])
        r = builder.call(fma, [minus_k, constant(_LN2_LO), r])
        p = constant(_TAYLOR[13])
        for coefficient in (*_TAYLOR[12:1:-1], 1.0, 1.0):
            p = builder.call(fma, [p, r, constant(coefficient)])
        biased = builder.add(
            builder.fptosi(k, integers), ir.Constant(integers, [1023] * WEIGHT_WIDTH)
        )
        scale = builder.bitcast(
            builder.shl(biased, ir.Constant(integers, [52] * WEIGHT_WIDTH)), vector
        )
        weights = builder.select(kept, builder.fmul(p, scale), constant(0.0))
        builder.store(weights, at(4), align=8)
        return context.get_dummy_value()

    return types.void(squared, types.intp, types.float64, types.float64, out), codegen


# "contract" lets the compiler fuse multiply-adds (each then rounds once: more exact).
@njit(cache=True, nogil=True, fastmath={"contract"})
def _weights(squared, count, coefficient, log_threshold, out):
    """out[t] = exp(-squared[t] * coefficient) where that exceeds the threshold, else 0."""
    floor = max(log_threshold, _EXP_FLOOR)
    full = count - count % WEIGHT_WIDTH
    for t in range(0, full, WEIGHT_WIDTH):
        _weights_at(squared, t, coefficient, floor, out)
    for t in range(full, count):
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
def _add_moments(source, squared, px, py, pz, counts, coefficients, log_threshold, weights, sums):
    """sums[k, source] = bandwidth k's moments over the first counts[k] candidates."""
    for k in range(len(coefficients)):
        _weights(squared, counts[k], coefficients[k], log_threshold, weights)
        _moments(weights, px, py, pz, counts[k], sums[k, source])


@njit(cache=True, nogil=True)
def _ball_by_heap(
    source,
    indptr,
    indices,
    lengths,
    radius,
    distance,
    heap_key,
    heap_vertex,
    settled,
    settled_distance,
):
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
def _ball_by_buckets(
    source,
    indptr,
    indices,
    lengths,
    radius,
    width,
    distance,
    head,
    entry_next,
    entry_vertex,
    entry_key,
    better_vertex,
    better_key,
    settled,
    settled_distance,
    bucket_end,
):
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
    return (
        np.full(n, np.inf),
        np.empty(len(indices) + 1),
        np.empty(len(indices) + 1, dtype=np.uint32),
        np.empty(len(indices) + 1, dtype=np.int32),
        np.full(n_buckets, -1, dtype=np.int32),
        np.empty(n_buckets, dtype=np.int32),
        np.empty(largest_degree, dtype=np.uint32),
        np.empty(largest_degree),
        np.empty(n, dtype=np.uint32),
        np.empty(n),
    )


@njit(cache=True, nogil=True)
def _pair_buffers(n):
    """Squared distances, offsets (x, y, z) and weights of up to n candidates: rows of one
    block, each contiguous."""
    buffers = np.empty((5, n))
    return buffers[0], buffers[1], buffers[2], buffers[3], buffers[4]


@njit(cache=True, nogil=True)
def _geodesic_sources(
    first,
    last,
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    sums,
):
    """The moments of sources first .. last - 1 (see `geodesic_sums`), a Dijkstra each."""
    n = len(vertices)
    n_buckets = int(radii.max() / bucket_width) + 2 if bucket_width > 0 else 1
    _sources_by_dijkstra(
        first,
        last,
        vertices,
        indptr,
        indices,
        lengths,
        coefficients,
        radii,
        log_threshold,
        bucket_width,
        dijkstra_scratch(n, indptr, indices, n_buckets),
        _pair_buffers(n),
        sums,
    )


@njit(cache=True, nogil=True)
def _sources_by_dijkstra(
    first,
    last,
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    dijkstra,
    buffers,
    sums,
):
    """`_geodesic_sources` in given work arrays (`dijkstra_scratch`, with at least the
    buckets up to the largest radius, and `_pair_buffers`), which a patch's fallback shares."""
    n_bandwidths = len(coefficients)
    largest = radii.max()
    bucket_end, settled, settled_distance = dijkstra[5], dijkstra[8], dijkstra[9]
    # The buckets `_ball` closes: those up to the largest radius.
    n_buckets = min(int(largest / bucket_width) + 2, len(bucket_end)) if bucket_width > 0 else 1
    squared, px, py, pz, weights = buffers
    counts = np.empty(n_bandwidths, dtype=np.int64)
    for source in range(first, last):
        count = _ball(
            source,
            largest,
            bucket_width,
            indptr,
            indices,
            lengths,
            dijkstra,
            settled,
            settled_distance,
        )
        if bucket_width > 0:
            # Bandwidth k's pairs all lie in the buckets up to the one of its radius.
            for k in range(n_bandwidths):
                counts[k] = bucket_end[min(int(radii[k] / bucket_width), n_buckets - 1)] - 1
        else:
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
        _add_moments(
            source, squared, px, py, pz, counts, coefficients, log_threshold, weights, sums
        )


@njit(cache=True, nogil=True)
def _ball(source, radius, width, indptr, indices, lengths, dijkstra, settled, settled_distance):
    """Dijkstra from `source` within `radius` (bucket queue where width > 0, else the heap)
    into settled[:count], settled_distance[:count]; returns count."""
    (
        distance,
        entry_key,
        entry_vertex,
        entry_next,
        head,
        bucket_end,
        better_vertex,
        better_key,
        _,
        _,
    ) = dijkstra
    if width > 0:
        # Only the buckets this radius can reach are closed at the end.
        ends = bucket_end[: min(int(radius / width) + 2, len(bucket_end))]
        return _ball_by_buckets(
            source,
            indptr,
            indices,
            lengths,
            radius,
            width,
            distance,
            head,
            entry_next,
            entry_vertex,
            entry_key,
            better_vertex,
            better_key,
            settled,
            settled_distance,
            ends,
        )
    return _ball_by_heap(
        source,
        indptr,
        indices,
        lengths,
        radius,
        distance,
        entry_key,
        entry_vertex,
        settled,
        settled_distance,
    )


@njit(cache=True, nogil=True)
def patch_scratch(n, n_bandwidths):
    """The work arrays of `_patch_distances` and `_patch_moments` for a graph of n vertices:
    the window's vertices and centre distances, a seed ball's vertices and distances, the
    lanes d (all inf between patches), the worklist and its membership flags, one vertex's
    lanes before a sweep, each bandwidth's end in the window and the window's coordinates."""
    return (
        np.empty(n, dtype=np.uint32),
        np.empty(n),
        np.empty(n, dtype=np.uint32),
        np.empty(n),
        np.full(n * LANES, np.inf),
        np.empty(n * LANES, dtype=np.int64),
        np.zeros(n * LANES, dtype=np.bool_),
        np.empty(LANES),
        np.empty(n_bandwidths, dtype=np.int64),
        np.empty((3, n)),
    )


@njit(cache=True, nogil=True)
def _patch_distances(
    first, count, vertices, indptr, indices, lengths, radius, width, dijkstra, patch
):
    """The distances from the `count` (<= LANES) sources first .. first + count - 1 at once.

    Returns the size W of the patch's window (its vertices are window[:W], in order of
    distance from the centre) and the reach, or W = -1 where the patch cannot be done so (a
    source farther than `radius` from the patch's centre, or in another component).
    d[v * LANES + k] is then the distance from source first + k to vertex v wherever that is
    within `radius` (larger or inf elsewhere), bit for bit what a Dijkstra from the source
    gives; the caller resets the window's lanes to inf.

    The window is every vertex within radius + reach of the centre (the source nearest the
    sources' mean; reach its largest distance to them), so it holds each source's whole ball
    and every shortest path in it. The distances are the unique fixed point of
    d(v) = min over neighbours u of fl(d(u) + length(u, v)), d(source) = 0, which is what
    Dijkstra computes, and they are found by Gauss-Seidel sweeps over the window in the
    centre's Dijkstra order, the LANES sources in the lanes of one vector operation per
    edge. That order is nearly each source's own, except near the source, where each source
    gets its exact distances out to SEED_REACH * reach by a Dijkstra first; so one forward
    sweep sets nearly every distance, one backward sweep finds those still too large, and a
    worklist carries their corrections on until nothing changes. Then every edge satisfies
    the fixed point, so the distances are exact. On signdne_high at the six default
    bandwidths: 8.6e7 window entries for 8.2e7 pairs, 5-6 times faster than the Dijkstras
    (benchmarks/roofline_ariadne.py).
    """
    (window, window_distance, seed, seed_distance, d, queue, queued, before, _, _) = patch
    last = first + count
    mean_x = mean_y = mean_z = 0.0
    for s in range(first, last):
        mean_x += vertices[s, 0]
        mean_y += vertices[s, 1]
        mean_z += vertices[s, 2]
    mean_x /= count
    mean_y /= count
    mean_z /= count
    centre = first
    nearest = np.inf
    for s in range(first, last):
        gap = (
            (vertices[s, 0] - mean_x) ** 2
            + (vertices[s, 1] - mean_y) ** 2
            + (vertices[s, 2] - mean_z) ** 2
        )
        if gap < nearest:
            nearest = gap
            centre = s
    # The reach, by Dijkstras from the centre growing from twice the straight-line reach
    # (a path is rarely twice as long) until they find every source.
    straight = 0.0
    for s in range(first, last):
        straight = max(
            straight,
            math.sqrt(
                (vertices[s, 0] - vertices[centre, 0]) ** 2
                + (vertices[s, 1] - vertices[centre, 1]) ** 2
                + (vertices[s, 2] - vertices[centre, 2]) ** 2
            ),
        )
    trial = min(2.0 * straight, radius)
    reach = np.inf
    while True:
        found = _ball(centre, trial, width, indptr, indices, lengths, dijkstra, seed, seed_distance)
        n_found = 0
        farthest = 0.0
        for t in range(found):
            if seed[t] >= first and seed[t] < last:
                n_found += 1
                farthest = max(farthest, seed_distance[t])
        if n_found == count:
            reach = farthest
            break
        if trial >= radius:
            break
        trial = min(max(2.0 * trial, 1e-3 * radius), radius)
    if reach == np.inf:
        return -1, 0.0

    n_window = _ball(
        centre,
        (radius + reach) * (1 + 1e-9),
        width,
        indptr,
        indices,
        lengths,
        dijkstra,
        window,
        window_distance,
    )
    # Each seed ball lies in the window: d(centre, v) <= reach + SEED_REACH * reach.
    for k in range(count):
        found = _ball(
            first + k,
            SEED_REACH * reach,
            width,
            indptr,
            indices,
            lengths,
            dijkstra,
            seed,
            seed_distance,
        )
        for t in range(found):
            d[np.intp(seed[t]) * LANES + k] = seed_distance[t]
    # Vertices outside the window keep inf lanes, so the sweeps can read every neighbour.
    for i in range(n_window):
        v = window[i]
        base = np.intp(v) * LANES
        for e in range(indptr[v], indptr[v + 1]):
            _relax_lanes(d, base, np.intp(indices[e]) * LANES, lengths[e])
    n_queued = 0
    for i in range(n_window - 1, -1, -1):
        v = window[i]
        base = np.intp(v) * LANES
        _copy_lanes(d, base, before)
        for e in range(indptr[v], indptr[v + 1]):
            _relax_lanes(d, base, np.intp(indices[e]) * LANES, lengths[e])
        changed = _lanes_below(d, base, before)
        if changed:
            for k in range(LANES):
                if (changed >> k) & 1:
                    queue[n_queued] = base + k
                    queued[base + k] = True
                    n_queued += 1
    # The worklist: a circular queue, each lane in it at most once. A path longer than the
    # radius is not followed, so no vertex outside the window is ever set.
    capacity = n_window * LANES
    head = 0
    tail = n_queued % capacity
    while n_queued > 0:
        x = queue[head]
        head = head + 1 if head + 1 < capacity else 0
        n_queued -= 1
        queued[x] = False
        v = x // LANES
        k = x - v * LANES
        value = d[x]
        for e in range(indptr[v], indptr[v + 1]):
            y = np.intp(indices[e]) * LANES + k
            candidate = value + lengths[e]
            if candidate < d[y] and candidate <= radius:
                d[y] = candidate
                if not queued[y]:
                    queued[y] = True
                    queue[tail] = y
                    tail = tail + 1 if tail + 1 < capacity else 0
                    n_queued += 1
    return n_window, reach


@njit(cache=True, nogil=True)
def _patch_moments(
    first,
    count,
    n_window,
    reach,
    vertices,
    coefficients,
    radii,
    log_threshold,
    patch,
    squared,
    px,
    py,
    pz,
    weights,
    sums,
):
    """sums[:, first + k] from the distances `_patch_distances` left in `patch`, whose lanes
    it then resets to inf.

    The window is in order of distance from the centre, so bandwidth b's pairs of every
    source lie among the window's first ends[b] vertices, those within radii[b] + reach of
    the centre: each source's pairs are taken in window order, and each bandwidth weighs that
    prefix of them. The few in it beyond the bandwidth's radius from the source weigh 0, so
    sorting the pairs by distance would cost more than it saves.
    """
    (window, window_distance, _, _, d, _, _, _, ends, coordinates) = patch
    n_bandwidths = len(radii)
    ends[:n_bandwidths] = 0
    for i in range(n_window):
        v = window[i]
        coordinates[0, i] = vertices[v, 0]
        coordinates[1, i] = vertices[v, 1]
        coordinates[2, i] = vertices[v, 2]
        for b in range(n_bandwidths):
            if window_distance[i] <= (radii[b] + reach) * (1 + 1e-9):
                ends[b] = i + 1
    wx = coordinates[0]
    wy = coordinates[1]
    wz = coordinates[2]
    for k in range(count):
        source = first + k
        x0 = vertices[source, 0]
        y0 = vertices[source, 1]
        z0 = vertices[source, 2]
        for i in range(n_window):
            value = d[np.intp(window[i]) * LANES + k]
            squared[i] = value * value
        for i in range(n_window):
            px[i] = wx[i] - x0
            py[i] = wy[i] - y0
            pz[i] = wz[i] - z0
        # The source's own pair is added by the caller: an infinite distance weighs 0.
        for i in range(n_window):
            if window[i] == source:
                squared[i] = np.inf
                break
        _add_moments(source, squared, px, py, pz, ends, coefficients, log_threshold, weights, sums)
    for i in range(n_window):
        base = np.intp(window[i]) * LANES
        d[base : base + LANES] = np.inf


@njit(cache=True, nogil=True)
def patch_buckets(radius, width):
    """Buckets the Dijkstras of a patch need: its window reaches at most twice `radius`."""
    return int(2 * radius * (1 + 1e-8) / width) + 3 if width > 0 else 1


@njit(cache=True, nogil=True)
def _geodesic_patches(
    first,
    last,
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    sums,
):
    """The moments of the sources of patches first .. last - 1 (LANES sources each); a patch
    `_patch_distances` cannot do goes source by source (`_geodesic_sources`)."""
    n = len(vertices)
    largest = radii.max()
    dijkstra = dijkstra_scratch(n, indptr, indices, patch_buckets(largest, bucket_width))
    patch = patch_scratch(n, len(radii))
    buffers = _pair_buffers(n)
    squared, px, py, pz, weights = buffers
    for p in range(first, last):
        start = p * LANES
        count = min(LANES, n - start)
        n_window, reach = _patch_distances(
            start, count, vertices, indptr, indices, lengths, largest, bucket_width, dijkstra, patch
        )
        if n_window < 0:
            # In the patch's own work arrays, not new ones as long as the mesh for every
            # refused patch (128,018-face surface at eps 0.003, nearly every patch refused:
            # 1.02 s against 1.24 s on one thread, the same bits).
            _sources_by_dijkstra(
                start,
                start + count,
                vertices,
                indptr,
                indices,
                lengths,
                coefficients,
                radii,
                log_threshold,
                bucket_width,
                dijkstra,
                buffers,
                sums,
            )
        else:
            _patch_moments(
                start,
                count,
                n_window,
                reach,
                vertices,
                coefficients,
                radii,
                log_threshold,
                patch,
                squared,
                px,
                py,
                pz,
                weights,
                sums,
            )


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
        futures = [pool.submit(function, first, last, *arguments, sums) for first, last in batches]
        try:
            for future in futures:
                future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return sums


def geodesic_sums(
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    workers=1,
    patches=True,
):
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
    patches : bool, LANES sources at a time (`_patch_distances`, the default) or a Dijkstra
        from each source alone (the same distances; the reference of the tests)
    """
    arguments = (
        vertices,
        indptr,
        indices,
        lengths,
        coefficients,
        radii,
        log_threshold,
        bucket_width,
    )
    shape = (len(coefficients), len(vertices), 10)
    if not patches:
        return _in_batches(
            _geodesic_sources, len(vertices), GEODESIC_BATCH, arguments, workers, shape
        )
    n_patches = -(-len(vertices) // LANES)
    batch = max(GEODESIC_BATCH // LANES, n_patches // GEODESIC_MAX_BATCHES)
    return _in_batches(_geodesic_patches, n_patches, batch, arguments, workers, shape)


def euclidean_sums(
    vertices,
    block_starts,
    block_centres,
    block_radii,
    coefficients,
    radii,
    log_threshold,
    workers=1,
):
    """Weighted moments over Euclidean neighbours, as an (n_bandwidths, n, 10) array.

    Vertices must be in a spatially coherent order; block b is vertices
    block_starts[b]..block_starts[b + 1] - 1, inside the sphere (block_centres[b],
    block_radii[b]). The other arguments are those of `geodesic_sums`.
    """
    arguments = (
        vertices,
        block_starts,
        block_centres,
        block_radii,
        coefficients,
        radii,
        log_threshold,
    )
    return _in_batches(
        _euclidean_blocks,
        len(block_starts) - 1,
        EUCLIDEAN_BATCH,
        arguments,
        workers,
        (len(coefficients), len(vertices), 10),
    )
