"""The compiled `dnekit.numerics.eigen.symmetric_eigen`: each matrix alone, by the same rotations
in the same order (the same bits as the NumPy reference, tested), without its arrays."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _rotate(a, v, p, q, r, quiet):
    """One Jacobi rotation of the pair (p, q) of the 3 × 3 matrix a (upper triangle used
    and kept) and of the columns p, q of v."""
    app = a[p, p]
    aqq = a[q, q]
    apq = a[p, q]
    if quiet:
        small = 100.0 * abs(apq)
        if abs(app) + small == abs(app) and abs(aqq) + small == abs(aqq):
            apq = 0.0
            a[p, q] = 0.0
    if apq == 0.0:
        return
    theta = (aqq - app) / (2.0 * apq)
    t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
    if not math.isfinite(t):
        t = 0.0
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    a[p, p] = app - t * apq
    a[q, q] = aqq + t * apq
    a[p, q] = 0.0
    rp0, rp1 = min(r, p), max(r, p)
    rq0, rq1 = min(r, q), max(r, q)
    arp = a[rp0, rp1]
    arq = a[rq0, rq1]
    a[rp0, rp1] = c * arp - s * arq
    a[rq0, rq1] = s * arp + c * arq
    for k in range(3):
        vp = v[k, p]
        vq = v[k, q]
        v[k, p] = c * vp - s * vq
        v[k, q] = s * vp + c * vq


@njit(cache=True, nogil=True)
def symmetric_eigen_stack(matrices, values, vectors, max_sweeps, quiet_sweeps):
    """values[i] (ascending) and vectors[i] (columns) of each symmetric matrices[i].

    The sweep counts are `dnekit.numerics.eigen`'s, passed in so that no kernel imports
    dnekit (the kernels are the bottom layer)."""
    a = np.empty((3, 3))
    v = np.empty((3, 3))
    diagonal = np.empty(3)
    order = np.empty(3, dtype=np.int64)
    for i in range(len(matrices)):
        for p in range(3):
            for q in range(3):
                a[p, q] = matrices[i, p, q]
                v[p, q] = 1.0 if p == q else 0.0
        for sweep in range(max_sweeps):
            if a[0, 1] == 0.0 and a[0, 2] == 0.0 and a[1, 2] == 0.0:
                break
            quiet = sweep >= quiet_sweeps
            _rotate(a, v, 0, 1, 2, quiet)
            _rotate(a, v, 0, 2, 1, quiet)
            _rotate(a, v, 1, 2, 0, quiet)
        for k in range(3):
            diagonal[k] = a[k, k]
            order[k] = k
        # A stable sort of three (insertion): equal values keep their order, as NumPy's
        # stable argsort does in the reference.
        for k in range(1, 3):
            j = k
            while j > 0 and diagonal[order[j - 1]] > diagonal[order[j]]:
                order[j - 1], order[j] = order[j], order[j - 1]
                j -= 1
        for k in range(3):
            values[i, k] = diagonal[order[k]]
            for row in range(3):
                vectors[i, row, k] = v[row, order[k]]
