"""Euclidean ariaDNE: the direct engine against the Gauss transform, and the cost model.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_engines.py [--largest-direct VERTICES]

Builds the surfaces itself: the shared `signdne_normal` tooth Loop-subdivided 1 to 4 times
(MeshLab's filter; 32k, 128k, 512k and 2M faces) beside `signdne_high` (20k faces). On one
core, each engine alone at each default bandwidth (the direct engine only up to
`--largest-direct` vertices: beyond, it takes minutes) gives the seconds that
`dnekit.metrics.engine_costs` models; the constants are fitted by least squares and printed beside
those in the module, with the split `auto` makes at each size for the six default
bandwidths, and then, side by side, the direct engine, the transform and `auto` on the six
bandwidths together, with the largest relative difference in any vertex's curvature.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from dnekit.mesh.clean import clean_mesh  # noqa: E402
from dnekit.mesh.distances import spatial_order  # noqa: E402
from dnekit.mesh.formats import load_mesh  # noqa: E402
from dnekit.metrics import engine_costs  # noqa: E402
from dnekit.metrics.ariadne import DEFAULT_BANDWIDTHS, DEFAULT_TOLERANCE, _weighted_sums, ariadne  # noqa: E402
from dnekit.metrics.gauss_transform import padding  # noqa: E402

MESHES = ROOT / "tests" / "data" / "meshes"


def subdivided(levels: int, folder: Path) -> Path:
    """signdne_normal Loop-subdivided `levels` times (written once into `folder`)."""
    import pymeshlab

    path = folder / f"signdne_normal_loop{levels}.ply"
    if not path.exists():
        meshes = pymeshlab.MeshSet()
        meshes.load_new_mesh(str(MESHES / "signdne_normal.ply"))
        meshes.meshing_surface_subdivision_loop(
            iterations=levels, threshold=pymeshlab.PercentageValue(0)
        )
        meshes.save_current_mesh(str(path), binary=True)
    return path


def seconds(function, *arguments, **options) -> float:
    start = time.perf_counter()
    function(*arguments, **options)
    return time.perf_counter() - start


def sums_seconds(clean, bandwidth: float, engine: str) -> float:
    """Seconds of one engine's weighted sums alone (Euclidean, one core, default tolerance)."""
    return seconds(
        _weighted_sums,
        clean.vertices,
        clean.faces,
        [bandwidth],
        "euclidean",
        0.0,
        DEFAULT_TOLERANCE,
        None,
        1,
        engine,
    )


def geodesic_constant(paths: list[Path], largest: int) -> None:
    """The geodesic kernel's seconds per pair of the Euclidean ball (the model's measure of
    its work), one bandwidth at a time, fitted and printed."""
    work, took = [], []
    for path in paths:
        clean = clean_mesh(load_mesh(path))
        n = len(clean.vertices)
        if n > largest:
            continue
        vertices = clean.vertices[spatial_order(clean.vertices)]
        neighbours = engine_costs.neighbour_counts(
            vertices, [padding(b) for b in DEFAULT_BANDWIDTHS]
        )
        for k, bandwidth in enumerate(DEFAULT_BANDWIDTHS):
            seconds_ = seconds(ariadne, clean, bandwidth, "geodesic")
            work.append(n * 2 * neighbours[k])
            took.append(seconds_)
            print(
                f"{path.name:28s} {n:8d} vertices eps {bandwidth:.2f}: geodesic {seconds_:7.2f} s"
            )
    work, took = np.array(work), np.array(took)
    fitted = float(work @ took / (work @ work))
    print(
        f"GEODESIC_PAIR_SECONDS = {fitted:.3g}  ({engine_costs.GEODESIC_PAIR_SECONDS:.3g})\n",
        flush=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--largest-direct", type=int, default=70_000)
    parser.add_argument("--levels", type=int, default=4)
    parser.add_argument(
        "--geodesic-only",
        action="store_true",
        help="only the geodesic engine's constant (meshes up to --largest-direct vertices)",
    )
    arguments = parser.parse_args()
    print(f"# {platform.node()} {platform.machine()}, Python {platform.python_version()}, 1 core")
    folder = Path(tempfile.mkdtemp(prefix="dnekit-bench-engines-"))
    paths = [MESHES / "signdne_high.ply"] + [
        subdivided(levels, folder) for levels in range(1, arguments.levels + 1)
    ]
    # Compile the kernels once.
    warm = clean_mesh(load_mesh(MESHES / "signdne_low.ply"))
    ariadne(warm, 0.08, "euclidean", engine="direct")
    ariadne(warm, 0.08, "geodesic")
    geodesic_constant(paths, arguments.largest_direct)
    if arguments.geodesic_only:
        return
    direct_rows, transform_rows, meshes = [], [], []
    for path in paths:
        clean = clean_mesh(load_mesh(path))
        vertices = clean.vertices[spatial_order(clean.vertices)]
        n = len(vertices)
        extent = vertices.max(axis=0) - vertices.min(axis=0)
        meshes.append((path.name, clean, vertices, extent))
        neighbours = engine_costs.neighbour_counts(
            vertices, [padding(b) for b in DEFAULT_BANDWIDTHS]
        )
        for k, bandwidth in enumerate(DEFAULT_BANDWIDTHS):
            direct_text = "direct      --  "
            if n <= arguments.largest_direct:
                took = sums_seconds(clean, bandwidth, "direct")
                work = n * 2 * neighbours[k]
                direct_rows.append((path.name, n, bandwidth, work, took))
                direct_text = f"direct {took:7.2f} s"
            took = sums_seconds(clean, bandwidth, "nufft")
            spread, fft = engine_costs.transform_work(n, extent, [bandwidth])
            transform_rows.append((path.name, n, bandwidth, spread, fft, took))
            print(
                f"{path.name:28s} {n:8d} vertices eps {bandwidth:.2f}: "
                f"{direct_text}  nufft {took:7.2f} s",
                flush=True,
            )
    work = np.array([row[3] for row in direct_rows])
    took = np.array([row[4] for row in direct_rows])
    pair_seconds = float(work @ took / (work @ work))
    design = np.array([[row[3], row[4]] for row in transform_rows])
    took = np.array([row[5] for row in transform_rows])
    (spread_seconds, fft_seconds), *_ = np.linalg.lstsq(design, took, rcond=None)
    print("\n# fitted constants (in dnekit.metrics.engine_costs now)")
    print(f"DIRECT_PAIR_SECONDS = {pair_seconds:.3g}  ({engine_costs.DIRECT_PAIR_SECONDS:.3g})")
    print(f"SPREAD_SECONDS = {spread_seconds:.3g}  ({engine_costs.SPREAD_SECONDS:.3g})")
    print(f"FFT_SECONDS = {fft_seconds:.3g}  ({engine_costs.FFT_SECONDS:.3g})")

    print("\n# six default bandwidths together, 1 core: auto's split and each engine's time")
    for name, clean, vertices, _ in meshes:
        n = len(vertices)
        share = engine_costs.transform_share(vertices, list(DEFAULT_BANDWIDTHS))
        given = [DEFAULT_BANDWIDTHS[k] for k in share]
        line = f"{name:28s} {n:8d} vertices: auto gives nufft {given}"
        results = {}
        for engine in ("direct", "nufft", "auto"):
            if engine == "direct" and n > arguments.largest_direct:
                continue
            start = time.perf_counter()
            results[engine] = ariadne(clean, DEFAULT_BANDWIDTHS, "euclidean", engine=engine)
            line += f"; {engine} {time.perf_counter() - start:.2f} s"
        if "direct" in results:
            worst = max(
                float(np.max(np.abs(a.curvature - b.curvature) / np.abs(a.curvature)))
                for a, b in zip(results["direct"], results["nufft"], strict=True)
            )
            line += f"; largest curvature difference {worst:.1e}"
        print(line, flush=True)


if __name__ == "__main__":
    main()
