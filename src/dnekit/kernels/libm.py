"""Loops of `dnekit.numerics.libm`: each element by the C library's function (numba compiles
math.acos and the others to calls of the C library's, one element at a time; no vector
library is used, so no processor-dependent code). Arguments are flat float64 arrays of
equal length; the result goes to `out`.

One loop is written out per function: numba caches a compiled function defined at module
level, not one made by a factory around another function (a closure), and a loop compiled
anew in every process would cost more than it saves."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def exp(x, out):
    for i in range(len(x)):
        out[i] = math.exp(x[i])


@njit(cache=True, nogil=True)
def log(x, out):
    for i in range(len(x)):
        out[i] = math.log(x[i])


@njit(cache=True, nogil=True)
def sin(x, out):
    for i in range(len(x)):
        out[i] = math.sin(x[i])


@njit(cache=True, nogil=True)
def cos(x, out):
    for i in range(len(x)):
        out[i] = math.cos(x[i])


@njit(cache=True, nogil=True)
def tan(x, out):
    for i in range(len(x)):
        out[i] = math.tan(x[i])


@njit(cache=True, nogil=True)
def arccos(x, out):
    for i in range(len(x)):
        out[i] = math.acos(x[i])


@njit(cache=True, nogil=True)
def arcsin(x, out):
    for i in range(len(x)):
        out[i] = math.asin(x[i])


@njit(cache=True, nogil=True)
def arctan(x, out):
    for i in range(len(x)):
        out[i] = math.atan(x[i])


@njit(cache=True, nogil=True)
def arctan2(y, x, out):
    for i in range(len(x)):
        out[i] = math.atan2(y[i], x[i])


@njit(cache=True, nogil=True)
def power(x, y, out):
    for i in range(len(x)):
        out[i] = math.pow(x[i], y[i])
