"""The building blocks whose bits do not depend on the processor (docs/testing.md, "The same
tables on every processor"): the C library's functions on arrays (dnekit.numerics.libm), Jacobi
eigen-decompositions (dnekit.numerics.eigen), products summed in a fixed order and libigl's sparse
solves, each against the library computation it replaces."""

import math

import numpy as np
import pandas as pd
import pytest
import scipy.sparse as sp

from dnekit.mesh.geometry import dot, matrix_product, norm, rows_times
from dnekit.mesh.shapes import grid
from dnekit.numerics import libm
from dnekit.numerics.eigen import eigen_decomposition, symmetric_eigen
from dnekit.numerics.linear import solve_symmetric

SPECIAL = [0.0, -0.0, 1.0, -1.0, 2.0, -2.0, math.inf, -math.inf, math.nan, 1e-310, 709.9, -800.0]

ARGUMENTS = {
    "exp": lambda rng: (rng.uniform(-50, 50, 40_000),),
    "log": lambda rng: (rng.uniform(0, 10, 40_000),),
    "sin": lambda rng: (rng.uniform(-10, 10, 40_000),),
    "cos": lambda rng: (rng.uniform(-10, 10, 40_000),),
    "tan": lambda rng: (rng.uniform(-3, 3, 40_000),),
    "arccos": lambda rng: (rng.uniform(-1, 1, 40_000),),
    "arcsin": lambda rng: (rng.uniform(-1, 1, 40_000),),
    "arctan": lambda rng: (rng.uniform(-9, 9, 40_000),),
    "arctan2": lambda rng: (rng.uniform(-1, 1, 40_000), rng.uniform(-1, 1, 40_000)),
    "power": lambda rng: (rng.uniform(0, 3, 40_000), rng.uniform(-3, 3, 40_000)),
}
PYTHON = {"arccos": "acos", "arcsin": "asin", "arctan": "atan", "arctan2": "atan2", "power": "pow"}


@pytest.mark.parametrize("name", sorted(ARGUMENTS))
def test_libm_gives_the_c_librarys_bits_by_either_path(name, monkeypatch):
    rng = np.random.default_rng(1)
    arguments = ARGUMENTS[name](rng)
    arguments = tuple(np.concatenate([a, np.roll(SPECIAL, k)]) for k, a in enumerate(arguments))
    function = getattr(libm, name)
    monkeypatch.setattr(libm, "COMPILED_FROM", 10**12)
    monkeypatch.setattr(libm, "COMPILED_ALONE_FROM", 10**12)
    in_python = function(*arguments)
    monkeypatch.setattr(libm, "COMPILED_FROM", 0)
    monkeypatch.setattr(libm, "COMPILED_ALONE_FROM", 0)
    compiled = function(*arguments)
    assert compiled.tobytes() == in_python.tobytes()
    # Python's math is the C library's: away from its domain errors, element for element.
    reference = getattr(math, PYTHON.get(name, name))
    sample = [tuple(float(a[i]) for a in arguments) for i in range(0, 40_000, 97)]
    assert [reference(*values) for values in sample] == in_python[0:40_000:97].tolist()
    # NumPy's special values where math raises (NaN outside the domain, poles, overflow).
    with np.errstate(all="ignore"):
        numpy_values = getattr(np, name)(*(a[-len(SPECIAL) :] for a in arguments))
    np.testing.assert_array_equal(in_python[-len(SPECIAL) :], numpy_values)


def test_libm_keeps_shapes_and_scalars():
    assert libm.arccos(0.5) == math.acos(0.5) and isinstance(libm.arccos(0.5), float)
    grid_values = libm.arctan2(np.ones((3, 4)), np.arange(4.0))
    assert grid_values.shape == (3, 4) and grid_values[2, 1] == math.atan2(1, 1)


def random_symmetric(n, seed=0):
    a = np.random.default_rng(seed).normal(size=(n, 3, 3))
    return a + a.transpose(0, 2, 1)


def test_jacobi_eigen_decomposition_agrees_with_lapack_and_its_kernel_bit_for_bit():
    rng = np.random.default_rng(3)
    offsets = rng.normal(size=(3000, 40, 3)) * [1.0, 0.7, 1e-5]  # nearly flat neighbourhoods
    covariances = np.einsum("nki,nkj->nij", offsets, offsets) / 40
    special = np.zeros((4, 3, 3))
    special[1] = np.diag([3.0, 1.0, 2.0])
    special[2] = np.eye(3)
    special[3] = [[1, 1e-20, 0], [1e-20, 1, 0], [0, 0, 1]]
    for matrices in (random_symmetric(5000), covariances, special):
        values, vectors = symmetric_eigen(matrices)
        compiled_values, compiled_vectors = eigen_decomposition(matrices)
        assert values.tobytes() == compiled_values.tobytes()
        assert vectors.tobytes() == compiled_vectors.tobytes()
        lapack_values, _ = np.linalg.eigh(matrices)
        scale = np.abs(lapack_values).max(axis=1, keepdims=True) + 1e-300
        assert np.abs(values - lapack_values).max() <= 1e-14 * scale.max()
        assert (np.diff(values, axis=1) >= 0).all()
        residual = np.einsum("nij,njk->nik", matrices, vectors) - vectors * values[:, None, :]
        assert np.abs(residual).max() <= 1e-13 * scale.max()
        gram = np.einsum("nji,njk->nik", vectors, vectors)
        assert np.abs(gram - np.eye(3)).max() <= 1e-14


def test_fixed_order_products_equal_blas_products_to_rounding():
    rng = np.random.default_rng(4)
    rows, matrix = rng.normal(size=(1000, 3)), rng.normal(size=(5, 3))
    np.testing.assert_allclose(rows_times(rows, matrix), rows @ matrix.T, rtol=1e-13, atol=1e-13)
    square = rng.normal(size=(3, 3))
    np.testing.assert_allclose(matrix_product(matrix, square), matrix @ square, rtol=1e-13)
    assert dot(rows[:, 0], rows[:, 1]) == pytest.approx(float(rows[:, 0] @ rows[:, 1]), rel=1e-12)
    assert norm(rows[0]) == pytest.approx(float(np.linalg.norm(rows[0])), rel=1e-15)


def test_symmetric_solves_agree_with_superlu():
    vertices, faces = grid(30)
    from dnekit.mesh.geometry import boundary_vertices, edges

    pairs = edges(faces)
    n = len(vertices)
    adjacency = sp.coo_matrix(
        (
            np.ones(2 * len(pairs)),
            (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]),
        ),
        shape=(n, n),
    ).tocsr()
    laplacian = (sp.diags(np.asarray(adjacency.sum(axis=1)).ravel()) - adjacency).tocsc()
    rhs = np.random.default_rng(5).normal(size=(n, 2))
    fixed = np.flatnonzero(boundary_vertices(faces, n))
    free = np.setdiff1d(np.arange(n), fixed)
    values = rhs[fixed] * 3
    ours = solve_symmetric(laplacian, rhs, fixed, values)
    expected = np.zeros((n, 2))
    expected[fixed] = values
    expected[free] = sp.linalg.spsolve(
        laplacian[free][:, free], rhs[free] - laplacian[free][:, fixed] @ values
    )
    np.testing.assert_allclose(ours, expected, rtol=1e-12, atol=1e-12)
    assert (ours[fixed] == values).all()
    indefinite = sp.diags(np.r_[-2.0, np.full(n - 1, 3.0)]) + 0.1 * adjacency
    solution = solve_symmetric(indefinite, rhs, positive_definite=False)
    np.testing.assert_allclose(indefinite @ solution, rhs, rtol=1e-12, atol=1e-12)


def test_one_way_anova_is_statsmodels_anova():
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm

    from dnekit.study.tables import one_way_anova

    rng = np.random.default_rng(6)
    diets = np.repeat(["folivore", "frugivore", "hard_object", "insectivore"], [7, 5, 9, 3])
    values = rng.normal(size=len(diets)) + 0.8 * (diets == "frugivore")
    expected = anova_lm(
        smf.ols("value ~ C(diet)", data=pd.DataFrame({"diet": diets, "value": values})).fit()
    )
    ours = one_way_anova(values, diets)
    assert ours["F"] == pytest.approx(expected["F"].iloc[0], rel=1e-12)
    assert ours["p"] == pytest.approx(expected["PR(>F)"].iloc[0], rel=1e-12)
    assert (ours["df_between"], ours["df_within"]) == (3.0, 20.0)
