"""doolkit's concave footprint: concaveman's hull, compiled and readable, beside the exact
footprint and the convex hull, on a 10,000-face tooth and at raw-scan sizes.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_concave_hull.py [--levels 4] [--repeats 5] [--port PATH]

For `molar_Tooth` (9,999 faces) and `signdne_normal` Loop-subdivided 2 and `--levels`
times (127,984 and 2,047,744 faces at 4), read as Rvcg reads it: best-of `--repeats`
seconds of `doolkit_footprint(..., "concave")` (the compiled concaveman; its compilation
is loaded from numba's cache by a first call, not counted), of the readable Python
version (10,000 faces only), of the convex footprint and of dnekit's exact footprint
(`projected_area`), one core. `--port PATH` also measures the PyPI package concave_hull
(a C++ port of concaveman) installed at PATH, on the same rounded points, and prints its
area beside ours: the question is whether a well-kept port reproduces doolkit's numbers.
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
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_engines import subdivided  # noqa: E402
from dnekit.mesh.formats import load_mesh  # noqa: E402
from dnekit.mesh.rvcg import rvcg_read  # noqa: E402
from dnekit.metrics.concave_hull import concave_hull  # noqa: E402
from dnekit.metrics.polygons import jsonlite_rounded, polygon_area  # noqa: E402
from dnekit.metrics.rfi import doolkit_footprint, projected_area  # noqa: E402


def best(repeats: int, function, *arguments, **options) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function(*arguments, **options)
        times.append(time.perf_counter() - start)
    return min(times)


def rounded_points(vertices: np.ndarray) -> np.ndarray:
    points = vertices[:, :2]
    _, first = np.unique(points, axis=0, return_index=True)
    points = points[np.sort(first)]
    return jsonlite_rounded(points - points.min(axis=0))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--port", type=Path, default=None)
    arguments = parser.parse_args()
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    concave_hull(np.random.default_rng(0).random((100, 2)))  # numba's cache, loaded once
    with tempfile.TemporaryDirectory() as folder:
        paths = [ROOT / "tests/data/meshes/molar_Tooth.ply"]
        paths += [subdivided(level, Path(folder)) for level in sorted({2, arguments.levels})]
        for path in paths:
            mesh = rvcg_read(load_mesh(path, round_to_declared=True))
            small = len(mesh.faces) < 20_000
            repeats = arguments.repeats if small else max(1, arguments.repeats // 2)
            line = [f"{path.stem}: {len(mesh.faces)} faces, {mesh.n_vertices} vertices"]
            line.append(
                f"concave {best(repeats, doolkit_footprint, mesh.vertices, 'concave'):.3f} s"
            )
            if small:
                points = rounded_points(mesh.vertices)
                python = best(1, concave_hull, points, engine="python")
                line.append(f"concave (readable Python) {python:.3f} s")
            line.append(f"convex {best(repeats, doolkit_footprint, mesh.vertices, 'convex'):.3f} s")
            line.append(f"exact {best(repeats, projected_area, mesh.vertices, mesh.faces):.3f} s")
            if arguments.port is not None:
                sys.path.insert(0, str(arguments.port))
                import concave_hull as port

                points = rounded_points(mesh.vertices)
                ours = polygon_area(points[concave_hull(points)])
                seconds = best(repeats, port.concave_hull_indexes, points, concavity=2.0)
                ring = port.concave_hull_indexes(points, concavity=2.0, length_threshold=0.0)
                theirs = polygon_area(points[np.r_[ring, ring[:1]]])
                line.append(
                    f"port {seconds:.3f} s, area {theirs!r} against {ours!r} "
                    f"({abs(theirs - ours) / ours:.1e} relative)"
                )
            print("; ".join(line), flush=True)


if __name__ == "__main__":
    main()
