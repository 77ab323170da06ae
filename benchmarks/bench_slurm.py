"""The CI regression study through a real one-node SLURM cluster: wall time, with and without
job arrays, beside the same study run locally.

    ./run python benchmarks/bench_slurm.py            (root and apt, or SLURM installed)

Starts the cluster of tests/cluster/slurm_cluster.py (installing Debian's packages where
missing), runs `tests/workflow_small.yaml` with `--workflow-profile workflow/profiles/slurm`
once as one sbatch job per Snakemake job (`--slurm-array-jobs none`: no rule of that name)
and once as the profile has it (job arrays for the short per-specimen rules), checks
that both give the local run's tables byte for byte, and prints each job's time in SLURM
(start to end, from squeue) beside its own run time (Snakemake's benchmark files).
"""

from __future__ import annotations

import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "cluster"))
sys.path.insert(0, str(ROOT / "tests"))
from slurm_cluster import one_node_cluster  # noqa: E402
from test_slurm import CLUSTER_ARGUMENTS, PROFILE, tables  # noqa: E402

from test_workflow import copy_workflow  # noqa: E402


def run(folder: Path, environment: dict, *arguments: str) -> float:
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", *arguments],
        cwd=folder,
        env=environment,
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise SystemExit(f"snakemake failed in {folder}:\n{done.stderr[-3000:]}")
    return time.perf_counter() - start


def seconds(elapsed: str) -> int:
    """squeue's %M (elapsed: [days-][hours:]minutes:seconds) in seconds."""
    days, _, clock = elapsed.rpartition("-")
    parts = [int(part) for part in clock.split(":")]
    while len(parts) < 3:
        parts.insert(0, 0)
    return int(days or 0) * 86400 + parts[0] * 3600 + parts[1] * 60 + parts[2]


def job_times(cluster) -> dict[str, int]:
    """Every job (array tasks as `<job>_<task>`) the controller knows: its elapsed time."""
    out = cluster.command("squeue", "--noheader", "--states=all", "--format=%i|%M")
    return {
        jobid: seconds(elapsed) for jobid, elapsed in (line.split("|") for line in out.splitlines())
    }


def own_times(folder: Path) -> list[float]:
    found = []
    for path in (folder / "results" / "benchmarks").rglob("*.tsv"):
        with open(path) as stream:
            found.append(float(next(csv.DictReader(stream, delimiter="\t"))["s"]))
    return found


def main() -> None:
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        local = scratch / "local"
        local.mkdir()
        copy_workflow(local)
        local_wall = run(local, os.environ, "--cores", "2")
        print(f"local, --cores 2: {local_wall:.0f} s")
        with one_node_cluster() as cluster:
            print(f"cluster: node {cluster.node}, {os.cpu_count()} CPUs")
            for label, extra in (
                ("one sbatch job per Snakemake job", ["--slurm-array-jobs", "none"]),
                ("the profile's job arrays", []),
            ):
                folder = scratch / ("arrays" if not extra else "single")
                folder.mkdir()
                copy_workflow(folder)
                before = set(job_times(cluster))
                wall = run(
                    folder,
                    cluster.environment,
                    "--workflow-profile",
                    PROFILE,
                    *CLUSTER_ARGUMENTS,
                    *extra,
                )
                identical = tables(folder) == tables(local)
                in_slurm = [t for jobid, t in job_times(cluster).items() if jobid not in before]
                own = own_times(folder)
                print(
                    f"{label}: {wall:.0f} s wall, {len(in_slurm)} SLURM jobs "
                    f"(mean {sum(in_slurm) / len(in_slurm):.1f} s each from start to end; "
                    f"the {len(own)} benchmarked rules' own run time mean "
                    f"{sum(own) / len(own):.1f} s); tables identical to local: {identical}"
                )
                if not identical:
                    raise SystemExit("tables differ from the local run")


if __name__ == "__main__":
    main()
