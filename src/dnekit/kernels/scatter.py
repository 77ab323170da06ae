"""Sums into rows by index, element after element in the order given: np.add.at's
arithmetic (tested bit for bit against it), compiled. VCGlib adds each face's share to its
corners face after face in single precision, so the order of the additions is part of the
answer; np.add.at keeps it but takes about 40 ns an element on (n, 3) rows."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _add_at(out, index, values):
    for i in range(len(index)):
        row = index[i]
        for d in range(out.shape[1]):
            out[row, d] += values[i, d]


def add_at(out: np.ndarray, index: np.ndarray, values: np.ndarray) -> None:
    """out[index[i]] += values[i] for every i in turn, in out's precision (out and values
    of one dtype; out (n,) or (n, k), values (m,) or (m, k), index (m,))."""
    index = np.ascontiguousarray(index, dtype=np.int64)
    if len(index) and (index.min() < 0 or index.max() >= len(out)):
        raise IndexError(f"an index outside 0..{len(out) - 1}")
    if not out.flags.c_contiguous:
        raise ValueError("out must be C-contiguous (its rows are added into in place)")
    rows = out.reshape(len(out), -1)  # a view of out
    _add_at(rows, index, np.ascontiguousarray(values, dtype=out.dtype).reshape(len(index), -1))
