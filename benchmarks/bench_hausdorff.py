"""The re-meshing's Hausdorff distances (a specimen against each donor's triangles carried
onto it), this checkout beside a baseline commit, alternating, in one run.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_hausdorff.py --baseline COMMIT [--donors 20] [--rounds 3]

A synthetic molar of 60,000 faces and `--donors` others (the paper profile's genera, the
study's seed) are prepared as the study prepares them (cleaned, MeshLab's quadric to
10,000 faces); each donor is carried onto the first (`correspondence.transfer`, as the
re-meshing experiment does). Each code then measures every transfer's symmetric Hausdorff
distance with the specimen's `SampledSurface` made once, as `measured_transfers` does, in
its own process (the commit checked out with `git worktree`, its package first on
PYTHONPATH), `--rounds` times each, alternating baseline and this checkout so that the
machine's drift falls on both. Printed: each run's milliseconds a transfer in the order
run, the mean of each, and whether the two gave the same distances bit for bit.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

from side_by_side import ROOT, alternated, machine, sources


def child(folder: Path, donors: int) -> None:
    """Measure the transfers in `folder` (made there first if missing) with the dnekit on
    sys.path; print ms a transfer and the SHA-256 of the distances."""
    import numpy as np

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_fold_sweep import prepared
    from dnekit import Mesh, load_mesh
    from dnekit.prep import SampledSurface, hausdorff_distance
    from dnekit.prep.correspondence import crown_map, transfer
    from dnekit.study.synthetic import synthetic_sample

    warnings.simplefilter("ignore")
    cache = folder / "transfers.npz"
    if not cache.exists():
        sheet = Path(synthetic_sample(folder / "sample", 20190401, individuals=3))
        paths = sorted((sheet.parent).glob("*.ply"))[: donors + 1]
        meshes = [prepared(load_mesh(path)) for path in paths]
        target = crown_map(meshes[0], "target")
        moved = [transfer(donor, target).mesh for donor in meshes[1:]]
        arrays = {"vertices": meshes[0].vertices, "faces": meshes[0].faces}
        for k, m in enumerate(moved):
            arrays[f"v{k}"], arrays[f"f{k}"] = m.vertices, m.faces
        np.savez(cache, **arrays)
    stored = np.load(cache)
    specimen = Mesh(stored["vertices"], stored["faces"])
    moved = [Mesh(stored[f"v{k}"], stored[f"f{k}"]) for k in range(donors)]
    hausdorff_distance(specimen, moved[0])  # numba's kernels loaded before timing
    start = time.perf_counter()
    surface = SampledSurface(specimen)
    distances = [hausdorff_distance(surface, m) for m in moved]
    elapsed = time.perf_counter() - start
    digest = hashlib.sha256(np.array(distances).tobytes()).hexdigest()[:16]
    print(f"{elapsed / len(moved) * 1e3:.1f} {digest}")


def run(source: Path, folder: Path, donors: int) -> tuple[float, str]:
    env = {**os.environ, "PYTHONPATH": str(source / "src")}
    out = subprocess.run(
        [sys.executable, __file__, "--child", str(folder), "--donors", str(donors)],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    return float(out[-2]), out[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=False)
    parser.add_argument("--donors", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    arguments = parser.parse_args()
    if arguments.child:
        child(arguments.child, arguments.donors)
        return
    print(machine())
    with tempfile.TemporaryDirectory(prefix="dnekit_hausdorff_") as scratch:
        scratch = Path(scratch)
        with sources(arguments.baseline, scratch) as labelled:
            for source in labelled.values():  # each code's kernels compiled, the inputs made
                run(source, scratch, arguments.donors)
            results, order = alternated(
                labelled, lambda source: run(source, scratch, arguments.donors), arguments.rounds
            )
        print(
            "each run in the order run (ms a transfer):",
            ", ".join(f"{label} {ms:.1f}" for label, (ms, _) in order),
        )
        for label, values in results.items():
            mean = sum(ms for ms, _ in values) / len(values)
            print(f"{label}: {mean:.1f} ms a transfer, distances {values[0][1]}")
        digests = {digest for values in results.values() for _, digest in values}
        print("the same distances bit for bit:", len(digests) == 1)


if __name__ == "__main__":
    main()
