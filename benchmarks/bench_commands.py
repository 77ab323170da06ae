"""Whole commands on the shared 10,000-20,000-face teeth, this tree beside a baseline commit.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_commands.py --baseline REF [--repeats 5]

Each command (`dnekit ariadne` geodesic and Euclidean at the six default bandwidths, `dne`,
`rfi`, `opcr`, `slope`, `arc`, `metrics --metrics all --orient cervix`) runs on every given
mesh in a fresh process, alternately with this tree's package and the baseline's (checked
out with `git worktree`, its `src` first on PYTHONPATH), after one warm-up run of each
(numba's cache); printed: the best of `--repeats` for each, and the ratio.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "data" / "meshes"
DEFAULT_MESHES = ["signdne_high.ply", "molar_Tooth.ply", "Cercocebus_atys_89373.ply"]
BANDWIDTHS = ["-e", "0.02", "0.04", "0.06", "0.08", "0.1", "0.12"]
COMMANDS = {
    "ariadne geodesic, 6 bandwidths": ["ariadne", *BANDWIDTHS],
    "ariadne euclidean, 6 bandwidths": ["ariadne", "--distance", "euclidean", *BANDWIDTHS],
    "dne": ["dne"],
    "rfi": ["rfi"],
    "opcr": ["opcr"],
    "slope": ["slope"],
    "arc": ["arc"],
    "metrics --metrics all --orient cervix": ["metrics", "--metrics", "all", "--orient", "cervix"],
}


def seconds(command: list[str], env: dict) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=env)
    return time.perf_counter() - start


@contextmanager
def baseline_environment(ref: str) -> Iterator[dict]:
    """The environment of a process that imports the package of commit `ref` (checked out
    with `git worktree` for the duration, its `src` first on PYTHONPATH)."""
    with tempfile.TemporaryDirectory() as folder:
        tree = Path(folder) / "baseline"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(tree), ref],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        try:
            yield {**os.environ, "PYTHONPATH": str(tree / "src")}
        finally:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, capture_output=True
            )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("meshes", nargs="*", default=DEFAULT_MESHES)
    parser.add_argument("--baseline", required=True)
    parser.add_argument("--repeats", type=int, default=5)
    arguments = parser.parse_args()
    print(f"# {platform.node()} {platform.machine()}, {os.cpu_count()} cores")
    ours = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    with baseline_environment(arguments.baseline) as theirs:
        for name in arguments.meshes:
            mesh = str(MESHES / name)
            for label, command in COMMANDS.items():
                full = [sys.executable, "-m", "dnekit.cli", command[0], mesh, *command[1:]]
                times = {"ours": [], "baseline": []}
                for env in (ours, theirs):
                    seconds(full, env)
                for _ in range(arguments.repeats):
                    times["ours"].append(seconds(full, ours))
                    times["baseline"].append(seconds(full, theirs))
                best, base = min(times["ours"]), min(times["baseline"])
                print(
                    f"{name:28s} {label:40s} {best:6.2f} s, baseline {base:6.2f} s "
                    f"({best / base:.2f}x)",
                    flush=True,
                )


if __name__ == "__main__":
    main()
