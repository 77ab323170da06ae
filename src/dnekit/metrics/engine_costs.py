"""Which Euclidean ariaDNE bandwidths the Gauss transform should take: a cost model.

The direct engine's work is its pairs: for each vertex, every vertex within the truncation
radius of the largest bandwidth is visited once and weighed once per bandwidth that reaches
it. The Gauss transform's work is its spreading (each vertex onto the grid and back, per
transform, the same for any bandwidth) plus the FFTs of its grids, which grow as 1 / eps^3.
So the direct engine wins on small meshes and fine bandwidths, the transform on large
meshes and wide bandwidths. `transform_share` splits the bandwidths where the model's total
is least: the finest ones (if any) to the direct engine, the rest to the transform.

The constants are seconds per unit of work measured on the development machine
(`benchmarks/bench_engines.py` fits them and prints the crossover they imply; the figures
are in docs/performance.md). Only their ratios decide the split, so a faster or slower
machine chooses alike.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..mesh.geometry import rows_times
from .gauss_transform import padding, transform_grids

# Seconds per pair visit of the direct Euclidean kernel (one core).
DIRECT_PAIR_SECONDS = 1.8e-9
# Seconds per pair visit of the geodesic kernel (one core), counting the pairs within the
# Euclidean ball (which holds the geodesic one): an upper bound of its work.
GEODESIC_PAIR_SECONDS = 1.0e-8
# Seconds per vertex and complex channel of one transform's spreading or interpolation.
SPREAD_SECONDS = 2.4e-6
# Seconds per fine-grid point and log2 of the fine grid's size, per complex channel.
FFT_SECONDS = 1.55e-9
# FINUFFT's fine grid is twice the modes per axis at tolerances below 1e-9.
UPSAMPLING = 2.0
# Vertices sampled to count neighbours within a radius, and distances computed at once.
SAMPLED_VERTICES = 64
COUNT_ENTRIES = 16_000_000
# Complex channels of each type-2 transform (ten real sums, two to a channel).
CHANNELS = 5


def neighbour_counts(vertices: np.ndarray, radii: Sequence[float]) -> np.ndarray:
    """Mean number of vertices within each radius of a vertex, from an even sample of them
    (vertices in spatial order make it an even sample of the surface). Distances to every
    vertex, a few sampled vertices at a time: no spatial index to build or import (importing
    scipy's k-d tree costs a fresh command more than the count itself on a study tooth)."""
    n = len(vertices)
    sample = vertices[np.linspace(0, n - 1, min(n, SAMPLED_VERTICES)).astype(np.int64)]
    # |x - c|^2 = |x|^2 - 2 x.c + |c|^2 (the rounding, about 1e-16 of the unit-area
    # surface's size squared, is nothing to a count), the products summed in a fixed order
    # (geometry.rows_times: a BLAS product's last bits, which can move a count and so the
    # engine chosen, depend on the processor).
    norms = np.einsum("ij,ij->i", vertices, vertices)
    counts = np.zeros(len(radii))
    at_once = max(1, COUNT_ENTRIES // max(n, 1))
    for start in range(0, len(sample), at_once):
        chunk = sample[start : start + at_once]
        squared = norms[None, :] - 2.0 * rows_times(chunk, vertices)
        squared += np.einsum("ij,ij->i", chunk, chunk)[:, None]
        for k, radius in enumerate(radii):
            counts[k] += np.count_nonzero(squared <= radius * radius)
    return counts / len(sample)


def direct_seconds(n: int, neighbours: np.ndarray, distance: str = "euclidean") -> float:
    """The direct engine for bandwidths whose radii hold these mean neighbour counts: the
    largest radius's candidates are visited, each bandwidth weighs its own."""
    if len(neighbours) == 0:
        return 0.0
    per_pair = GEODESIC_PAIR_SECONDS if distance == "geodesic" else DIRECT_PAIR_SECONDS
    return per_pair * n * (neighbours.max() + neighbours.sum())


def transform_work(n: int, extent: np.ndarray, bandwidths: Sequence[float]) -> tuple[float, float]:
    """The Gauss transform's units of work for these bandwidths (grouped as
    `gauss_transform` groups them): vertices spread or gathered, one per vertex and complex
    channel of each transform (the type-1 has one channel, each type-2 five), and FFT work,
    fine-grid points times log2 of the fine grid per channel."""
    spread = fft = 0.0
    for type1, members in transform_grids(extent, bandwidths):
        for channels, grid_ in [(1, type1)] + [(CHANNELS, own) for _, own in members]:
            fine = grid_.size * UPSAMPLING**3
            spread += channels * n
            fft += channels * fine * math.log2(fine)
    return spread, fft


def transform_seconds(n: int, extent: np.ndarray, bandwidths: Sequence[float]) -> float:
    """The Gauss transform for these bandwidths, by the model."""
    if len(bandwidths) == 0:
        return 0.0
    spread, fft = transform_work(n, extent, bandwidths)
    return SPREAD_SECONDS * spread + FFT_SECONDS * fft


def transform_share(
    vertices: np.ndarray, bandwidths: Sequence[float], workers: int = 1
) -> list[int]:
    """Indices of the bandwidths the Gauss transform should take (the widest ones), where
    the model expects the split to be fastest; ties go to the direct engine."""
    del workers  # Both engines share their work between threads alike.
    n = len(vertices)
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    order = sorted(range(len(bandwidths)), key=lambda k: bandwidths[k])
    neighbours = neighbour_counts(vertices, [padding(bandwidths[k]) for k in order])
    best, best_cost = len(order), direct_seconds(n, neighbours)
    for split in range(len(order)):
        cost = direct_seconds(n, neighbours[:split]) + transform_seconds(
            n, extent, [bandwidths[k] for k in order[split:]]
        )
        if cost < best_cost:
            best, best_cost = split, cost
    return sorted(order[best:])


@dataclass(frozen=True)
class Estimate:
    """What an ariaDNE run is expected to take here: seconds (all its threads together
    sharing them) and peak bytes of its work arrays."""

    seconds: float
    bytes: float


def estimate(
    vertices: np.ndarray,
    bandwidths: Sequence[float],
    distance: str,
    transformed: Sequence[int],
    workers: int = 1,
) -> Estimate:
    """The model's time and memory for ariaDNE of these vertices (spatially ordered), the
    bandwidths `transformed` by the Gauss transform and the rest by the direct engine."""
    n = len(vertices)
    direct = [b for k, b in enumerate(bandwidths) if k not in transformed]
    wide = [bandwidths[k] for k in transformed]
    neighbours = neighbour_counts(vertices, [padding(b) for b in direct]) if direct else []
    seconds = direct_seconds(n, np.asarray(neighbours), distance) if direct else 0.0
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    seconds += transform_seconds(n, extent, wide)
    # The sums (10 per vertex and bandwidth), the mesh's own arrays, each thread's work
    # arrays (the geodesic kernels keep about 40 numbers a vertex), the largest grids.
    used = n * (80.0 * len(bandwidths) + 400.0)
    if direct:
        used += n * 320.0 * workers
    grids = 0.0
    for type1, members in transform_grids(extent, wide):
        for _, own in members:
            fine = own.size * UPSAMPLING**3
            grids = max(
                grids, 16.0 * (type1.size + CHANNELS * own.size + min(CHANNELS, workers) * fine)
            )
    return Estimate(seconds / workers, used + grids)


def describe(estimate_: Estimate) -> str:
    """'about 2.1 h and 1.3 GB'.

    Examples
    --------
    >>> describe(Estimate(7560.0, 1.3e9))
    'about 2.1 h and 1.3 GB'
    """
    seconds = estimate_.seconds
    if seconds >= 3600:
        time_ = f"{seconds / 3600:.1f} h"
    elif seconds >= 60:
        time_ = f"{seconds / 60:.0f} min"
    else:
        time_ = f"{seconds:.2g} s" if seconds < 10 else f"{seconds:.0f} s"
    return f"about {time_} and {estimate_.bytes / 1e9:.1f} GB"
