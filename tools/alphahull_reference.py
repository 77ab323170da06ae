"""Reference values of molaR 6.0's alpha-hull footprint (issue 46, item 1): alphahull 2.5's
`ahull()` arcs at molaR's default alpha, molaR's stop ("alpha adjustment required") and
why, its RFI where it gives one, and `findA()`'s alpha, on the test meshes (as given and
mirrored) and constructed point sets (a ring, two clusters, repeated points, collinear runs,
a star, a random disc). Each case runs tools/alphahull_reference.R in its own R process, so
that a crash of R (interp's triangulation, on grid-like points) is recorded, not fatal.

    R_LIBS=... ./run python tools/alphahull_reference.py tests/data/alphahull [--points]

(--points: the constructed point sets only, their rows of results.tsv replaced.)

Writes OUT/results.tsv (case, what, value), OUT/arcs.tsv (every case's arcs, its name
first), OUT/points.tsv (the constructed point sets) and OUT/versions.txt.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tools" / "alphahull_reference.R"
MESHES = ROOT / "tests" / "data" / "meshes"


def point_sets() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(46)
    angle = np.linspace(0, 2 * np.pi, 90, endpoint=False)
    ring = np.column_stack([np.cos(angle), np.sin(angle)]) * 20
    ring = np.vstack([ring, ring * 0.8 + rng.normal(0, 0.05, ring.shape)])
    clusters = np.vstack([rng.normal(0, 1, (150, 2)), rng.normal([12, 0], 1, (150, 2))])
    repeated = rng.uniform(-5, 5, (200, 2))
    repeated = np.vstack([repeated, repeated[:30]])  # thirty points given twice
    runs = np.vstack(
        [np.column_stack([np.linspace(-5, 5, 40), np.full(40, y)]) for y in (-1.0, 0.0, 1.0)]
    )
    star_angle = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    radius = 6 + 3 * np.cos(5 * star_angle)
    star = (
        np.column_stack([np.cos(star_angle), np.sin(star_angle)])
        * (radius * rng.uniform(0.2, 1.0, 400))[:, None]
    )
    disc = rng.uniform(-1, 1, (4000, 2))
    disc = disc[np.hypot(disc[:, 0], disc[:, 1]) < 1] * 3
    return {
        "ring": ring,
        "two_clusters": clusters,
        "repeated_points": repeated,
        "collinear_runs": runs,
        "star": star,
        "random_disc": disc,
    }


def mirrored(path: Path, target: Path) -> None:
    from dnekit.mesh.core import Mesh
    from dnekit.mesh.formats import load_mesh, save_ply

    mesh = load_mesh(path)
    save_ply(target, Mesh(mesh.vertices * [-1, 1, 1], mesh.faces[:, ::-1]))


def run_case(kind: str, source: Path, prefix: Path) -> list[tuple[str, str]]:
    try:
        done = subprocess.run(
            ["Rscript", str(SCRIPT), kind, str(source), str(prefix)],
            capture_output=True,
            text=True,
            timeout=900,
        )
    except subprocess.TimeoutExpired:
        return [("error", "R ran past 15 minutes")]
    if done.returncode != 0:
        crashed = "segfault" in done.stderr or done.returncode < 0 or "caught" in done.stderr
        why = "R crashed (interp's triangulation)" if crashed else done.stderr.strip()[-200:]
        return [("error", why.replace("\t", " ").replace("\n", " "))]
    rows = Path(f"{prefix}.result.tsv").read_text().splitlines()[1:]
    return [tuple(row.split("\t", 1)) for row in rows]


def combined(out: Path) -> None:
    """OUT/arcs/*.tsv and OUT/points/*.tsv as one table each, the case's name first."""
    for part, key in (("arcs", "case"), ("points", "set")):
        folder = out / part
        lines = []
        for table in sorted(folder.glob("*.tsv")):
            header, *rows = table.read_text().splitlines()
            lines = lines or [f"{key}\t{header}"]
            lines += [f"{table.stem}\t{row}" for row in rows]
        (out / f"{part}.tsv").write_text("\n".join(lines) + "\n")
        shutil.rmtree(folder)


def main() -> None:
    out = Path(sys.argv[1])
    only_points = "--points" in sys.argv[2:]
    (out / "arcs").mkdir(parents=True, exist_ok=True)
    (out / "points").mkdir(parents=True, exist_ok=True)
    results = ["case\twhat\tvalue"]
    sets = point_sets()
    if only_points:  # the meshes' rows kept
        kept = (out / "results.tsv").read_text().splitlines()[1:]
        results += [row for row in kept if row.split("\t", 1)[0] not in sets]
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        cases = []
        for path in [] if only_points else sorted(MESHES.glob("*.ply")):
            cases.append((path.stem, "mesh", path))
            flipped = scratch / f"{path.stem}_mirrored.ply"
            mirrored(path, flipped)
            cases.append((flipped.stem, "mesh", flipped))
        for name, points in sets.items():
            table = out / "points" / f"{name}.tsv"
            lines = ["x\ty"] + [f"{x!r}\t{y!r}" for x, y in points.tolist()]
            table.write_text("\n".join(lines) + "\n")
            cases.append((name, "points", table))
        for name, kind, source in cases:
            prefix = scratch / name
            for what, value in run_case(kind, source, prefix):
                results.append(f"{name}\t{what}\t{value}")
            arcs = Path(f"{prefix}.arcs.tsv")
            if arcs.exists():
                shutil.copy(arcs, out / "arcs" / f"{name}.tsv")
            print(name, results[-1], flush=True)
    (out / "results.tsv").write_text("\n".join(results) + "\n")
    versions = subprocess.run(
        ["Rscript", "-e", 'cat(R.version.string, "\\n"); for (p in c("alphahull", "molaR", '
         '"interp", "Rvcg")) cat(p, as.character(packageVersion(p)), "\\n")'],
        capture_output=True, text=True,
    ).stdout  # fmt: skip
    (out / "versions.txt").write_text(versions)
    if not only_points:
        combined(out)


if __name__ == "__main__":
    main()
