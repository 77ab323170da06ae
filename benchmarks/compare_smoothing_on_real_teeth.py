"""Which smoothing operator stands in best for Avizo's "Smooth Surface", and what the paper's
smoothing protocols do to real teeth.

    ./run python benchmarks/compare_smoothing_on_real_teeth.py [--distance euclidean]

Avizo is proprietary, so its module cannot be run here. The paper reports what 20..200
iterations of it (lambda 0.6) did to an Ateles molar and what 100 iterations did to one molar
of each of 7 genera (Table 2). This script smooths every real tooth of tests/data/meshes
with each candidate operator for 20, 40, ..., 200 iterations and prints, per candidate, the
median over the teeth of ariaDNE (eps 0.08) and DNE (molaR defaults) divided by the raw
value, then a score: the distance of the 100-iteration medians from the paper's Table 2
means (ariaDNE 1.02, DNE 0.46). It also prints the range of DNE / raw after 3 iterations of
HC Laplacian and of MorphoTester's implicit fairing on the same teeth: the target range for
the synthetic molars' roughness (README, "Synthetic specimens").
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from dnekit import Mesh, clean_mesh, load_mesh
from dnekit.metrics.ariadne import ariadne
from dnekit.metrics.dne import dne
from dnekit.prep import smooth

MESHES = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes"
TEETH = (
    "Cercocebus_atys_89373.ply",
    "Cercopithecus_mitis_452554.ply",
    "Colobus_guereza_1938-9-9-4.ply",
    "Theropithecus_gelada_1963-58.ply",
    "callicebus_ariadne.ply",
    "molar_Tooth.ply",
    "signdne_normal.ply",
)
# name: (method, step lambda, mu); Avizo's default lambda is 0.6.
CANDIDATES = {
    "uniform Laplacian, boundary fixed": ("laplacian", 0.6, None),
    "uniform Laplacian, boundary free": ("laplacian_free_boundary", 0.6, None),
    "cotangent Laplacian, boundary fixed": ("cotangent_laplacian", 0.6, None),
    "Taubin 0.6 / -0.63 (MeshLab)": ("taubin", 0.6, -0.63),
    "Taubin 0.6 / -0.61 (MeshLab)": ("taubin", 0.6, -0.61),
    "Taubin 0.6 / -0.605 (MeshLab)": ("taubin", 0.6, -0.605),
}
ITERATIONS = tuple(range(20, 201, 20))
PAPER_AT_100 = {"ariadne": 1.02, "dne": 0.46}


def prepared(name: str) -> Mesh:
    """The tooth as the workflow prepares it: cleaned, in the file's units."""
    clean = clean_mesh(load_mesh(MESHES / name), warn_components=False)
    return Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=name)


def values(mesh: Mesh, distance: str) -> np.ndarray:
    (result,) = ariadne(mesh, 0.08, distance)
    return np.array([result.total, dne(mesh, preset="molar").dne])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--distance", default="euclidean", choices=("euclidean", "geodesic"))
    parser.add_argument("--only", help="run only the candidates whose name contains this")
    parser.add_argument(
        "--no-protocols", action="store_true", help="leave out the HC Laplacian and fairing ranges"
    )
    args = parser.parse_args()
    teeth = [prepared(name) for name in TEETH if (MESHES / name).is_file()]
    if not teeth:
        raise SystemExit(f"no shared teeth in {MESHES}")
    raw = np.array([values(tooth, args.distance) for tooth in teeth])
    print(f"{len(teeth)} real teeth, ariaDNE eps 0.08 ({args.distance}) and DNE (molaR)\n")
    print("| candidate | metric | " + " | ".join(map(str, ITERATIONS)) + " | score |")
    print("|---|---|" + "---|" * (len(ITERATIONS) + 1))
    only = [name for name in CANDIDATES if args.only is None or args.only in name]
    for label in only:
        method, step, mu = CANDIDATES[label]
        ratios = np.array(
            [
                [
                    values(smooth(tooth, method, count, step, mu=mu or -0.53), args.distance)
                    / raw[t]
                    for count in ITERATIONS
                ]
                for t, tooth in enumerate(teeth)
            ]
        )
        median = np.median(ratios, axis=0)  # (iterations, metric)
        at_100 = median[ITERATIONS.index(100)]
        score = abs(at_100[0] - PAPER_AT_100["ariadne"]) + abs(at_100[1] - PAPER_AT_100["dne"])
        for column, metric in enumerate(("ariadne", "dne")):
            cells = " | ".join(f"{value:.2f}" for value in median[:, column])
            print(f"| {label} | {metric} | {cells} | {score:.2f} |")
    print()
    for method in () if args.no_protocols else ("hc_laplacian", "implicit_fairing"):
        ratio = np.array(
            [
                values(smooth(tooth, method, 3), args.distance) / raw[t]
                for t, tooth in enumerate(teeth)
            ]
        )
        print(
            f"{method} x3: DNE / raw {ratio[:, 1].min():.3f} .. {ratio[:, 1].max():.3f}, "
            f"ariaDNE / raw {ratio[:, 0].min():.3f} .. {ratio[:, 0].max():.3f}"
        )


if __name__ == "__main__":
    main()
