"""Two of R's numerical conventions that reference programs' values depend on."""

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
