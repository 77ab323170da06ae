"""The page and the still map of a 10,000-face tooth: size and time.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_maps.py [--baseline REF] [MESH]

Times are whole commands (`dnekit view --js shared`, `dnekit map` at 300 dpi, each format),
best of 3 after one warm-up run (which compiles the ariaDNE kernels); the page's size is
without plotly.min.js, which the pages share. Targets (issue 26): a page within 1.5 MB, a
map within 5 s. With `--baseline REF` the page of that commit (checked out with `git
worktree`, its package first on PYTHONPATH) is measured in the same run.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MESH = ROOT / "tests" / "data" / "meshes" / "molar_Tooth.ply"


def best_of(command: list[str], repeats: int = 3, env: dict | None = None) -> float:
    subprocess.run(command, check=True, capture_output=True, env=env)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, env=env)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh", nargs="?", type=Path, default=MESH)
    parser.add_argument("--baseline", help="a commit whose page to measure beside")
    args = parser.parse_args()
    mesh = args.mesh
    print(
        f"machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"Python {platform.python_version()}; mesh {mesh.name}"
    )
    dnekit = [sys.executable, "-m", "dnekit.cli"]
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "tooth.html"
        seconds = best_of([*dnekit, "view", str(mesh), "-o", str(page), "--js", "shared"])
        print(f"dnekit view --js shared: {seconds:.2f} s, page {page.stat().st_size / 1e6:.2f} MB")
        if args.baseline:
            tree = Path(folder) / "baseline"
            subprocess.run(
                ["git", "worktree", "add", "--detach", str(tree), args.baseline],
                cwd=ROOT,
                check=True,
                capture_output=True,
            )
            try:
                env = {**os.environ, "PYTHONPATH": str(tree / "src")}
                old = Path(folder) / "old.html"
                seconds = best_of(
                    [*dnekit, "view", str(mesh), "-o", str(old), "--js", "shared"], env=env
                )
                print(
                    f"baseline {args.baseline} dnekit view --js shared: {seconds:.2f} s, "
                    f"page {old.stat().st_size / 1e6:.2f} MB"
                )
            finally:
                subprocess.run(
                    ["git", "worktree", "remove", "--force", str(tree)],
                    cwd=ROOT,
                    capture_output=True,
                )
        for suffix in (".png", ".svg", ".pdf"):
            still = Path(folder) / f"tooth{suffix}"
            seconds = best_of([*dnekit, "map", str(mesh), "-o", str(still), "--metric", "opc"])
            print(
                f"dnekit map {suffix} (300 dpi): {seconds:.2f} s, "
                f"{still.stat().st_size / 1e6:.2f} MB"
            )


if __name__ == "__main__":
    main()
