"""The default study from scratch, this code beside a baseline commit, in one run.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_study.py                 # HEAD against HEAD~1
    ./run python benchmarks/bench_study.py --baseline REF  # against any commit

Each commit is checked out into a temporary folder (`git worktree`), and its default study
(`snakemake --cores 2`, config/config.yaml) runs there from scratch with that commit's own
package first on PYTHONPATH and this environment's libraries: the wall time, the peak
memory of the whole process tree (sampled every 0.2 s) and, after both, whether every table
of results/ is byte for byte the same (tables whose text names versions are compared
without their provenance line). The two studies run one after the other, baseline first, on
an otherwise idle machine.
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

import psutil

ROOT = Path(__file__).resolve().parents[1]


def run_study(commit: str, folder: Path) -> tuple[float, float]:
    """(seconds, peak MB) of the default study of `commit`, run in `folder`."""
    subprocess.run(
        ["git", "worktree", "add", "--detach", str(folder), commit],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    env = {**os.environ, "PYTHONPATH": str(folder / "src")}
    log = folder / "bench_study.log"  # a file, not a pipe: Snakemake writes a lot
    start = time.perf_counter()
    with open(log, "w") as stream:
        process = subprocess.Popen(
            [sys.executable, "-m", "snakemake", "--cores", "2"],
            cwd=folder,
            env=env,
            stdout=stream,
            stderr=subprocess.STDOUT,
        )
        parent, peak = psutil.Process(process.pid), 0
        while process.poll() is None:
            try:
                tree = [parent, *parent.children(recursive=True)]
                peak = max(peak, sum(p.memory_info().rss for p in tree if p.is_running()))
            except psutil.Error:
                pass
            time.sleep(0.2)
    seconds = time.perf_counter() - start
    if process.returncode != 0:
        raise SystemExit(f"{commit}: the study failed\n{log.read_text()[-3000:]}")
    return seconds, peak / 2**20


def tables(folder: Path) -> dict[str, bytes]:
    out = {}
    for path in sorted((folder / "results").glob("*.csv")) + [folder / "results/summary.md"]:
        text = path.read_bytes()
        if path.name == "summary.md":  # its provenance line names commits and versions
            text = b"\n".join(
                line for line in text.split(b"\n") if not line.startswith(b"Provenance:")
            )
        out[path.name] = text
    return out


def largest_difference(first: bytes, second: bytes) -> float:
    """The largest relative difference between two CSV tables' numbers (inf when their
    shapes or text columns differ)."""
    import io

    import numpy as np
    import pandas as pd

    a, b = pd.read_csv(io.BytesIO(first)), pd.read_csv(io.BytesIO(second))
    if a.shape != b.shape or list(a.columns) != list(b.columns):
        return float("inf")
    numbers = a.select_dtypes("number").columns
    if not a.drop(columns=numbers).equals(b.drop(columns=numbers)):
        return float("inf")
    x, y = a[numbers].to_numpy(float), b[numbers].to_numpy(float)
    scale = np.maximum(np.abs(x), np.abs(y))
    with np.errstate(invalid="ignore", divide="ignore"):
        relative = np.where(scale > 0, np.abs(x - y) / scale, 0.0)
    return float(np.nanmax(relative)) if relative.size else 0.0


def job_seconds(folder: Path) -> dict[str, float]:
    """Each rule's job seconds summed over its jobs (rules with a benchmark file)."""
    import pandas as pd

    totals = {}
    for rule in sorted((folder / "results" / "benchmarks").glob("*")):
        files = list(rule.glob("*.tsv"))
        totals[rule.name] = float(sum(pd.read_csv(f, sep="\t").s.iloc[0] for f in files))
    return totals


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline", default="HEAD~1")
    parser.add_argument("--candidate", default="HEAD")
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"Python {platform.python_version()}"
    )
    with tempfile.TemporaryDirectory(prefix="dnekit_bench_study_") as scratch:
        results, jobs = {}, {}
        try:
            for label, commit in (("baseline", args.baseline), ("candidate", args.candidate)):
                folder = Path(scratch) / label
                seconds, peak = run_study(commit, folder)
                results[label] = tables(folder)
                jobs[label] = job_seconds(folder)
                print(
                    f"{label} {commit}: {seconds:.0f} s ({seconds / 60:.2f} min), "
                    f"peak {peak:.0f} MB"
                )
        finally:
            for label in ("baseline", "candidate"):
                subprocess.run(
                    ["git", "worktree", "remove", "--force", str(Path(scratch) / label)],
                    cwd=ROOT,
                    capture_output=True,
                )
        print("job seconds by rule (sum over its jobs, Snakemake's benchmark files):")
        for rule in sorted(set(jobs["baseline"]) | set(jobs["candidate"])):
            print(
                f"  {rule}: {jobs['baseline'].get(rule, float('nan')):.1f} / "
                f"{jobs['candidate'].get(rule, float('nan')):.1f}"
            )
        base, new = results["baseline"], results["candidate"]
        same = sorted(name for name in base if base[name] == new.get(name))
        differ = sorted(name for name in base if name in new and base[name] != new[name])
        print(f"byte-identical tables: {len(same)} of {len(base)}")
        print(f"differing: {', '.join(differ) or 'none'}")
        for name in (n for n in differ if n.endswith(".csv")):
            difference = largest_difference(base[name], new[name])
            print(f"  {name}: largest relative difference {difference:.3g}")
        print(f"only in the candidate: {', '.join(sorted(set(new) - set(base))) or 'none'}")


if __name__ == "__main__":
    main()
