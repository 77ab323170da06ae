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
