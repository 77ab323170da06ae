"""Smoothing as morphologists do it: MeshLab's HC Laplacian and Laplacian filters, and the
implicit fairing of MorphoTester and its normalized variant."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_vertices,
    edges,
    face_cross_products,
)
from ..numerics.linear import solve_symmetric
from ..presets import (
    SMOOTHING_METHODS,
    check_choice,
)
from .meshlab import PrepError, apply_filter, mesh_of, meshset_of


def smooth(
    mesh: Mesh,
    method: str = "hc_laplacian",
    iterations: int = 3,
    step: float | None = None,
    mu: float = -0.53,
) -> Mesh:
    """Smooth a mesh.

    Parameters
    ----------
    method :
        ``hc_laplacian``: MeshLab's HC Laplacian smoothing (the paper's MeshLab filter),
        applied `iterations` times.
        ``laplacian``: uniform-weight Laplacian, x <- x + step (mean of neighbours - x),
        step 0.6 by default, boundary vertices held fixed.
        ``laplacian_free_boundary``: the same with every vertex moving.
        ``cotangent_laplacian``: x <- x + step (cotangent-weighted mean of neighbours - x),
        boundary vertices held fixed.
        ``taubin``: MeshLab's Taubin lambda|mu smoothing (step is lambda, 0.5 by default).
        ``implicit_fairing``: implicit fairing exactly as MorphoTester 1.1.1 computes it:
        L[i, j] = cot alpha + cot beta over the edge's two opposite angles, L[i, i] = -sum,
        built once from the input; every vertex moves; each iteration solves
        (I - step L) x' = x (step 0.1 by default, one sparse LU factorization).
        ``implicit_fairing_normalized``: dnekit's earlier variant: the cotangent Laplacian
        normalized by its row sums, rebuilt each iteration, boundary held fixed.
        Which of these stands in for Avizo's proprietary "Smooth Surface" module is decided
        on evidence (docs/paper.md, "Avizo stand-in"); all of them are approximations of it.
    iterations : int
    """
    check_choice("smoothing method", method, SMOOTHING_METHODS)
    if iterations < 0:
        raise ParameterError(f"iterations must not be negative, got {iterations}")
    if step is not None and not (np.isfinite(step) and step > 0):
        raise ParameterError(f"the smoothing step must be a positive number, got {step}")
    if iterations == 0:
        return Mesh(mesh.vertices.copy(), mesh.faces.copy(), None, mesh.path)
    if method in ("laplacian", "laplacian_free_boundary", "cotangent_laplacian"):
        weights = (
            _cotangent_weights_of(mesh, mesh.vertices, method)
            if method == "cotangent_laplacian"
            else _adjacency(mesh)
        )
        fixed = method != "laplacian_free_boundary"
        return _explicit_laplacian(mesh, weights, iterations, 0.6 if step is None else step, fixed)
    if method == "implicit_fairing":
        return _implicit_fairing_morphotester(mesh, iterations, 0.1 if step is None else step)
    if method == "implicit_fairing_normalized":
        return _implicit_fairing_normalized(mesh, iterations, 0.1 if step is None else step)
    meshset = meshset_of(mesh)
    if method == "hc_laplacian":
        for _ in range(iterations):
            apply_filter(meshset, mesh, "apply_coord_hc_laplacian_smoothing")
    else:
        apply_filter(
            meshset,
            mesh,
            "apply_coord_taubin_smoothing",
            lambda_=0.5 if step is None else step,
            mu=mu,
            stepsmoothnum=iterations,
        )
    return _finite(
        Mesh(mesh_of(meshset, mesh).vertices, mesh.faces.copy(), None, mesh.path), method
    )


def _finite(mesh: Mesh, method: str) -> Mesh:
    """The smoothed mesh, or an error when the operator diverged (a step too large)."""
    if not np.isfinite(mesh.vertices).all() or np.abs(mesh.vertices).max() > 1e30:
        raise PrepError(
            f"{method} smoothing diverged (coordinates became infinite or NaN): use a smaller step",
            mesh.path,
        )
    return mesh


def _adjacency(mesh: Mesh) -> sp.csr_matrix:
    """0/1 vertex adjacency: the weights of the uniform Laplacian."""
    pairs = edges(mesh.faces)
    n = mesh.n_vertices
    return sp.coo_matrix(
        (
            np.ones(2 * len(pairs)),
            (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]),
        ),
        shape=(n, n),
    ).tocsr()


def _explicit_laplacian(
    mesh: Mesh, weights: sp.csr_matrix, iterations: int, step: float, fixed_boundary: bool
) -> Mesh:
    """x <- x + step (weighted mean of the neighbours - x), `iterations` times; the weights
    are taken once from the input mesh."""
    total = np.asarray(weights.sum(axis=1)).ravel()
    moving = total > 0
    if fixed_boundary:
        moving &= ~boundary_vertices(mesh.faces, mesh.n_vertices)
    mean_operator = sp.diags(np.where(moving, 1 / np.where(total != 0, total, 1), 0)) @ weights
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        vertices = np.where(
            moving[:, None], vertices + step * (mean_operator @ vertices - vertices), vertices
        )
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "Laplacian")


def cotangent_weights(vertices: np.ndarray, faces: np.ndarray) -> sp.csr_matrix:
    """Symmetric matrix of edge weights (cot alpha + cot beta) / 2."""
    n = len(vertices)
    rows, cols, values = [], [], []
    for k in range(3):
        i, j, o = faces[:, (k + 1) % 3], faces[:, (k + 2) % 3], faces[:, k]
        u, v = vertices[i] - vertices[o], vertices[j] - vertices[o]
        cot = (u * v).sum(1) / np.linalg.norm(np.cross(u, v), axis=1)
        rows += [i, j]
        cols += [j, i]
        values += [cot / 2, cot / 2]
    return sp.coo_matrix(
        (np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()


def _cotangent_weights_of(mesh: Mesh, vertices: np.ndarray, method: str) -> sp.csr_matrix:
    """`cotangent_weights`, or a clear error where a face of zero area (collinear corners,
    as raw scans have) leaves its angles' cotangents undefined."""
    flat = int((np.linalg.norm(face_cross_products(vertices, mesh.faces), axis=1) == 0).sum())
    if flat:
        raise PrepError(
            f"{method} needs every face to have an area (its cotangent weights); "
            f"{flat} faces have none: clean the mesh first (dnekit's cleaning "
            f"drops them)",
            mesh.path,
        )
    return cotangent_weights(vertices, mesh.faces)


def _implicit_fairing_morphotester(mesh: Mesh, iterations: int, step: float) -> Mesh:
    # MorphoTester adds, per face corner, the cotangents of both other corners' angles to
    # the two edges at that corner: an interior edge gets cot alpha + cot beta, unhalved.
    weights = 2 * _cotangent_weights_of(mesh, mesh.vertices, "implicit fairing")
    laplacian = weights - sp.diags(np.asarray(weights.sum(axis=1)).ravel())
    system = sp.eye(mesh.n_vertices) - step * laplacian
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        # Obtuse triangles give negative cotangents: not always positive definite.
        vertices = solve_symmetric(system, vertices, positive_definite=False)
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "implicit fairing")


def _implicit_fairing_normalized(mesh: Mesh, iterations: int, step: float) -> Mesh:
    n = mesh.n_vertices
    fixed = boundary_vertices(mesh.faces, n)
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        weights = _cotangent_weights_of(mesh, vertices, "implicit fairing")
        total = np.asarray(weights.sum(axis=1)).ravel()
        # A moving row, x_i - step (sum_j w_ij x_j / t_i - x_i) = x_old_i (t_i the row's
        # total weight, 1 where that is 0), times t_i: a symmetric system.
        total = np.where(total != 0, total, 1.0)
        system = sp.diags(total * (1 + step)) - step * weights
        vertices = solve_symmetric(
            system,
            total[:, None] * vertices,
            np.flatnonzero(fixed),
            vertices[fixed],
            positive_definite=False,
        )
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "implicit fairing")
