"""The paper profile's cost per specimen, measured on two specimens and projected for 70.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_paper_profile.py            # two specimens (~10 min)
    ./run python benchmarks/bench_paper_profile.py --keep DIR # keep the study folder

A copy of the workflow in a temporary folder runs the paper profile
(`workflow/profiles/paper`: 70 synthetic molars, every other specimen a re-meshing donor,
100 noisy copies) with `--cores 2`, but only as far as every per-specimen job of two
specimens (the first of two genera, so that the smoothing protocols run too) and the 70
prepared meshes their re-meshing needs. Each job's own wall time comes from its Snakemake
benchmark file; the per-specimen cost is the sum over one specimen's jobs, and the
projection is 70 of those over 2 cores. The jobs that run once per study (the sin-surfaces,
the smoothing series, tables and figures) are not in it: their cost is printed apart where
it was measured.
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
SPECIMENS = 70
CORES = 2


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--keep", type=Path, help="run in this folder and keep it")
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"Python {platform.python_version()}"
    )
    folder = args.keep or Path(tempfile.mkdtemp(prefix="dnekit_paper_profile_"))
    folder.mkdir(parents=True, exist_ok=True)
    for part in ("Snakefile", "workflow", "config"):
        source = ROOT / part
        if source.is_dir():
            shutil.copytree(source, folder / part, dirs_exist_ok=True)
        else:
            shutil.copy(source, folder / part)

    sys.path.insert(0, str(ROOT / "src"))
    from dnekit.synthetic import GENERA

    genera = list(GENERA)[:2]
    specimens = [f"{genus}_01" for genus in genera]
    targets = [
        f"results/experiments/{job}/{specimen}.csv"
        for specimen in specimens
        for job in ("triangle_count", "remeshing", "noise", "smoothing", "diet", "eps_profile")
    ]
    targets += [f"results/views/{specimen}.html" for specimen in specimens]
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
            check=True,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
    wall = time.perf_counter() - start
    print(f"the run: {wall / 60:.1f} min wall on {CORES} cores")

    seconds = {}
    for job in PER_SPECIMEN_JOBS:
        for specimen in specimens:
            table = folder / "results" / "benchmarks" / job / f"{specimen}.tsv"
            seconds[job, specimen] = float(pd.read_csv(table, sep="\t")["s"].iloc[0])
    prepared = sorted((folder / "results" / "benchmarks" / "prepare").glob("*.tsv"))
    prepare_mean = sum(float(pd.read_csv(p, sep="\t")["s"].iloc[0]) for p in prepared) / len(
        prepared
    )
    print(f"prepare: {len(prepared)} specimens, mean {prepare_mean:.1f} s")
    print("job" + "".join(f" | {s}" for s in specimens))
    for job in PER_SPECIMEN_JOBS:
        print(job + "".join(f" | {seconds[job, s]:.1f} s" for s in specimens))
    totals = [sum(seconds[job, s] for job in PER_SPECIMEN_JOBS) for s in specimens]
    per_specimen = sum(totals) / len(totals)
    print("total" + "".join(f" | {t:.0f} s" for t in totals))
    hours = SPECIMENS * per_specimen / CORES / 3600
    print(
        f"per specimen {per_specimen / 60:.1f} core-minutes; {SPECIMENS} specimens on "
        f"{CORES} cores: {hours:.2f} h (target <= 1.5 h)"
    )
    if args.keep is None:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
