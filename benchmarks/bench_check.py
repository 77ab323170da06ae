"""`dnekit check` and the study's check of every specimen, timed.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_check.py [--repeats 5] [--specimens 70] [--baseline REF]

Printed: the import of the command line (`import dnekit.cli` in a fresh process, best of
`--repeats`; with `--baseline`, beside commit REF's); `dnekit check` as a whole command (a
fresh process) on the shared 10,000-face tooth (best of `--repeats`) and on that tooth's
surface Loop-subdivided four times (2,047,744 faces, built once by
benchmarks/bench_engines.py's `subdivided`; one run, with its peak memory); then
`dnekit.study.sheet_check.check_specimens` of a sheet of `--specimens` distinct files (copies of
the shared teeth), with an empty cache (the study's first start) and with the cache it
wrote (every later start, and each cluster job).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "tests" / "data" / "meshes"
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_commands import baseline_environment  # noqa: E402
from bench_engines import subdivided  # noqa: E402


def import_seconds(environment: dict, repeats: int) -> float:
    """Best of `repeats` fresh processes importing the command line."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import dnekit.cli"], check=True, env=environment)
        times.append(time.perf_counter() - start)
    return min(times)


def whole_command(arguments: list[str]) -> tuple[float, float]:
    """Seconds and peak memory (MB) of `dnekit ARGUMENTS` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "dnekit.cli", *arguments], check=False, capture_output=True
    )
    elapsed = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return elapsed, max(peak, before) / 1024


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--specimens", type=int, default=70)
    parser.add_argument("--baseline")
    arguments = parser.parse_args()
    print(f"# {platform.node()} {platform.machine()}, {os.cpu_count()} cores")
    ours = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    line = f"import dnekit.cli: {import_seconds(ours, arguments.repeats):.2f} s"
    if arguments.baseline:
        with baseline_environment(arguments.baseline) as theirs:
            line += f", baseline {import_seconds(theirs, arguments.repeats):.2f} s"
    print(line)
    tooth = str(MESHES / "molar_Tooth.ply")
    whole_command(["check", tooth])  # warm the file cache
    best = min(whole_command(["check", tooth])[0] for _ in range(arguments.repeats))
    print(f"dnekit check, molar_Tooth (9,999 faces), whole command: {best:.2f} s")
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        big = subdivided(4, folder)
        seconds, peak = whole_command(["check", str(big)])
        print(f"dnekit check, 2,047,744 faces, whole command: {seconds:.1f} s, {peak:.0f} MB")

        import pandas as pd

        from dnekit.study.sheet_check import check_specimens

        sources = sorted(MESHES.glob("*.ply"))
        rows = []
        for k in range(arguments.specimens):
            copy = folder / f"specimen_{k:03d}.ply"
            shutil.copy(sources[k % len(sources)], copy)
            rows.append({"specimen_id": copy.stem, "path": str(copy)})
        sheet = pd.DataFrame(rows)
        cache = folder / "cache.tsv"
        for label in ("empty cache", "its cache"):
            start = time.perf_counter()
            checks = check_specimens(sheet, lambda specimen: {}, cache=cache)
            elapsed = time.perf_counter() - start
            print(
                f"the study's check of {len(checks)} specimens ({label}): {elapsed:.2f} s, "
                f"{(checks.problems != '').sum()} with problems"
            )


if __name__ == "__main__":
    main()
