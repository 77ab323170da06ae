"""Time the mesh-preparation operators.

    ./run python benchmarks/bench_prep.py

Decimating a 128,000-face mesh to 2,000 faces should take at most 3 s (issue 4); the
smoothing operators, the Avizo stand-in and re-meshing by correspondence are timed too.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import dnekit
from dnekit.mesh.shapes import grid
from dnekit.prep import add_uniform_noise, decimate, hausdorff_distance, remesh, smooth
from dnekit.prep.correspondence import crown_map, transfer

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes"


def timed(label, function):
    start = time.perf_counter()
    result = function()
    print(f"{label}: {time.perf_counter() - start:.2f} s -> {result.n_faces:,} faces")
    return result


def prepared(path) -> dnekit.Mesh:
    """The mesh as the workflow prepares it: cleaned, in the file's units."""
    clean = dnekit.clean_mesh(dnekit.load_mesh(path), warn_components=False)
    return dnekit.Mesh(clean.vertices / clean.scale + clean.center, clean.faces)


def main() -> None:
    vertices, faces = grid(253)
    x, y = vertices[:, 0], vertices[:, 1]
    vertices[:, 2] = 0.15 * np.sin(9 * x) * np.cos(7 * y)
    big = dnekit.Mesh(vertices, faces)
    print(f"surface of {big.n_faces:,} faces")
    timed("quadric decimation to 2,000 faces (target <= 3 s)", lambda: decimate(big, 2000))
    timed("fast-simplification to 2,000 faces", lambda: decimate(big, 2000, "fast"))
    tooth = dnekit.load_mesh(MESHES / "signdne_high.ply")
    print(f"signdne_high: {tooth.n_faces:,} faces")
    for method in (
        "hc_laplacian",
        "laplacian",
        "taubin",
        "implicit_fairing",
        "implicit_fairing_normalized",
    ):
        timed(f"smooth {method}, 3 iterations", lambda m=method: smooth(tooth, m, 3))
    timed(
        "Avizo stand-in (Taubin 0.6 / -0.605), 100 iterations",
        lambda: smooth(tooth, "taubin", 100, 0.6, -0.605),
    )
    timed("uniform noise", lambda: add_uniform_noise(tooth, 0.003, seed=1))
    timed("isotropic remeshing", lambda: remesh(tooth, seed=1))
    target, donor = (
        prepared(MESHES / name)
        for name in ("callicebus_ariadne.ply", "Colobus_guereza_1938-9-9-4.ply")
    )
    print(f"correspondence: {donor.n_faces:,}-face donor onto a {target.n_faces:,}-face target")
    moved = timed(
        "correspondence re-meshing (both disk maps, alignment, transfer)",
        lambda: remesh(target, method="correspondence", donor=donor),
    )
    # In the workflow a specimen's map is made once for all its donors: the parts apart.
    start = time.perf_counter()
    target_map = crown_map(target)
    print(
        f"one crown map (stretch-minimizing disk map, locator, grid): "
        f"{time.perf_counter() - start:.2f} s"
    )
    donor_map = crown_map(donor, "donor")
    timed(
        "transfer between prepared crown maps (alignment, placement)",
        lambda: transfer(donor_map, target_map).mesh,
    )
    diagonal = np.linalg.norm(np.ptp(target.vertices, axis=0))
    for method in ("sampled", "meshlab"):
        start = time.perf_counter()
        distance = hausdorff_distance(target, moved, method)
        print(
            f"symmetric Hausdorff distance ({method}): {time.perf_counter() - start:.2f} s "
            f"-> {distance / diagonal:.4f} of the diagonal"
        )


if __name__ == "__main__":
    main()
