"""Eigen-decompositions of symmetric 3 × 3 matrices by cyclic Jacobi rotations.

NumPy's `eigh` hands each matrix to LAPACK, whose inner products OpenBLAS computes with
kernels chosen for the processor (Haswell's, SkylakeX's, Zen's): the eigenvalues of the
same matrix then differ in the last bits between machines, and with them ariaDNE's
curvatures and the orientation of every crown (docs/testing.md, "The same tables on every
processor"). Jacobi's method needs only additions, products, quotients and square roots,
each rounded exactly as IEEE 754 prescribes, in an order fixed here: the same bits
everywhere. It is also as accurate as LAPACK for these matrices.

Each sweep rotates the pairs (0, 1), (0, 2), (1, 2) in turn; a rotation sets its
off-diagonal entry to zero, and one whose entry no longer changes either diagonal entry it
is compared with (after `QUIET_SWEEPS` sweeps) just sets it to zero. Sweeps continue until
every off-diagonal entry is zero (five or six for a covariance matrix). A rotation of an
entry that is already zero changes nothing, so a stack of matrices is rotated together
(`symmetric_eigen`, the NumPy reference) with the same result as each matrix alone (the
compiled `dnekit.kernels.eigen`, which ariaDNE uses; the two give the same bits, tested).

Examples
--------
>>> values, vectors = symmetric_eigen(np.array([[[2.0, 1, 0], [1, 2, 0], [0, 0, 5]]]))
>>> np.round(values, 12).tolist()
[[1.0, 3.0, 5.0]]
>>> np.round(np.abs(vectors[0][:, 0]), 12).tolist()   # the eigenvector of 1
[0.707106781187, 0.707106781187, 0.0]
"""

from __future__ import annotations

import numpy as np

# The pairs (p, q) of one sweep, and for each the third index r.
PAIRS = ((0, 1, 2), (0, 2, 1), (1, 2, 0))
# After this many sweeps an off-diagonal entry too small to change its diagonal entries
# (by 100 times itself) is set to zero without a rotation.
QUIET_SWEEPS = 3
# A matrix that needs more sweeps than this has entries that are not finite.
MAX_SWEEPS = 50


def _rotation(app, aqq, apq):
    """tan, cos and sin of the Jacobi rotation that zeroes apq (tan 0 where the angle is
    below what double precision resolves)."""
    with np.errstate(all="ignore"):
        theta = (aqq - app) / (2.0 * apq)
        t = np.copysign(1.0, theta) / (np.abs(theta) + np.sqrt(theta * theta + 1.0))
    t = np.where(np.isfinite(t), t, 0.0)
    c = 1.0 / np.sqrt(t * t + 1.0)
    return t, c, t * c


def symmetric_eigen(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and eigenvectors (columns) of a stack of symmetric 3 × 3
    matrices, as np.linalg.eigh returns them, by Jacobi rotations in a fixed order.

    Parameters
    ----------
    matrices : (n, 3, 3) float array; only the upper triangle is read

    Returns
    -------
    values : (n, 3), ascending (equal values in the order the rotations leave them)
    vectors : (n, 3, 3), vectors[i][:, k] the unit eigenvector of values[i, k]
    """
    matrices = np.asarray(matrices, dtype=np.float64)
    n = len(matrices)
    a = {(p, q): matrices[:, p, q].copy() for p in range(3) for q in range(p, 3)}
    v = np.zeros((n, 3, 3))
    v[:, [0, 1, 2], [0, 1, 2]] = 1.0

    def entry(p, q):
        return (min(p, q), max(p, q))

    for sweep in range(MAX_SWEEPS):
        if not any((a[p, q] != 0).any() for p, q, _ in PAIRS):
            break
        for p, q, r in PAIRS:
            app, aqq, apq = a[p, p], a[q, q], a[p, q]
            if sweep >= QUIET_SWEEPS:
                small = 100.0 * np.abs(apq)
                quiet = (np.abs(app) + small == np.abs(app)) & (np.abs(aqq) + small == np.abs(aqq))
                apq = a[p, q] = np.where(quiet, 0.0, apq)
            # Only where the entry is not zero: a rotation by tan 0 would change nothing
            # but the sign of a zero, which the compiled kernel, skipping it, keeps.
            turn = apq != 0
            t, c, s = _rotation(app, aqq, apq)
            a[p, p] = np.where(turn, app - t * apq, app)
            a[q, q] = np.where(turn, aqq + t * apq, aqq)
            a[p, q] = np.zeros(n)
            arp, arq = a[entry(r, p)], a[entry(r, q)]
            a[entry(r, p)] = np.where(turn, c * arp - s * arq, arp)
            a[entry(r, q)] = np.where(turn, s * arp + c * arq, arq)
            vp, vq = v[:, :, p].copy(), v[:, :, q].copy()
            turn = turn[:, None]
            v[:, :, p] = np.where(turn, c[:, None] * vp - s[:, None] * vq, vp)
            v[:, :, q] = np.where(turn, s[:, None] * vp + c[:, None] * vq, vq)
    values = np.column_stack([a[0, 0], a[1, 1], a[2, 2]])
    order = np.argsort(values, axis=1, kind="stable")
    rows = np.arange(n)[:, None]
    return values[rows, order], v[rows, :, order].transpose(0, 2, 1)


def eigen_decomposition(matrices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`symmetric_eigen`, by the compiled kernel where numba can be imported (the same
    bits, about ten times quicker than LAPACK's eigh on a stack), else by the NumPy
    reference."""
    try:
        from ..kernels.eigen import symmetric_eigen_stack
    except ImportError:
        return symmetric_eigen(matrices)
    matrices = np.ascontiguousarray(matrices, dtype=np.float64)
    values = np.empty((len(matrices), 3))
    vectors = np.empty((len(matrices), 3, 3))
    symmetric_eigen_stack(matrices, values, vectors, MAX_SWEEPS, QUIET_SWEEPS)
    return values, vectors
