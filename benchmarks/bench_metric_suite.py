"""Time every metric of the registry on a 10,000-face tooth, alone and as one command.

    ./run python benchmarks/bench_metric_suite.py [MESH]

Prints, for the tooth (molaR's Tooth by default), the in-process time of each metric of
`dnekit.metrics.METRICS` with the command line's default options (best of 5, after one
warm-up run), then the whole `dnekit metrics --metrics all` command on one core (`taskset
-c 0`, `--jobs 1`): its first run and the best of 3 later ones. The target of the metric
suite is at most 3 s for the command after its first run.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

from bench_ariadne import best_of
from dnekit import load_mesh
from dnekit.mesh.orient import cervix_orientation
from dnekit.metrics.registry import METRICS, defaults

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes"


def warm_best_of(function, repeats=5) -> float:
    """Best of `repeats` runs after one warm-up run."""
    function()
    return best_of(function, repeats)


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else MESHES / "molar_Tooth.ply"
    mesh = load_mesh(path)
    print(f"{path.name}: {mesh.n_faces} faces")
    upright = cervix_orientation(mesh).apply(mesh)
    print(f"{'cervix orientation':>24}: {warm_best_of(lambda: cervix_orientation(mesh)):.4f} s")
    total = 0.0
    for name, metric in METRICS.items():
        options = SimpleNamespace(
            **vars(defaults(metric)), bandwidth=[0.08], distance="geodesic", jobs=1
        )
        target = upright if metric.needs_orientation else mesh
        seconds = warm_best_of(lambda m=metric, t=target, o=options: m.columns(t, o))
        total += seconds
        print(f"{name:>24}: {seconds:.4f} s")
    print(f"{'all, in process':>24}: {total:.4f} s")

    command = [
        shutil.which("dnekit") or "dnekit",
        "metrics",
        str(path),
        "--metrics",
        "all",
        "--orient",
        "cervix",
        "--jobs",
        "1",
        "--output",
        "/tmp/bench_metric_suite.csv",
    ]
    if shutil.which("taskset"):
        command = ["taskset", "-c", "0", *command]
    runs = []
    for _ in range(4):
        start = time.perf_counter()
        subprocess.run(command, check=True, stderr=subprocess.DEVNULL)
        runs.append(time.perf_counter() - start)
    print(
        f"{'dnekit metrics --metrics all, one core':>24}: first {runs[0]:.2f} s, "
        f"then best of 3 {min(runs[1:]):.2f} s (target <= 3 s)"
    )


if __name__ == "__main__":
    main()
