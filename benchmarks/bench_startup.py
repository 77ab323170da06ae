"""What a user waits for before anything is measured, and a table of ten teeth: this tree
beside a baseline commit, in one run.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_startup.py --baseline REF [--rounds 7]

Each in a fresh process, alternately with the baseline's package and this tree's (the
baseline checked out with `git worktree`, its `src` first on PYTHONPATH; the runs in the
order A B B A ..., so that the machine's drift falls on both):

- `import dnekit` (python -c; the interpreter's own start, python -c pass, printed apart);
- `dnekit --help`;
- `dnekit metrics --metrics all --orient cervix` of the ten real teeth of tests/data
  (after one warm-up run of each, for numba's cache).

Printed: the median and the best of each, and the ratio of the medians.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from side_by_side import alternated, machine, sources

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "data" / "meshes"
TEETH = [
    "Cercocebus_atys_89373.ply",
    "Cercopithecus_mitis_452554.ply",
    "Colobus_guereza_1938-9-9-4.ply",
    "Theropithecus_gelada_1963-58.ply",
    "callicebus_ariadne.ply",
    "molar_Hills.ply",
    "molar_Tooth.ply",
    "signdne_high.ply",
    "signdne_low.ply",
    "signdne_normal.ply",
]
TASKS = {
    "import dnekit": ["-c", "import dnekit"],
    "dnekit --help": [
        "-c",
        "import sys; from dnekit.cli import run; sys.argv = ['dnekit', '--help']; run()",
    ],
    "metrics --metrics all, 10 teeth": [
        "-m",
        "dnekit.cli",
        "metrics",
        "--metrics",
        "all",
        "--orient",
        "cervix",
        "--",
        *(str(MESHES / name) for name in TEETH),
    ],
}


def seconds(source: Path, arguments: list[str]) -> float:
    env = {"PYTHONPATH": str(source / "src"), "PATH": "/usr/bin:/bin"}
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, *arguments], check=True, capture_output=True, env=env, cwd=source
    )
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline", required=True)
    parser.add_argument("--rounds", type=int, default=7)
    arguments = parser.parse_args()
    print(f"# {machine()}; baseline {arguments.baseline}")
    with (
        tempfile.TemporaryDirectory() as folder,
        sources(arguments.baseline, Path(folder)) as trees,
    ):
        for source in trees.values():  # warm-up: numba's cache, the files in the page cache
            for task in TASKS.values():
                seconds(source, task)
        bare = min(seconds(ROOT, ["-c", "pass"]) for _ in range(arguments.rounds))
        print(f"the interpreter's own start (python -c pass): {bare:.3f} s (included below)")
        for name, task in TASKS.items():
            rounds = arguments.rounds if "metrics" not in name else max(3, arguments.rounds // 2)
            results, _ = alternated(trees, functools.partial(seconds, arguments=task), rounds)
            medians = {label: statistics.median(times) for label, times in results.items()}
            shown = ", ".join(
                f"{label} median {medians[label]:.3f} s (best {min(results[label]):.3f})"
                for label in results
            )
            print(f"{name}: {shown}; this / baseline {medians['this'] / medians['baseline']:.2f}")


if __name__ == "__main__":
    main()
