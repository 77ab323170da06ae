"""The paper profile's cost per specimen, measured on two specimens and projected for 70,
optionally beside a baseline commit in the same run.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_paper_profile.py                    # this checkout (~5 min)
    ./run python benchmarks/bench_paper_profile.py --baseline COMMIT  # COMMIT first, then it
    ./run python benchmarks/bench_paper_profile.py --keep DIR         # keep the study folders

A copy of the workflow in a temporary folder runs the paper profile
(`workflow/profiles/paper`: 70 synthetic molars, every other specimen a re-meshing donor,
100 noisy copies) with `--cores 2`, but only as far as every per-specimen job of two
specimens (the first of two genera, so that the smoothing protocols run too) and the 70
prepared meshes their re-meshing needs. Each job's own wall time comes from its Snakemake
benchmark file; the per-specimen cost is the sum over one specimen's jobs, and the
projection is 70 of those over 2 cores. The jobs that run once per study (the sin-surfaces,
the smoothing series, tables and figures) are not in it: their cost is printed apart where
it was measured.

With `--baseline`, the commit is checked out (`git worktree`) and its profile runs with its
own package first on PYTHONPATH, beside this checkout's (its working tree as it is): each
job side by side, the speed-up, and whether every per-specimen table the two wrote is byte
for byte the same. This machine's speed drifts by more than the difference over the minutes
of one profile, so `--rounds 2` runs them in the order baseline, this, this, baseline and
takes each job's mean (about 17 minutes; `--rounds 4` goes on baseline, this, this,
baseline); each run's seconds a specimen are printed in the order run, with the speed-up of
each neighbouring pair, so that the drift shows. The last line is always this checkout's
projection in hours.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
PER_SPECIMEN_JOBS = (
    "prepare",
    "triangle_count",
    "remeshing",
    "noise",
    "smoothing",
    "diet",
    "eps_profile",
    "view",
)
WARM_UP = ROOT / "tests" / "data" / "meshes" / "molar_Tooth.ply"
SPECIMENS = 70
CORES = 2


TABLES = (
    "triangle_count",
    "remeshing",
    "remeshing_transfers",
    "noise",
    "smoothing",
    "diet",
    "eps_profile",
)


def copy_workflow(source: Path, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for part in ("Snakefile", "workflow", "config"):
        if (source / part).is_dir():
            shutil.copytree(source / part, folder / part, dirs_exist_ok=True)
        else:
            shutil.copy(source / part, folder / part)


def run_profile(source: Path, folder: Path) -> dict:
    """Run the two specimens' jobs of `source`'s paper profile (its workflow and package) in
    `folder`: the wall time, each job's seconds, the mean prepare job and the tables."""
    copy_workflow(source, folder)
    sys.path.insert(0, str(ROOT / "src"))
    from dnekit.study.synthetic import GENERA

    specimens = [f"{genus}_01" for genus in list(GENERA)[:2]]
    targets = [
        f"results/experiments/{job}/{specimen}.csv"
        for specimen in specimens
        for job in ("triangle_count", "remeshing", "noise", "smoothing", "diet", "eps_profile")
    ]
    targets += [f"results/views/{specimen}.html" for specimen in specimens]
    env = {**os.environ, "PYTHONPATH": str(source / "src")}
    start = time.perf_counter()
    with open(folder / "snakemake.log", "w") as log:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "snakemake",
                *targets,
                "--workflow-profile",
                "workflow/profiles/paper",
                "--cores",
                str(CORES),
            ],
            cwd=folder,
            env=env,
            check=True,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
    wall = time.perf_counter() - start

    def seconds_of(table: Path) -> float:
        return float(pd.read_csv(table, sep="\t")["s"].iloc[0])

    benchmarks = folder / "results" / "benchmarks"
    prepared = sorted((benchmarks / "prepare").glob("*.tsv"))
    return {
        "wall": wall,
        "specimens": specimens,
        "seconds": {
            (job, specimen): seconds_of(benchmarks / job / f"{specimen}.tsv")
            for job in PER_SPECIMEN_JOBS
            for specimen in specimens
        },
        "prepare": (len(prepared), sum(map(seconds_of, prepared)) / len(prepared)),
        "tables": {
            (job, specimen): (
                folder / "results" / "experiments" / job / f"{specimen}.csv"
            ).read_bytes()
            for job in TABLES
            for specimen in specimens
        },
    }


def mean_profile(runs: list[dict]) -> dict:
    """The runs' mean wall time and job seconds (their tables must agree: the first's)."""
    profile = dict(runs[0])
    profile["wall"] = sum(run["wall"] for run in runs) / len(runs)
    profile["seconds"] = {
        key: sum(run["seconds"][key] for run in runs) / len(runs) for key in runs[0]["seconds"]
    }
    if any(run["tables"] != runs[0]["tables"] for run in runs):
        raise SystemExit("the same code wrote different tables in two runs")
    return profile


def per_specimen(profile: dict) -> float:
    """The mean over the specimens of the sum of their jobs' seconds."""
    totals = [
        sum(profile["seconds"][job, s] for job in PER_SPECIMEN_JOBS) for s in profile["specimens"]
    ]
    return sum(totals) / len(totals)


def report(label: str, profile: dict) -> None:
    specimens = profile["specimens"]
    count, mean = profile["prepare"]
    print(f"{label}: the run {profile['wall'] / 60:.1f} min wall on {CORES} cores")
    print(f"  prepare: {count} specimens, mean {mean:.1f} s")
    print("  job" + "".join(f" | {s}" for s in specimens))
    for job in PER_SPECIMEN_JOBS:
        print(f"  {job}" + "".join(f" | {profile['seconds'][job, s]:.1f} s" for s in specimens))


def hours(seconds_per_specimen: float) -> float:
    return SPECIMENS * seconds_per_specimen / CORES / 3600


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline", help="a commit to measure first, in the same run")
    parser.add_argument("--keep", type=Path, help="run in this folder and keep it")
    parser.add_argument(
        "--rounds",
        type=int,
        default=1,
        help="with --baseline: this many runs of each, alternating (baseline, this, this, "
        "baseline, baseline, this, ...)",
    )
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"Python {platform.python_version()}"
    )
    folder = args.keep or Path(tempfile.mkdtemp(prefix="dnekit_paper_profile_"))
    folder.mkdir(parents=True, exist_ok=True)
    runs = {"baseline": [], "candidate": []}
    checkout = folder / "baseline_checkout"
    sources = {"baseline": checkout, "candidate": ROOT}
    order = ["candidate"]
    if args.baseline:
        pairs = [("baseline", "candidate"), ("candidate", "baseline")]
        order = [label for r in range(max(args.rounds, 1)) for label in pairs[r % 2]]
    try:
        if args.baseline:
            subprocess.run(
                ["git", "worktree", "add", "--detach", str(checkout), args.baseline],
                cwd=ROOT,
                check=True,
                capture_output=True,
            )
        for label in dict.fromkeys(order):  # each package's kernels compiled before timing
            subprocess.run(
                [sys.executable, "-m", "dnekit", "metrics", "--metrics", "all", str(WARM_UP)],
                env={**os.environ, "PYTHONPATH": str(sources[label] / "src")},
                check=True,
                capture_output=True,
            )
        for label in order:
            run_folder = folder / f"{label}_{len(runs[label]) + 1}"
            runs[label].append(run_profile(sources[label], run_folder))
            if args.keep is None:  # the tables are read: the study folders can go
                shutil.rmtree(run_folder, ignore_errors=True)
    finally:
        if args.baseline:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(folder / "baseline_checkout")],
                cwd=ROOT,
                capture_output=True,
            )
    profiles = {label: mean_profile(done) for label, done in runs.items() if done}
    for label, profile in profiles.items():
        report(f"{label} ({args.baseline})" if label == "baseline" else label, profile)
    new = profiles["candidate"]
    if "baseline" in profiles:
        old = profiles["baseline"]
        print("per job, summed over the specimens: baseline / this checkout (speed-up)")
        for job in PER_SPECIMEN_JOBS:
            before = sum(old["seconds"][job, s] for s in old["specimens"])
            after = sum(new["seconds"][job, s] for s in new["specimens"])
            print(f"  {job}: {before:.1f} / {after:.1f} s ({before / after:.2f}x)")
        same = [key for key in old["tables"] if old["tables"][key] == new["tables"].get(key)]
        differ = sorted(f"{job}/{s}" for job, s in old["tables"] if (job, s) not in same)
        print(f"byte-identical tables: {len(same)} of {len(old['tables'])}")
        print(f"differing: {', '.join(differ) or 'none'}")
        # The machine's speed drifts: each pair of neighbouring runs gives its own ratio.
        in_order = [runs[label][order[:k].count(label)] for k, label in enumerate(order)]
        print(
            "each run's seconds a specimen, in the order run: "
            + ", ".join(
                f"{label} {per_specimen(run):.0f}"
                for label, run in zip(order, in_order, strict=True)
            )
        )
        ratios = [
            per_specimen(in_order[k + (order[k] == "candidate")])
            / per_specimen(in_order[k + (order[k] == "baseline")])
            for k in range(0, len(order), 2)
        ]
        print(
            "speed-up of each pair of neighbouring runs: " + ", ".join(f"{r:.2f}x" for r in ratios)
        )
        speed_up = per_specimen(old) / per_specimen(new)
        print(
            f"baseline: per specimen {per_specimen(old):.0f} s, {hours(per_specimen(old)):.2f} h;"
            f" speed-up {speed_up:.2f}x (target >= 1.5x)"
        )
    print(
        f"per specimen {per_specimen(new) / 60:.1f} core-minutes; {SPECIMENS} specimens on "
        f"{CORES} cores: {hours(per_specimen(new)):.2f} h (target about 1 h)"
    )
    if args.keep is None:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
