"""The re-meshing quality sweep of one specimen and the preparation protocols of one
specimen, at the default study's sizes, timed.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_fold_sweep.py [--faces 60000] [--donors 4] [--repeats 2]

The default study's settings (config/config.yaml): synthetic molars of `--faces` raw faces
prepared as the study prepares them (cleaned, MeshLab's quadric to 10,000 faces), the
specimen the first synthetic genus, `--donors` of the next genera's molars as its panel
donors, both disk maps, fold levels 0, 0.1, 0.3, 1 and 3 %, ariaDNE at 0.08 by geodesic
distance and every other metric; then the four protocols on the raw specimen, measured
likewise. Printed: the best of `--repeats` runs of each (the first warms numba's kernels and
is printed too), beside the re-meshing experiment's own transfers of the same donors (the
sweep's level 0 of the stretch map).
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
import warnings
from pathlib import Path

import pandas as pd

from dnekit import Mesh, clean_mesh, load_mesh
from dnekit.prep import decimate
from dnekit.study.experiments.perturbations import protocols
from dnekit.study.experiments.remeshing import correspondence_remeshing, remeshing_quality
from dnekit.study.synthetic import synthetic_sample

LEVELS = (0, 0.001, 0.003, 0.01, 0.03)
PROTOCOLS = ("shan2019", "morphotester_1.1.1", "devries2024", "morley_berthaume2023")


def prepared(mesh: Mesh) -> Mesh:
    clean = clean_mesh(mesh, warn_components=False)
    cleaned = Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=mesh.path)
    return decimate(cleaned, 10_000) if cleaned.n_faces > 10_000 else cleaned


def timed(function, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--faces", type=int, default=60_000)
    parser.add_argument("--donors", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=2)
    arguments = parser.parse_args()
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as folder:
        sheet = Path(synthetic_sample(folder, 20190401, individuals=1, n_faces=arguments.faces))
        table = pd.read_csv(sheet, sep="\t")
        raw = [load_mesh(sheet.parent / path) for path in table.path[: arguments.donors + 1]]
    meshes = [prepared(mesh) for mesh in raw]
    specimen, donors = meshes[0], dict(zip(table.specimen_id[1:], meshes[1:], strict=False))
    settings = ([0.08], "geodesic")
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; specimen {table.specimen_id[0]} ({specimen.n_faces} "
        f"faces), {len(donors)} donors, {len(LEVELS)} fold levels x 2 maps"
    )
    runs = {
        "re-meshing experiment (its transfers)": lambda: correspondence_remeshing(
            specimen, "s", donors, *settings
        ),
        "re-meshing quality sweep": lambda: remeshing_quality(
            specimen, "s", donors, ("stretch", "harmonic"), LEVELS, 1, *settings
        ),
        "preparation protocols (raw specimen)": lambda: protocols(
            raw[0], "s", PROTOCOLS, *settings
        ),
    }
    for name, run in runs.items():
        times = timed(run, arguments.repeats)
        print(f"{name}: best {min(times):.1f} s (runs: {', '.join(f'{t:.1f}' for t in times)})")


if __name__ == "__main__":
    main()
