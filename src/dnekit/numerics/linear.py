"""Sparse symmetric linear systems, solved with the same bits on every processor.

scipy's sparse solvers (SuperLU behind spsolve and splu) call OpenBLAS on their dense
blocks, whose kernels are chosen by the processor: the same system's solution differs in
the last bits between machines, and with it every map and smoothed mesh built on it
(docs/testing.md, "The same tables on every processor"). libigl's `min_quad_with_fixed`
factors the system with Eigen's sparse Cholesky (LDLᵀ), compiled into the wheel: no
processor-dependent code. It is also quicker than SuperLU on these systems (a 10,000-vertex
disk map: 26-35 ms against 77-79 ms).

Examples
--------
>>> import scipy.sparse as sp
>>> A = sp.csc_matrix(np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]]))
>>> np.round(solve_symmetric(A, np.array([[1.0], [0.0], [1.0]])), 12).ravel().tolist()
[1.0, 1.0, 1.0]
>>> solve_symmetric(A, np.zeros((3, 1)), np.array([0, 2]), np.array([[1.0], [3.0]])).ravel()
array([1., 2., 3.])
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def solve_symmetric(
    matrix: sp.spmatrix,
    rhs: np.ndarray,
    fixed: np.ndarray | None = None,
    values: np.ndarray | None = None,
    positive_definite: bool = True,
) -> np.ndarray:
    """The solution x of ``matrix @ x = rhs`` on the rows not `fixed`, with x[fixed] =
    `values` (the fixed rows' own equations are left out).

    Parameters
    ----------
    matrix : (n, n) sparse, symmetric and non-singular on the free rows
    rhs : (n, k) float array (the fixed rows' entries are not used)
    fixed : indices of the rows whose values are given, or None
    values : (len(fixed), k) their values
    positive_definite : whether the matrix is positive definite on the free rows (Eigen's
        LDLᵀ factorization; otherwise its sparse LU)

    Returns
    -------
    (n, k) float array; x[fixed] is `values` exactly
    """
    import igl

    rhs = np.asarray(rhs, dtype=np.float64)
    n, k = rhs.shape
    fixed = np.zeros(0, dtype=np.int64) if fixed is None else np.asarray(fixed, dtype=np.int64)
    values = np.zeros((0, k)) if values is None else np.asarray(values, dtype=np.float64)
    # min 1/2 x^T A x - x^T b with x[fixed] given: A x = b on the other rows.
    solution = igl.min_quad_with_fixed(
        sp.csc_matrix(matrix, dtype=np.float64),
        np.ascontiguousarray(-rhs),
        fixed,
        np.ascontiguousarray(values.reshape(len(fixed), k)),
        sp.csc_matrix((0, n)),
        np.zeros((0, k)),
        positive_definite,
    )
    solution = np.array(solution, dtype=np.float64).reshape(n, k)
    solution[fixed] = values
    return solution
