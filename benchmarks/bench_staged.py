"""Staged decimation of raw scans: how large the intermediate mesh must be.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_staged.py [--factors 2 4 8 16] [--levels 2] [--seeds 5]
        [MESH ...]

Each mesh (default: four of the shared teeth) is Loop-subdivided `--levels` times (MeshLab's
filter; 16 times the faces at 2 levels) to stand in for a raw scan, and a synthetic molar of
300,000 faces with its scan-like roughness is made (`--synthetic`, `dnekit.study.synthetic`);
each is decimated to 10,000 faces by MeshLab's quadric edge collapse alone (`--method
quadric`, the paper's MeshLab step) and by `--method staged` with each intermediate factor
(fast-simplification, border kept, to factor x 10,000 faces, then the quadric). Every
registered metric with its default preset (ariaDNE geodesic at the six default bandwidths)
is computed on each result; printed: the time of each decimation (one core) and the
largest relative differences of metrics from the quadric-only result. For scale, the same
for the quadric alone of the mesh moved by a uniform noise of 1e-5 of its size (0.1 um on a
10 mm tooth): how far MeshLab's own result moves under a change no scanner resolves.

That movement is also the yardstick: the quadric of the mesh moved by `--seeds` such noises
gives each metric's spread (the root mean square of their relative differences from the
quadric of the mesh as it is), and each result is printed as its differences in units of
that spread (z), the largest and the median over the metrics. A control (the quadric of
the mesh moved by one more noise, not among those) shows the z of a result that differs
from the quadric's only as much as the quadric differs from itself. With
`--scan` the 2,047,744-face surface of issue 24 (signdne_normal subdivided four times) is
decimated by the quadric alone and by staged with the default factor, timed side by side.
`--agg A ...` repeats the staged decimations with fast-simplification's aggressiveness at
each value (7, `prep.FAST_SIMPLIFICATION_AGG`, is its default; lower is slower).
"""

from __future__ import annotations

import argparse
import functools
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_engines import subdivided  # noqa: E402
from dnekit.mesh.core import Mesh  # noqa: E402
from dnekit.mesh.formats import load_mesh  # noqa: E402
from dnekit.metrics.ariadne import DEFAULT_BANDWIDTHS  # noqa: E402
from dnekit.metrics.registry import study_values  # noqa: E402
from dnekit.prep import decimate  # noqa: E402
from dnekit.prep import decimation as prep  # noqa: E402
from dnekit.presets import STAGED_INTERMEDIATE_FACTOR  # noqa: E402

MESHES = ROOT / "tests" / "data" / "meshes"
DEFAULT_MESHES = [
    "molar_Tooth.ply",
    "Cercocebus_atys_89373.ply",
    "callicebus_ariadne.ply",
    "signdne_normal.ply",
]
TARGET = 10_000


def loop_subdivided(path: Path, levels: int) -> Mesh:
    import pymeshlab

    meshes = pymeshlab.MeshSet()
    meshes.load_new_mesh(str(path))
    meshes.meshing_surface_subdivision_loop(
        iterations=levels, threshold=pymeshlab.PercentageValue(0)
    )
    mesh = meshes.current_mesh()
    return Mesh(mesh.vertex_matrix(), mesh.face_matrix(), None, str(path))


def timed(function, *arguments, **options):
    start = time.perf_counter()
    result = function(*arguments, **options)
    return result, time.perf_counter() - start


def metric_values(mesh: Mesh) -> dict[str, float]:
    return {
        f"{label}_{bandwidth:g}" if bandwidth == bandwidth else label: value
        for label, bandwidth, value in study_values(mesh, mesh, DEFAULT_BANDWIDTHS)
    }


def relative_differences(values: dict, reference: dict) -> dict[str, float]:
    return {
        name: abs(values[name] - expected) / abs(expected)
        for name, expected in reference.items()
        if np.isfinite(expected) and expected != 0
    }


def largest(differences: dict) -> tuple[float, str]:
    """The largest relative difference and the three largest, named."""
    ranked = sorted(((d, name) for name, d in differences.items()), reverse=True)
    return ranked[0][0], ", ".join(f"{name} {d:.1%}" for d, name in ranked[:3])


def quadric_of_moved(raw: Mesh, seed: int) -> dict[str, float]:
    """The metrics of the quadric of the mesh moved by a uniform noise of 1e-5 of its size."""
    size = np.ptp(raw.vertices, axis=0).max()
    noise = np.random.default_rng(seed).uniform(-1e-5, 1e-5, raw.vertices.shape) * size
    return metric_values(decimate(Mesh(raw.vertices + noise, raw.faces), TARGET, "quadric"))


def noise_spread(raw: Mesh, reference: dict, seeds: list[int]) -> dict[str, float]:
    """Each metric's root-mean-square relative difference from `reference` over the
    quadrics of the mesh moved by one noise per seed."""
    runs = [relative_differences(quadric_of_moved(raw, seed), reference) for seed in seeds]
    return {name: float(np.sqrt(np.mean([run[name] ** 2 for run in runs]))) for name in runs[0]}


def in_spreads(differences: dict, spread: dict) -> str:
    """'z largest 2.1 (arc), median 0.7': differences in units of the quadric's spread."""
    z = {name: d / spread[name] for name, d in differences.items() if spread.get(name, 0) > 0}
    worst = max(z, key=z.get)
    return f"z largest {z[worst]:.1f} ({worst}), median {np.median(list(z.values())):.1f}"


def staged_with(agg: float, raw: Mesh, factor: float) -> Mesh:
    """The staged decimation with fast-simplification's aggressiveness `agg`."""
    default = prep._fast_simplification
    prep._fast_simplification = functools.partial(default, agg=agg)
    try:
        return decimate(raw, TARGET, "staged", factor)
    finally:
        prep._fast_simplification = default


def synthetic_scan(n_faces: int) -> Mesh:
    from dnekit.study import synthetic

    params = synthetic.individual(
        synthetic.GENERA["synthetic_alouatta"][1], np.random.default_rng(3)
    )
    mesh = synthetic.synthetic_molar(params, n_faces, seed=1, roughness=synthetic.DEFAULT_ROUGHNESS)
    return Mesh(mesh.vertices, mesh.faces, None, f"synthetic molar ({n_faces} faces)")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("meshes", nargs="*", default=DEFAULT_MESHES)
    parser.add_argument("--factors", type=float, nargs="+", default=[2, 4, 8, 16])
    parser.add_argument("--levels", type=int, default=2)
    parser.add_argument("--scan", action="store_true")
    parser.add_argument("--synthetic", type=int, default=300_000)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--agg", type=float, nargs="+", default=[prep.FAST_SIMPLIFICATION_AGG])
    arguments = parser.parse_args()
    print(f"# {platform.node()} {platform.machine()}, Python {platform.python_version()}, 1 core")
    print(f"# decimation to {TARGET} faces; metric difference from MeshLab's quadric alone")
    worst_by_factor = {factor: 0.0 for factor in arguments.factors}
    raws = [loop_subdivided(MESHES / name, arguments.levels) for name in arguments.meshes]
    if arguments.synthetic:
        raws.append(synthetic_scan(arguments.synthetic))
    for raw in raws:
        name = Path(raw.path).name if raw.path else str(raw.path)
        reference_mesh, took = timed(decimate, raw, TARGET, "quadric")
        reference = metric_values(reference_mesh)
        print(f"{name} ({raw.n_faces} faces): quadric {took:.1f} s", flush=True)
        spread = noise_spread(raw, reference, list(range(1, arguments.seeds + 1)))
        control = relative_differences(quadric_of_moved(raw, 0), reference)
        _, which = largest(control)
        print(
            f"  quadric of the mesh moved by 1e-5 of its size: {which}; "
            f"{in_spreads(control, spread)}",
            flush=True,
        )
        for agg, factor in [(agg, factor) for agg in arguments.agg for factor in arguments.factors]:
            staged, took = timed(staged_with, agg, raw, factor)
            differences = relative_differences(metric_values(staged), reference)
            difference, which = largest(differences)
            if agg == prep.FAST_SIMPLIFICATION_AGG:
                worst_by_factor[factor] = max(worst_by_factor[factor], difference)
            between = int(factor * TARGET)
            print(
                f"  staged x{factor:g} ({between} faces between), agg {agg:g}: {took:.1f} s; "
                f"{which}; {in_spreads(differences, spread)}",
                flush=True,
            )
        fast, took = timed(decimate, raw, TARGET, "fast")
        differences = relative_differences(metric_values(fast), reference)
        _, which = largest(differences)
        print(f"  fast alone: {took:.1f} s; {which}; {in_spreads(differences, spread)}", flush=True)
    if prep.FAST_SIMPLIFICATION_AGG in arguments.agg:
        print(
            "# largest difference over the meshes, per factor (fast-simplification's default agg):"
        )
        for factor, worst in worst_by_factor.items():
            print(f"  x{factor:g}: {worst:.2%}")
    if arguments.scan:
        folder = Path(tempfile.mkdtemp(prefix="dnekit-bench-staged-"))
        scan = load_mesh(subdivided(4, folder))
        _, quadric_seconds = timed(decimate, scan, TARGET, "quadric")
        _, staged_seconds = timed(decimate, scan, TARGET, "staged")
        print(
            f"# {scan.n_faces} faces to {TARGET}: quadric {quadric_seconds:.1f} s, staged "
            f"(x{STAGED_INTERMEDIATE_FACTOR}) {staged_seconds:.1f} s"
        )


if __name__ == "__main__":
    main()
