"""The C library's mathematical functions on arrays: the same bits on every processor.

NumPy picks, when it is imported, the code of its transcendental functions by the
processor: on one with AVX-512 it computes exp, log, arccos, arcsin, arctan, arctan2, tan
and power with Intel's SVML, elsewhere with the C library. The two differ in the last bit
for a few percent of arguments (arccos: 9 % of uniform draws in [0, 1]), and the study's
tables, written to 17 digits after decimations in which one bit can move an edge collapse,
then differ between two machines of the same kind (docs/testing.md, "The same tables on
every processor"). The functions here always call the C library's own (glibc's on Linux),
as NumPy does on a processor without AVX-512 and as Python's `math` does, with its results
for special values (NaN outside the domain, infinities at poles and on overflow).

Small arrays go through Python's `math` (nothing to compile or import); large ones through
a numba loop calling the same C functions, about three times quicker per element once
numba is loaded. The two give the same bits (tested).

Examples
--------
>>> arccos(np.array([1.0, 0.0, 2.0])).tolist()
[0.0, 1.5707963267948966, nan]
>>> float(arctan2(1.0, 1.0)) == math.atan2(1.0, 1.0)
True
"""

from __future__ import annotations

import math
import sys
from functools import cache

import numpy as np

# Elements from which the compiled loop is used where numba is loaded already (loading a
# loop from numba's cache costs about 6 ms once a process, Python's math 80-250 ns an
# element), and where it is not: numba's import (about 0.35 s) is worth it only for
# millions of elements.
COMPILED_FROM = 1_000
COMPILED_ALONE_FROM = 1_000_000

# name: (Python's math function, NumPy's ufunc for the special values, arguments)
_FUNCTIONS = {
    "exp": (math.exp, np.exp, 1),
    "log": (math.log, np.log, 1),
    "sin": (math.sin, np.sin, 1),
    "cos": (math.cos, np.cos, 1),
    "tan": (math.tan, np.tan, 1),
    "arccos": (math.acos, np.arccos, 1),
    "arcsin": (math.asin, np.arcsin, 1),
    "arctan": (math.atan, np.arctan, 1),
    "arctan2": (math.atan2, np.arctan2, 2),
    "power": (math.pow, np.power, 2),
}


def _in_python(name: str, arguments: list[np.ndarray]) -> np.ndarray:
    """Element by element through Python's math. Where math raises (a domain error, an
    overflow) the C function returns a special value (NaN, an infinity) that NumPy's ufunc
    returns too, on every processor: those elements keep NumPy's."""
    function, ufunc, _ = _FUNCTIONS[name]
    flat = [a.ravel().tolist() for a in arguments]
    try:
        return np.fromiter(map(function, *flat), np.float64, len(flat[0]))
    except (ValueError, OverflowError):
        pass
    with np.errstate(all="ignore"):
        out = ufunc(*arguments).astype(np.float64).ravel()
    for index, values in enumerate(zip(*flat, strict=True)):
        try:
            out[index] = function(*values)
        except (ValueError, OverflowError):
            pass
    return out


@cache
def _compiled(name: str):
    """The numba loop of one function (compiled once, cached on disk), or None where numba
    cannot be imported."""
    try:
        from ..kernels import libm as kernels
    except ImportError:
        return None
    return getattr(kernels, name)


def _apply(name: str, *values) -> np.ndarray | float:
    scalar = all(np.ndim(value) == 0 for value in values)
    arguments = np.broadcast_arrays(*(np.asarray(value, dtype=np.float64) for value in values))
    shape = arguments[0].shape
    size = arguments[0].size
    loaded = "numba" in sys.modules
    wanted = size >= COMPILED_ALONE_FROM or (loaded and size >= COMPILED_FROM)
    loop = _compiled(name) if wanted else None
    if loop is None:
        out = _in_python(name, arguments)
    else:
        out = np.empty(arguments[0].size)
        loop(*(np.ascontiguousarray(a).ravel() for a in arguments), out)
    # One NaN: the C library's and NumPy's differ in their sign bit.
    out[np.isnan(out)] = np.nan
    return float(out[0]) if scalar else out.reshape(shape)


def exp(x):
    """e**x, by the C library's exp."""
    return _apply("exp", x)


def log(x):
    """The natural logarithm, by the C library's log (NaN below 0, -inf at 0)."""
    return _apply("log", x)


def sin(x):
    """sin(x), x in radians, by the C library's sin."""
    return _apply("sin", x)


def cos(x):
    """cos(x), x in radians, by the C library's cos."""
    return _apply("cos", x)


def tan(x):
    """tan(x), x in radians, by the C library's tan."""
    return _apply("tan", x)


def arccos(x):
    """acos(x) in radians, 0 to pi, by the C library's acos (NaN outside [-1, 1])."""
    return _apply("arccos", x)


def arcsin(x):
    """asin(x) in radians, by the C library's asin (NaN outside [-1, 1])."""
    return _apply("arcsin", x)


def arctan(x):
    """atan(x) in radians, by the C library's atan."""
    return _apply("arctan", x)


def arctan2(y, x):
    """The angle of (x, y) in radians, -pi to pi, by the C library's atan2."""
    return _apply("arctan2", y, x)


def power(x, y):
    """x**y, by the C library's pow."""
    return _apply("power", x, y)
