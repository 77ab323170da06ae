"""A small workflow job from start to end (its imports, numba's kernels loaded, one
specimen's diet experiment: every metric of one mesh), this checkout beside a baseline
commit, alternating, in one run. Of the paper profile's eight jobs a specimen five are this
small, so what every job pays on starting counts.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_job_start.py --baseline COMMIT [--rounds 6]

A synthetic molar of 60,000 faces is prepared as the study prepares it (cleaned, MeshLab's
quadric to 10,000 faces) and written once; then each code runs, in a fresh Python process
(the commit checked out with `git worktree`, its package first on PYTHONPATH), what
`workflow/scripts/experiment.py` runs for rule diet: the same imports, the mesh read, the
experiment looked up and run. Printed: each process's wall time in the order run and the
mean of each code.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from side_by_side import ROOT, alternated, machine, sources

JOB = """
import snakemake.script  # what Snakemake's script preamble imports
from dnekit import load_mesh
from dnekit.study.experiments import Context, lookup
from dnekit.study.jobs import workflow_job
from dnekit.writing import write_csv
import warnings
warnings.simplefilter("ignore")
mesh = load_mesh({mesh!r})
context = Context(distance="geodesic", orient="cervix", seed=20190401,
                  bandwidths=(0.02, 0.04, 0.06, 0.08, 0.10, 0.12), donors={{}})
lookup("diet").run(mesh, "specimen", {{}}, context)
"""


def prepare(folder: Path) -> Path:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_fold_sweep import prepared
    from dnekit import load_mesh, save_ply
    from dnekit.study.synthetic import synthetic_sample

    sheet = Path(synthetic_sample(folder / "sample", 20190401, individuals=1))
    mesh = prepared(load_mesh(sorted(sheet.parent.glob("*.ply"))[0]))
    path = folder / "prepared.ply"
    save_ply(path, mesh)
    return path


def run(source: Path, mesh: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(source / "src")}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", JOB.format(mesh=str(mesh))], env=env, check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline")
    parser.add_argument("--rounds", type=int, default=6)
    arguments = parser.parse_args()
    print(machine())
    with tempfile.TemporaryDirectory(prefix="dnekit_job_start_") as scratch:
        scratch = Path(scratch)
        mesh = prepare(scratch)
        with sources(arguments.baseline, scratch) as labelled:
            for source in labelled.values():  # each code's kernels compiled first
                run(source, mesh)
            results, order = alternated(
                labelled, lambda source: run(source, mesh), arguments.rounds
            )
        print(
            "each process in the order run (s):",
            ", ".join(f"{label} {seconds:.2f}" for label, seconds in order),
        )
        for label, values in results.items():
            print(f"{label}: {sum(values) / len(values):.2f} s a job")


if __name__ == "__main__":
    main()
