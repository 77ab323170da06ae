"""R's numerical conventions that reference programs' values depend on.

R adds doubles in its `sum()` and `mean()` one after another in the C compiler's long
double (80-bit extended precision on x86-64 Linux, where NumPy's `longdouble` is the same
type), not pairwise as NumPy does: the last bits of a sum, and a test of it against a
threshold, follow that order."""

from __future__ import annotations

import numpy as np


def r_quantile(values: np.ndarray, probability: float) -> float:
    """R's `quantile(x, p)` (type 7) as R computes it: with h the fractional part of
    1 + (n - 1) p, (1 - h) x[lo] + h x[hi] (not NumPy's x[lo] + h (x[hi] - x[lo]), which can
    differ in the last bit), and x[lo] itself where h is 0 or x[hi] equals it.

    Examples
    --------
    >>> r_quantile(np.array([3.0, 1.0, 2.0, 10.0]), 0.5)
    2.5
    """
    ordered = np.sort(np.asarray(values, dtype=np.float64))
    index = 1 + max(len(ordered) - 1, 0) * probability
    low, high = int(np.floor(index)), int(np.ceil(index))
    value = float(ordered[low - 1])
    if index > low and ordered[high - 1] != value:
        fraction = index - low
        value = (1 - fraction) * value + fraction * float(ordered[high - 1])
    return value


def r_sum(values: np.ndarray) -> float:
    """R's `sum(x)` of doubles: added in order in long double, rounded to double at the end.

    Examples
    --------
    >>> r_sum(np.array([1e16, 1.0, -1e16]))     # NumPy's pairwise sum in double gives 0.0
    1.0
    """
    values = np.asarray(values, dtype=np.longdouble).ravel()
    return float(np.cumsum(values)[-1]) if len(values) else 0.0


def r_mean(values: np.ndarray) -> float:
    """R's `mean(x)` of doubles: the long double sum over n, then corrected by the mean of
    the residuals (R's second pass), rounded to double at the end.

    Examples
    --------
    >>> r_mean(np.array([1.0, 2.0, 4.0]))
    2.3333333333333335
    """
    values = np.asarray(values, dtype=np.longdouble).ravel()
    n = len(values)
    if n == 0:
        return float("nan")
    mean = np.cumsum(values)[-1] / n
    if np.isfinite(mean):
        mean += np.cumsum(values - mean)[-1] / n
    return float(mean)
