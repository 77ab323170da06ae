"""What issue 46's new functions cost (docs/performance.md).

    ./run python benchmarks/bench_cuts_thickness.py [--rounds 5]

- enamel thickness (`dnekit.metrics.thickness.thickness`, doolkit's oedist) of two
  50,000-face surfaces (two concentric caps of a sphere, 0.1 apart), by the closest point
  and along the normals; beside it, doolkit's own Pongo pair (31k over 28k faces) as the
  files give it;
- a plane cut (`plane_cut`, molaR's meshClip) and the patches of 8 orientation bins
  (`patches_by_bins`, doolkit's poly.network) of a 50,000-face crown-like surface.

Each is the median and best of `--rounds` calls in one process, the surfaces made once.
With --with-r, the released doolkit's `oedist()` on the Pongo pair beside it (Rscript with
R_LIBS holding doolkit, as ../shared/reference/r-packages/README.md installs it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from side_by_side import machine, timed

ROOT = Path(__file__).resolve().parents[1]
DOOLKIT = ROOT / "tests" / "data" / "doolkit"


def cap(radius: float, rings: int, segments: int):
    """The upper cap of a sphere, 2 x rings x segments faces."""
    from dnekit.mesh.core import Mesh
    from dnekit.mesh.shapes import hemisphere

    V, F = hemisphere(rings, segments)
    return Mesh(V * radius, F)


R_OEDIST = """
suppressMessages({library(Rvcg); library(doolkit)})
read <- function(f) vcgImport(f, updateNormals = TRUE, clean = TRUE, silent = TRUE)
args <- commandArgs(trailingOnly = TRUE)
o <- read(args[1]); e <- read(args[2]); rounds <- as.integer(args[3])
for (ray in c(FALSE, TRUE)) {
  t <- system.time(for (i in seq_len(rounds)) doolkit::oedist(o, e, ray = ray))
  cat(sprintf("| doolkit oedist(ray = %s), Pongo pair, mean of %d | %.3f | |\\n", ray, rounds,
              t[["elapsed"]] / rounds))
}
"""


def doolkit_oedist(rounds: int) -> None:
    import subprocess
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".R", delete=False) as script:
        script.write(R_OEDIST)
    pair = [str(DOOLKIT / f"doolkit_Pongo_pygmaeus_SMF-1117_{p}_50k.ply") for p in ("EM", "DE")]
    done = subprocess.run(["Rscript", script.name, *pair, str(rounds)], capture_output=True,
                          text=True)  # fmt: skip
    print(done.stdout.strip() or f"(R: {done.stderr.strip()[-300:]})")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--with-r", action="store_true", help="doolkit's oedist beside it")
    arguments = parser.parse_args()
    rounds = arguments.rounds

    from dnekit.mesh.formats import load_mesh
    from dnekit.mesh.rvcg import rvcg_read
    from dnekit.metrics.networks import patches_by_bins
    from dnekit.metrics.thickness import thickness
    from dnekit.prep.cutting import plane_cut

    outer, inner = cap(1.1, 100, 250), cap(1.0, 100, 250)
    pongo = [rvcg_read(load_mesh(DOOLKIT / f"doolkit_Pongo_pygmaeus_SMF-1117_{p}_50k.ply"))
             for p in ("EM", "DE")]  # fmt: skip
    crown = outer
    print(machine())
    print(f"surfaces: {outer.n_faces} and {inner.n_faces} faces; Pongo {pongo[0].n_faces} "
          f"over {pongo[1].n_faces}")  # fmt: skip
    cases = {
        "thickness, closest point, 50k over 50k": lambda: thickness(outer, inner),
        "thickness, along normals, 50k over 50k": lambda: thickness(outer, inner, ray=True),
        "thickness, closest point, Pongo pair": lambda: thickness(*pongo),
        "thickness, along normals, Pongo pair": lambda: thickness(*pongo, ray=True),
        "plane cut at z = 0.5, 50k faces": lambda: plane_cut(crown, (0.0, 0.0, 1.0, -0.5)),
        "patches, 8 orientation bins, 50k faces": lambda: patches_by_bins(crown, "orientation", 8),
    }
    print("| what | median s | best s |")
    print("|---|---|---|")
    for name, function in cases.items():
        median, best = timed(function, rounds)
        print(f"| {name} | {median:.3f} | {best:.3f} |", flush=True)
    if arguments.with_r:
        doolkit_oedist(3)


if __name__ == "__main__":
    main()
