"""What bounds geodesic and Euclidean ariaDNE: the pair work counted and each part timed.

Run from the repository root: ./run python benchmarks/roofline_ariadne.py

On `signdne_high` (20,000 faces) at the six default bandwidths it counts the Dijkstra's
settled vertices, edge relaxations and queue entries, and the pair-bandwidth terms of the
weights and moments, times each part alone on one thread (the Dijkstra balls without the
moments; the lane patches' distances without the moments; the weight and moment loops on
buffers of the same length), and sets their sum beside the whole engine on one and two
threads, with its lane patches and source by source, and the Euclidean engine beside it.
"""

from __future__ import annotations

import math
import time
from functools import partial
from pathlib import Path

import numpy as np
from numba import njit

from dnekit import DEFAULT_BANDWIDTHS, clean_mesh, kernels, load_mesh
from dnekit.mesh.distances import spatial_order
from dnekit.mesh.geometry import edge_graph
from dnekit.metrics.ariadne import ariadne, truncation_radius

MESH = Path(__file__).resolve().parents[1] / "tests" / "data" / "meshes" / "signdne_high.ply"


# Not cached: numba's cache of a function is keyed on its own file only, so a cached copy
# would keep calling the kernels as they were when it was compiled.
@njit
def _all_balls(indptr, indices, lengths, radius, width, radii, n):
    """Every vertex's Dijkstra ball; returns settled vertices, relaxations, pair terms."""
    n_buckets = int(radius / width) + 2
    (
        distance,
        entry_key,
        entry_vertex,
        entry_next,
        head,
        bucket_end,
        better_vertex,
        better_key,
        settled,
        settled_distance,
    ) = kernels.dijkstra.dijkstra_scratch(n, indptr, indices, n_buckets)
    n_settled = 0
    n_relaxed = 0
    n_terms = 0
    for source in range(n):
        count = kernels.dijkstra._ball_by_buckets(
            source,
            indptr,
            indices,
            lengths,
            radius,
            width,
            distance,
            head,
            entry_next,
            entry_vertex,
            entry_key,
            better_vertex,
            better_key,
            settled,
            settled_distance,
            bucket_end,
        )
        n_settled += count
        for t in range(count):
            v = settled[t]
            n_relaxed += indptr[v + 1] - indptr[v]
        for k in range(len(radii)):
            n_terms += bucket_end[min(int(radii[k] / width), n_buckets - 1)] - 1
    return n_settled, n_relaxed, n_terms


@njit
def _all_patches(vertices, indptr, indices, lengths, radius, width, n_bandwidths):
    """Every patch's lane distances (no moments); returns window entries and settled pairs."""
    n = len(vertices)
    scratch = kernels.dijkstra.dijkstra_scratch(
        n, indptr, indices, kernels.patches.patch_buckets(radius, width)
    )
    patch = kernels.patches.patch_scratch(n, n_bandwidths)
    window, d = patch.window, patch.d
    n_entries = 0
    n_pairs = 0
    for first in range(0, n, kernels.LANES):
        count = min(kernels.LANES, n - first)
        n_window, _ = kernels.patches._patch_distances(
            first, count, vertices, indptr, indices, lengths, radius, width, scratch, patch
        )
        if n_window < 0:
            continue  # left to the Dijkstras (none on signdne_high)
        n_entries += n_window * count
        for i in range(n_window):
            base = window[i] * kernels.LANES
            for k in range(kernels.LANES):
                n_pairs += d[base + k] <= radius
                d[base + k] = np.inf
    return n_entries, n_pairs


def main() -> None:
    clean = clean_mesh(load_mesh(MESH))
    order = spatial_order(clean.vertices)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    vertices = np.ascontiguousarray(clean.vertices[order])
    graph = edge_graph(vertices, rank[clean.faces])
    indptr, indices = graph.indptr.astype(np.uint32), graph.indices.astype(np.uint32)
    n = len(vertices)
    radii = np.array([truncation_radius(b, 1e-16) for b in DEFAULT_BANDWIDTHS]) * (1 + 1e-9)
    width = graph.data.min() * (1 - 1e-9)
    _all_balls(indptr, indices, graph.data, radii.max(), width, radii, 50)
    start = time.perf_counter()
    settled, relaxed, terms = _all_balls(indptr, indices, graph.data, radii.max(), width, radii, n)
    dijkstra = time.perf_counter() - start

    _all_patches(vertices, indptr, indices, graph.data, radii.max(), width, len(radii))
    start = time.perf_counter()
    entries, pairs = _all_patches(
        vertices, indptr, indices, graph.data, radii.max(), width, len(radii)
    )
    lanes = time.perf_counter() - start

    length = settled // n
    rng = np.random.default_rng(0)
    squared = rng.uniform(0, radii.max() ** 2, length)
    px, py, pz = rng.normal(size=(3, length)) * 0.1
    weights = np.empty(length)
    out = np.empty(10)
    for _ in range(3):
        kernels.vector._weights(squared, length, 100.0, math.log(1e-16), weights)
        kernels.vector._moments(weights, px, py, pz, length, out)
    repeats = 2000
    start = time.perf_counter()
    for _ in range(repeats):
        kernels.vector._weights(squared, length, 100.0, math.log(1e-16), weights)
    weight_ns = (time.perf_counter() - start) / (repeats * length) * 1e9
    start = time.perf_counter()
    for _ in range(repeats):
        kernels.vector._moments(weights, px, py, pz, length, out)
    moment_ns = (time.perf_counter() - start) / (repeats * length) * 1e9

    whole = {}
    lane_sums = kernels.geodesic_sums
    for patches in (True, False):
        # The source-by-source kernel stands in for the engine's default here.
        kernels.geodesic_sums = partial(lane_sums, patches=patches)
        for workers in (1, 2):
            ariadne(clean, DEFAULT_BANDWIDTHS, "geodesic", workers=workers)
            start = time.perf_counter()
            ariadne(clean, DEFAULT_BANDWIDTHS, "geodesic", workers=workers)
            whole[patches, workers] = time.perf_counter() - start
    kernels.geodesic_sums = lane_sums
    for workers in (1, 2):
        ariadne(clean, DEFAULT_BANDWIDTHS, "euclidean", workers=workers)
        start = time.perf_counter()
        ariadne(clean, DEFAULT_BANDWIDTHS, "euclidean", workers=workers)
        whole["euclidean", workers] = time.perf_counter() - start

    pair_work = terms * (weight_ns + moment_ns) * 1e-9
    print(f"signdne_high: {n:,} vertices, six bandwidths 0.02-0.12, geodesic")
    print(
        f"Dijkstra: {settled:.3e} settled vertices (ordered pairs within 6.07 x 0.12), "
        f"{relaxed:.3e} edge relaxations; {dijkstra:.2f} s on one thread = "
        f"{dijkstra / settled * 1e9:.1f} ns a settled vertex, "
        f"{dijkstra / relaxed * 1e9:.1f} ns a relaxation"
    )
    print(
        f"weights and moments: {terms:.3e} pair-bandwidth terms x ({weight_ns:.2f} + "
        f"{moment_ns:.2f}) ns = {pair_work:.2f} s on one thread"
    )
    print(
        f"lane patches ({kernels.LANES} sources each): {entries:.3e} window entries for "
        f"{pairs:.3e} pairs within the radius (the Dijkstras' settled vertices: "
        f"{settled:.3e}); {lanes:.2f} s on one thread = {lanes / pairs * 1e9:.1f} ns a pair, "
        f"{dijkstra / lanes:.1f}x faster than the Dijkstras"
    )
    print(
        f"sum of the parts, Dijkstras {dijkstra + pair_work:.2f} s, lane patches "
        f"{lanes + pair_work:.2f} s; the engine in process, lane patches: "
        f"{whole[True, 1]:.2f} s on one thread, {whole[True, 2]:.2f} s on two; source by "
        f"source: {whole[False, 1]:.2f} s on one thread, {whole[False, 2]:.2f} s on two"
    )
    print(
        f"Euclidean, the engine in process: {whole['euclidean', 1]:.2f} s on one thread, "
        f"{whole['euclidean', 2]:.2f} s on two"
    )


if __name__ == "__main__":
    main()
