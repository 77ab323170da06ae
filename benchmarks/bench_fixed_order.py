"""The computations that give the same bits on every processor, beside the library calls
they replace, in one process.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_fixed_order.py [--repeats 5]

Printed, best of `--repeats`: the Jacobi eigen-decomposition of 3 x 3 matrices (the compiled
kernel and its NumPy reference) against LAPACK's `eigh`, on ariaDNE's own covariance
matrices of a 20,000-face tooth (six bandwidths) and on random symmetric matrices; the C
library's functions through `dnekit.numerics.libm` (Python's math, and the compiled loop) against
NumPy's SIMD ufuncs, per element; connected components by NumPy against scipy's; the disk
map's sparse solve by libigl against SuperLU.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "data" / "meshes"


def best(repeats: int, function, *arguments) -> float:
    """The least seconds of `repeats` calls of function(*arguments)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function(*arguments)
        times.append(time.perf_counter() - start)
    return min(times)


def covariances(path: Path) -> np.ndarray:
    """The weighted covariance matrices ariaDNE decomposes, every vertex and bandwidth."""
    from dnekit import clean_mesh, load_mesh
    from dnekit.metrics.ariadne import DEFAULT_BANDWIDTHS, _weighted_sums

    clean = clean_mesh(load_mesh(path))
    sums = _weighted_sums(
        clean.vertices, clean.faces, DEFAULT_BANDWIDTHS, "geodesic", 0.0, 1e-16, None, 2, "direct"
    )
    moments = sums[..., 4:] / sums[..., :1]
    xx, xy, xz, yy, yz, zz = np.moveaxis(moments.reshape(-1, 6), 1, 0)
    return np.stack(
        [np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1)], -2
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    repeats = parser.parse_args().repeats
    print(f"# {platform.node()} {platform.machine()}, {os.cpu_count()} cores")
    from dnekit.numerics import libm
    from dnekit.numerics.eigen import eigen_decomposition, symmetric_eigen

    rng = np.random.default_rng(0)
    random = rng.normal(size=(200_000, 3, 3))
    random = random + random.transpose(0, 2, 1)
    for label, matrices in (
        (
            "ariaDNE's covariances, signdne_high x 6 bandwidths",
            covariances(MESHES / "signdne_high.ply"),
        ),
        ("random symmetric", random),
    ):
        eigen_decomposition(matrices[:10])
        kernel = best(repeats, eigen_decomposition, matrices)
        reference = best(max(1, repeats // 2), symmetric_eigen, matrices)
        lapack = best(repeats, np.linalg.eigh, matrices)
        print(
            f"eigen-decomposition, {len(matrices):,} {label}: Jacobi kernel {kernel * 1e3:.0f} ms, "
            f"its NumPy reference {reference * 1e3:.0f} ms, LAPACK eigh {lapack * 1e3:.0f} ms"
        )
    values = rng.uniform(-1, 1, 1_000_000)
    for name in ("arccos", "arctan2", "exp"):
        ufunc, ours = getattr(np, name), getattr(libm, name)
        arguments = (values, values[::-1].copy()) if name == "arctan2" else (values,)
        saved = libm.COMPILED_FROM, libm.COMPILED_ALONE_FROM
        libm.COMPILED_FROM = libm.COMPILED_ALONE_FROM = 10**12
        python = best(max(1, repeats // 2), ours, *arguments)
        libm.COMPILED_FROM = libm.COMPILED_ALONE_FROM = 0
        ours(*arguments)
        compiled = best(repeats, ours, *arguments)
        libm.COMPILED_FROM, libm.COMPILED_ALONE_FROM = saved
        numpy_time = best(repeats, ufunc, *arguments)
        print(
            f"{name}, per element: Python's math {python * 1e3:.0f} ns, compiled loop "
            f"{compiled * 1e3:.1f} ns, NumPy {numpy_time * 1e3:.1f} ns"
        )
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    from dnekit import load_mesh
    from dnekit.mesh.geometry import component_labels, edges

    tooth = load_mesh(MESHES / "signdne_high.ply")
    pairs = edges(tooth.faces)
    n = tooth.n_vertices
    ours = best(repeats, component_labels, n, pairs[:, 0], pairs[:, 1])
    graph = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    theirs = best(repeats, connected_components, graph.tocsr())
    print(
        f"connected components of a 20,000-face tooth: NumPy {ours * 1e3:.1f} ms, "
        f"scipy {theirs * 1e3:.1f} ms (its import apart)"
    )
    # The disk map's system: interior vertices at the weighted mean of their neighbours.
    from scipy.sparse.linalg import spsolve

    from dnekit.mesh.geometry import boundary_vertices
    from dnekit.numerics.linear import solve_symmetric

    weights = rng.uniform(0.5, 2.0, n)
    adjacency = sp.coo_matrix(
        (
            np.ones(2 * len(pairs)),
            (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]),
        ),
        shape=(n, n),
    ).tocsr()
    weighted = adjacency @ sp.diags(weights)
    laplacian = (sp.diags(np.asarray(weighted.sum(axis=1)).ravel()) - weighted).tocsr()
    rim = np.flatnonzero(boundary_vertices(tooth.faces, n))
    inside = np.setdiff1d(np.arange(n), rim)
    circle = rng.normal(size=(len(rim), 2))

    def superlu():
        rhs = -laplacian[inside][:, rim] @ circle
        return spsolve(laplacian[inside][:, inside].tocsc(), rhs)

    symmetric = sp.diags((adjacency @ weights) / weights) - adjacency
    ours = best(
        repeats, solve_symmetric, symmetric, np.zeros((n, 2)), rim, weights[rim, None] * circle
    )
    theirs = best(repeats, superlu)
    print(
        f"the disk map's weighted Laplace system, 20,000-face tooth: libigl {ours * 1e3:.0f} ms, "
        f"SuperLU {theirs * 1e3:.0f} ms"
    )


if __name__ == "__main__":
    main()
