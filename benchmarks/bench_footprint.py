"""RFI's covered-cell search: bounding-box candidates against an STRtree of the triangles.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_footprint.py [--levels 4]

On `signdne_normal` Loop-subdivided `--levels` times (4: 2,047,744 faces), the cells of the
plane cut along the outline are found as `dnekit.metrics.rfi` finds them; then points (the cells'
own, and more drawn in the footprint's box, for surfaces cut into more cells) are located
both ways: the candidates in each triangle's bounding box and the exact test on them
(`_covered_by_boxes`), and a query of an STRtree of every triangle. Printed for each
number of points: candidates a triangle, both times (one core), and whether they agree.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_engines import subdivided  # noqa: E402
from dnekit.mesh.formats import load_mesh  # noqa: E402
from dnekit.metrics import rfi  # noqa: E402


def unit_corners_and_cells(mesh):
    """The projected triangles and the outline's cells, in projected_area's unit frame."""
    import shapely

    signed = rfi._signed_projected_areas(mesh.vertices, mesh.faces)
    corners = mesh.vertices[mesh.faces][signed != 0][:, :, :2]
    centre = corners.reshape(-1, 2).mean(axis=0)
    extent = float(np.ptp(corners.reshape(-1, 2), axis=0).max())
    points = (mesh.vertices[:, :2] - centre) / extent
    edges = rfi.outline_edges(mesh.faces, signed)
    cut = shapely.unary_union(shapely.linestrings(points[edges]))
    cells = shapely.get_parts(shapely.polygonize(shapely.get_parts(cut)))
    return (corners - centre) / extent, shapely.point_on_surface(cells)


def located_by_boxes(corners, points):
    import shapely

    covered = rfi._covered_by_boxes(corners, shapely.get_coordinates(points))
    return None if covered is None else np.flatnonzero(covered)


def located_by_tree(corners, points):
    import shapely

    tree = shapely.STRtree(shapely.polygons(corners))
    return np.unique(tree.query(points, predicate="intersects")[0])


def main() -> None:
    import shapely

    parser = argparse.ArgumentParser()
    parser.add_argument("--levels", type=int, default=4)
    arguments = parser.parse_args()
    print(f"# {platform.node()} {platform.machine()}, Python {platform.python_version()}")
    mesh = load_mesh(subdivided(arguments.levels, Path(tempfile.mkdtemp())))
    corners, cells = unit_corners_and_cells(mesh)
    low, high = corners.reshape(-1, 2).min(axis=0), corners.reshape(-1, 2).max(axis=0)
    rng = np.random.default_rng(0)
    print(f"# {mesh.n_faces} faces, {len(cells)} cells")
    rfi.MAX_BOX_PAIRS_PER_TRIANGLE = np.inf
    for extra in (0, 5_000, 15_000, 30_000, 60_000):
        points = np.concatenate([cells, shapely.points(rng.uniform(low, high, (extra, 2)))])
        xy = shapely.get_coordinates(points)
        order = np.sort(xy[:, 0])
        lower, upper = corners.min(axis=1)[:, 0], corners.max(axis=1)[:, 0]
        candidates = np.searchsorted(order, upper, "right") - np.searchsorted(order, lower)
        start = time.perf_counter()
        boxes = located_by_boxes(corners, points)
        middle = time.perf_counter()
        tree = located_by_tree(corners, points)
        end = time.perf_counter()
        print(
            f"{len(points):7d} points, {candidates.mean():6.1f} candidates a triangle: "
            f"boxes {middle - start:5.2f} s, tree {end - middle:5.2f} s, "
            f"same {np.array_equal(boxes, tree)}",
            flush=True,
        )


if __name__ == "__main__":
    main()
