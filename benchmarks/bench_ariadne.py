"""Time and memory of the ariaDNE engine, against the figures of issues 2 and 11.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_ariadne.py            # everything (about 15 minutes)
    ./run python benchmarks/bench_ariadne.py --quick    # without signDNE and the 128k mesh

signDNE (the published Python ariaDNE) is installed on demand with
`pip install signDNE` (the `bench` extra). The side-by-side run times, on the same
20,000-face tooth (`signdne_high`) and in the same run, `dnekit ariadne` at six bandwidths
(whole process, 2 threads: the first run with an empty numba cache, as after an install,
and the best of two warm runs) and signDNE's six single-bandwidth runs (one process), and
prints the ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import dnekit
from dnekit.mesh.shapes import grid

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes"
BANDWIDTHS = ["0.02", "0.04", "0.06", "0.08", "0.10", "0.12"]


def wall(command: list[str], environment: dict | None = None) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, env=environment)
    return time.perf_counter() - start


def best_of(function, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def heightfield(n_faces: int, path: Path) -> Path:
    """An open, bumpy tooth-sized surface with about n_faces triangles, written as PLY."""
    side = int(round((n_faces / 2) ** 0.5))
    vertices, faces = grid(side)
    x, y = vertices[:, 0], vertices[:, 1]
    vertices[:, 2] = 0.15 * np.sin(9 * x) * np.cos(7 * y) + 0.05 * np.sin(31 * x * y)
    dnekit.save_ply(path, dnekit.Mesh(vertices, faces))
    return path


def peak_memory_run(code: str, environment: dict | None = None) -> tuple[float, float]:
    """(seconds, peak resident MB) of a fresh Python process running `code`, from its start
    (imports included)."""
    probe = (
        "import resource, time, json\n"
        + code
        + "\nprint(json.dumps(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))"
    )
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", probe], check=True, capture_output=True, text=True, env=environment
    )
    seconds = time.perf_counter() - start
    return seconds, json.loads(done.stdout.strip().splitlines()[-1])


def signdne_six_runs(path: Path, distance: str) -> tuple[float, list[float]]:
    """Whole-process seconds of signDNE at the six bandwidths, one call each, and the totals."""
    code = (
        "import json, sys, trimesh\nfrom signDNE import signDNE\n"
        f"surface = trimesh.load({str(path)!r}, process=False)\n"
        f"totals = [signDNE(surface.copy(), bandwidth=b, distance_type={distance!r})[2] "
        f"for b in {[float(b) for b in BANDWIDTHS]}]\n"
        "print(json.dumps(totals))"
    )
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return time.perf_counter() - start, json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, "
        f"{len(os.sched_getaffinity(0))} cores, Python {platform.python_version()}"
    )

    high = MESHES / "signdne_high.ply"
    low = MESHES / "signdne_low.ply"
    dnekit_command = [sys.executable, "-m", "dnekit.cli", "ariadne", str(high), "-e", *BANDWIDTHS]
    ours = {}
    for distance in ("geodesic", "euclidean"):
        with tempfile.TemporaryDirectory() as empty_cache:
            first = wall(
                [*dnekit_command, "--distance", distance],
                {**os.environ, "NUMBA_CACHE_DIR": empty_cache},
            )
        ours[distance] = min(wall([*dnekit_command, "--distance", distance]) for _ in range(2))
        print(
            f"signdne_high (20,000 faces), 6 bandwidths, {distance}, whole process, 2 threads: "
            f"{ours[distance]:.2f} s warm, {first:.2f} s first run (compiling the kernels)"
        )

    mesh = dnekit.load_mesh(low)
    bandwidths = [float(b) for b in BANDWIDTHS]
    for distance in ("geodesic", "euclidean"):
        seconds = best_of(lambda d=distance: dnekit.ariadne(mesh, bandwidths, d))
        print(
            f"signdne_low ({mesh.n_faces:,} faces), 6 bandwidths, {distance}, in process: "
            f"{seconds:.3f} s (target <= 0.3 s)"
        )
    startup = min(wall([sys.executable, "-m", "dnekit.cli", "--version"]) for _ in range(3))
    print(f"start-up of the command (imports): {startup:.2f} s (target <= 1.5 s)")

    if args.quick:
        return

    big = heightfield(128_000, Path(tempfile.gettempdir()) / "dnekit_bench_128k.ply")
    n_faces = dnekit.load_mesh(big).n_faces
    for distance, target in (("euclidean", ""), ("geodesic", "; target <= 45 s, <= 1 GB")):
        seconds, megabytes = peak_memory_run(
            f"import dnekit\nm = dnekit.load_mesh({str(big)!r})\n"
            f"dnekit.ariadne(m, 0.08, {distance!r}, workers=2)"
        )
        print(
            f"{n_faces:,}-face surface, eps 0.08, {distance}, 2 threads, whole process: "
            f"{seconds:.1f} s, peak memory {megabytes:.0f} MB{target}"
        )

    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "signDNE"], check=True)
    clean = dnekit.clean_mesh(dnekit.load_mesh(high))
    for distance, label, target in (("geodesic", "Geodesic", 80), ("euclidean", "Euclidean", 150)):
        seconds, theirs = signdne_six_runs(high, label)
        values = [r.total for r in dnekit.ariadne(clean, bandwidths, distance, workers=2)]
        agreement = max(abs(a - b) / abs(b) for a, b in zip(values, theirs, strict=True))
        print(
            f"signDNE, {high.name}, six single-bandwidth runs, {distance}, whole process: "
            f"{seconds:.1f} s; dnekit {ours[distance]:.2f} s: {seconds / ours[distance]:.0f}x "
            f"(target >= {target}x; largest relative difference of the totals "
            f"{agreement:.1e})"
        )


if __name__ == "__main__":
    main()
