"""What molaR's alpha-hull footprint costs in dnekit (issue 46's targets: a 10,000-face tooth
≤ 50 ms, a 2-million-face scan ≤ 10 s; docs/performance.md).

    ./run python benchmarks/bench_alpha_hull.py [--rounds 5] [--levels 4] [--with-r]

`alpha_hull_footprint` (molaR's frame, alpha 0.075) of molaR's Tooth (9,999 faces) and of
signdne_normal Loop-subdivided `--levels` times (4: 2,047,744 faces), the median and best of
`--rounds` calls in one process; and `find_alpha` (molaR's findA) on the Tooth and on
signdne_high. `--with-r` times the baseline beside them, in the same run: molaR 6.0's own
`RFI()` and `RFI(findAlpha = TRUE)` on the Tooth, in R (its libraries in R_LIBS; the time of
the calls, not R's start).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_engines import subdivided  # noqa: E402
from side_by_side import machine, timed  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--levels", type=int, default=4)
    parser.add_argument("--with-r", action="store_true")
    arguments = parser.parse_args()

    from dnekit.mesh.formats import load_mesh
    from dnekit.mesh.rvcg import rvcg_read
    from dnekit.metrics.rfi import alpha_hull_footprint, find_alpha, rfi

    meshes = ROOT / "tests" / "data" / "meshes"
    tooth = rvcg_read(load_mesh(meshes / "molar_Tooth.ply"))
    high = rvcg_read(load_mesh(meshes / "signdne_high.ply"))
    import tempfile

    scratch = Path(tempfile.mkdtemp(prefix="dnekit-alpha-hull-"))
    scan = load_mesh(subdivided(arguments.levels, scratch))

    def footprint(mesh):
        return lambda: alpha_hull_footprint(mesh.vertices)

    print(machine())
    print("| what | median s | best s |")
    print("|---|---|---|")
    cases = {
        f"footprint, molaR's Tooth ({tooth.n_faces:,} faces)": (footprint(tooth), arguments.rounds),
        f"footprint, signdne_normal subdivided ({scan.n_faces:,} faces)": (footprint(scan), 1),
        'RFI, molaR\'s Tooth (`rfi(mesh, "alpha_hull")`)': (
            lambda: rfi(tooth, "alpha_hull"),
            arguments.rounds,
        ),
        "find_alpha, molaR's Tooth": (lambda: find_alpha(tooth.vertices), 1),
        "find_alpha, signdne_high (20,000 faces)": (lambda: find_alpha(high.vertices), 1),
    }
    for name, (function, rounds) in cases.items():
        median, best = timed(function, rounds)
        print(f"| {name} | {median:.3f} | {best:.3f} |", flush=True)
    if arguments.with_r:
        for call in ("RFI(mesh)", "RFI(mesh, findAlpha = TRUE)"):
            seconds = molar_seconds(meshes / "molar_Tooth.ply", call, arguments.rounds)
            print(f"| molaR 6.0 `{call}`, molaR's Tooth (R) | {seconds:.3f} | |", flush=True)


def molar_seconds(path: Path, call: str, rounds: int) -> float:
    """The median time of `call` in R, on the mesh as molaR reads it (vcgPlyRead)."""
    import subprocess

    script = (
        "suppressMessages({library(molaR); library(Rvcg)});"
        f"mesh <- vcgPlyRead('{path}');"
        f"times <- sapply(1:{rounds}, function(i) system.time(invisible(capture.output("
        f"suppressWarnings({call}))))[['elapsed']]);"
        "cat(median(times))"
    )
    done = subprocess.run(["Rscript", "-e", script], capture_output=True, text=True, check=True)
    return float(done.stdout.strip().split()[-1])


if __name__ == "__main__":
    main()
