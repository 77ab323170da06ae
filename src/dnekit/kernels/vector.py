"""Vector helpers of the kernels: LLVM intrinsics for 16-lane distance sweeps, the
branch-free exp and the weights eight at a time, and the ten weighted moments."""

from __future__ import annotations

import math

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
# Geodesic sources per patch, one lane of a vector of doubles each (see _patch_distances).
LANES = 16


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
def _relax_vertex(typing_context, d, target, indices, lengths, start, stop):
    """d[target + k] = min(d[target + k], min over edges e in start .. stop - 1 of
    d[indices[e] * LANES + k] + lengths[e]) for the LANES lanes k; returns the lanes it
    lowered, as the bits of an integer.

    Written as vector operations because numba leaves the same loop scalar: it unrolls a
    loop of constant length, and turns off LLVM's vectorizer of straight-line code. The
    vertex's lanes stay in registers across its edges (stored after each edge, they would be
    reloaded for the next: a chain of store-to-load latencies). A minimum is exact, so the
    order of the edges does not change the result, and a neighbour is never the vertex
    itself (one that were would offer d + length >= d: no change either way).
    """

    def codegen(context, builder, signature, arguments):
        d_array, row, indices_array, lengths_array, first, last = arguments
        index_type = context.get_value_type(types.intp)
        to = _lanes_at(context, builder, signature.args[0], d_array, row)
        original = builder.load(to, align=8)
        best = cgutils.alloca_once_value(builder, original)
        neighbours = context.make_array(signature.args[2])(context, builder, indices_array).data
        edge_lengths = context.make_array(signature.args[3])(context, builder, lengths_array).data
        with cgutils.for_range_slice(builder, first, last, ir.Constant(index_type, 1)) as (
            edge,
            _,
        ):
            neighbour = builder.zext(builder.load(builder.gep(neighbours, [edge])), index_type)
            at = builder.mul(neighbour, ir.Constant(index_type, LANES))
            from_row = _lanes_at(context, builder, signature.args[0], d_array, at)
            length = _splat(builder, builder.load(builder.gep(edge_lengths, [edge])), LANES)
            candidate = builder.fadd(builder.load(from_row, align=8), length)
            current = builder.load(best)
            shorter = builder.fcmp_ordered("<", candidate, current)
            builder.store(builder.select(shorter, candidate, current), best)
        lowered = builder.load(best)
        builder.store(lowered, to, align=8)
        below = builder.fcmp_ordered("<", lowered, original)
        return builder.zext(builder.bitcast(below, ir.IntType(LANES)), ir.IntType(64))

    return types.int64(d, types.intp, indices, lengths, types.intp, types.intp), codegen


@intrinsic
def _push_lanes(typing_context, d, target, source, length, radius):
    """d[target + k] = d[source + k] + length for the LANES lanes k where that is shorter
    and within `radius`; returns whether any lane was lowered."""

    def codegen(context, builder, signature, arguments):
        to = _lanes_at(context, builder, signature.args[0], arguments[0], arguments[1])
        row = _lanes_at(context, builder, signature.args[0], arguments[0], arguments[2])
        current = builder.load(to, align=8)
        candidate = builder.fadd(builder.load(row, align=8), _splat(builder, arguments[3], LANES))
        shorter = builder.and_(
            builder.fcmp_ordered("<", candidate, current),
            builder.fcmp_ordered("<=", candidate, _splat(builder, arguments[4], LANES)),
        )
        builder.store(builder.select(shorter, candidate, current), to, align=8)
        any_lane = builder.icmp_unsigned(
            "!=", builder.bitcast(shorter, ir.IntType(LANES)), ir.Constant(ir.IntType(LANES), 0)
        )
        return any_lane

    return types.boolean(d, types.intp, types.intp, types.float64, types.float64), codegen


@intrinsic
def _fma(typing_context, a, b, c):
    """a * b + c rounded once (llvm.fma: the processor's fused multiply-add, or the C
    library's fma where it has none), so that the result never depends on whether the
    compiler fuses: the same bits on every processor."""

    def codegen(context, builder, signature, arguments):
        double = ir.DoubleType()
        fma = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(double, [double] * 3), "llvm.fma.f64"
        )
        return builder.call(fma, arguments)

    return types.float64(types.float64, types.float64, types.float64), codegen


@njit(inline="always")
def _exp(x):
    """exp(x) for _EXP_FLOOR <= x <= 0, branch-free (vectorizable); every multiply-add
    fused (`_fma`), as in `_weights_at`."""
    k = np.floor(_fma(x, _LOG2E, 0.5))
    r = _fma(-k, _LN2_HI, x)
    r = _fma(-k, _LN2_LO, r)
    p = _TAYLOR[13]
    p = _fma(p, r, _TAYLOR[12])
    p = _fma(p, r, _TAYLOR[11])
    p = _fma(p, r, _TAYLOR[10])
    p = _fma(p, r, _TAYLOR[9])
    p = _fma(p, r, _TAYLOR[8])
    p = _fma(p, r, _TAYLOR[7])
    p = _fma(p, r, _TAYLOR[6])
    p = _fma(p, r, _TAYLOR[5])
    p = _fma(p, r, _TAYLOR[4])
    p = _fma(p, r, _TAYLOR[3])
    p = _fma(p, r, _TAYLOR[2])
    p = _fma(p, r, 1.0)
    p = _fma(p, r, 1.0)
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
    narrower registers LLVM splits the vector. The operations are those of `_exp`, every
    multiply-add fused (llvm.fma), so the weights are the same bits as `_exp`'s and the
    same on every processor.
    """

    def codegen(context, builder, signature, arguments):
        vector = ir.VectorType(ir.DoubleType(), WEIGHT_WIDTH)
        integers = ir.VectorType(ir.IntType(64), WEIGHT_WIDTH)
        # Always fused (on a processor without a fused multiply-add, a call of the C
        # library's fma: slower, the same bits).
        fma = cgutils.get_or_insert_function(
            builder.module,
            ir.FunctionType(vector, [vector] * 3),
            f"llvm.fma.v{WEIGHT_WIDTH}f64",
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


@njit(cache=True, nogil=True)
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


# The moments are summed this many elements at a time, one partial sum per lane.
MOMENT_WIDTH = 8
# Each moment's term: the weight, or a product (first factor, second factor) of the
# weighted offsets wx, wy, wz and the offsets x, y, z (see `_moments`).
_MOMENT_TERMS = (
    "w",
    "wx",
    "wy",
    "wz",
    ("wx", "x"),
    ("wx", "y"),
    ("wx", "z"),
    ("wy", "y"),
    ("wy", "z"),
    ("wz", "z"),
)


@intrinsic
def _moment_lanes(typing_context, weights, px, py, pz, count, out):
    """out[0:10] = the moments of the first count - count % MOMENT_WIDTH elements (see
    `_moments`): element t goes to the partial sum of lane t % MOMENT_WIDTH, the lanes are
    added in a fixed tree at the end, and every product is fused into its sum (llvm.fma).

    So the order of every addition is fixed, whatever the processor: compiled with
    reassociation, LLVM would choose the number of partial sums by the width of the
    processor's registers, and the sums would differ in the last bits between machines.
    """

    def codegen(context, builder, signature, arguments):
        vector = ir.VectorType(ir.DoubleType(), MOMENT_WIDTH)
        index_type = context.get_value_type(types.intp)
        fma = cgutils.get_or_insert_function(
            builder.module,
            ir.FunctionType(vector, [vector] * 3),
            f"llvm.fma.v{MOMENT_WIDTH}f64",
        )
        zero = ir.Constant(vector, [0.0] * MOMENT_WIDTH)
        partial = [cgutils.alloca_once_value(builder, zero) for _ in _MOMENT_TERMS]
        chunks = builder.sdiv(arguments[4], ir.Constant(index_type, MOMENT_WIDTH))
        with cgutils.for_range(builder, chunks) as loop:
            start = builder.mul(loop.index, ir.Constant(index_type, MOMENT_WIDTH))
            value = {
                name: builder.load(
                    _lanes_at(
                        context, builder, signature.args[k], arguments[k], start, MOMENT_WIDTH
                    ),
                    align=8,
                )
                for k, name in enumerate(("w", "x", "y", "z"))
            }
            for name in ("x", "y", "z"):
                value["w" + name] = builder.fmul(value["w"], value[name])
            for term, sums in zip(_MOMENT_TERMS, partial, strict=True):
                old = builder.load(sums)
                if isinstance(term, tuple):
                    new = builder.call(fma, [value[term[0]], value[term[1]], old])
                else:
                    new = builder.fadd(old, value[term])
                builder.store(new, sums)
        out = context.make_array(signature.args[5])(context, builder, arguments[5]).data
        for m, sums in enumerate(partial):
            lanes = builder.load(sums)
            level = [
                builder.extract_element(lanes, ir.Constant(ir.IntType(32), lane))
                for lane in range(MOMENT_WIDTH)
            ]
            while len(level) > 1:  # lane k + half onto lane k, halving: a fixed tree
                half = len(level) // 2
                level = [builder.fadd(level[k], level[k + half]) for k in range(half)]
            builder.store(level[0], builder.gep(out, [ir.Constant(index_type, m)]))
        return context.get_dummy_value()

    return types.void(weights, px, py, pz, types.intp, out), codegen


@njit(cache=True, nogil=True)
def _moments(weights, px, py, pz, count, out):
    """out[0:10] = sum over t < count of weights[t] * [1, p, p_a p_b], p = (px, py, pz)[t],
    summed in a fixed order (`_moment_lanes`, then the last count % MOMENT_WIDTH elements
    in turn): the same bits on every processor."""
    _moment_lanes(weights, px, py, pz, count, out)
    for t in range(count - count % MOMENT_WIDTH, count):
        w = weights[t]
        x = px[t]
        y = py[t]
        z = pz[t]
        wx = w * x
        wy = w * y
        wz = w * z
        out[0] += w
        out[1] += wx
        out[2] += wy
        out[3] += wz
        out[4] = _fma(wx, x, out[4])
        out[5] = _fma(wx, y, out[5])
        out[6] = _fma(wx, z, out[6])
        out[7] = _fma(wy, y, out[7])
        out[8] = _fma(wy, z, out[8])
        out[9] = _fma(wz, z, out[9])


@njit(cache=True, nogil=True)
def _summed_count(squared, count, coefficient, log_threshold):
    """How many of the first `count` candidates the moments must take: where every weight
    from some multiple of MOMENT_WIDTH on is 0 (the window's far shell, beyond the
    bandwidth's radius from this source), up to that multiple, else all of them.

    The same bits either way: a zero weight adds exact zeros to the partial sums (never
    -0.0: they start at +0.0 and take non-negative weights), and with a multiple of
    MOMENT_WIDTH every kept candidate stays in its lane of `_moment_lanes` (a count that
    is not one would move some of them into the sequential tail). The zeros are found by
    the test `_weights` makes, on the squares alone."""
    floor = max(log_threshold, _EXP_FLOOR)
    last = count - 1
    while last >= 0 and not (-squared[last] * coefficient > floor):
        last -= 1
    summed = -(-(last + 1) // MOMENT_WIDTH) * MOMENT_WIDTH
    return summed if summed <= count - count % MOMENT_WIDTH else count


@njit(cache=True, nogil=True)
def _add_moments(source, squared, px, py, pz, counts, coefficients, log_threshold, weights, sums):
    """sums[k, source] = bandwidth k's moments over the first counts[k] candidates."""
    for k in range(len(coefficients)):
        count = _summed_count(squared, counts[k], coefficients[k], log_threshold)
        _weights(squared, count, coefficients[k], log_threshold, weights)
        _moments(weights, px, py, pz, count, sums[k, source])
