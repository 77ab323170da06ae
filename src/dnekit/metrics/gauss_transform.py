"""Euclidean ariaDNE's weighted moments as Gauss transforms, by non-uniform FFT (FINUFFT).

With Euclidean distances a pair's weight is the Gaussian g(r) = exp(-|r|^2 / eps^2) of its
offset r = x_i - x_j, so each vertex's sums over its neighbours,

    S0_i = sum_j g(r),  S1_i = sum_j -r g(r),  S2_i = sum_j r r^T g(r)

(ten channels: 1, three offsets, six products), are convolutions of the vertices (weight 1
each) with ten kernels: g, -r_a g and r_a r_b g. A type-1 NUFFT takes the vertices to
Fourier modes once; the product with each kernel's Fourier transform (g's, times
i eps^2 k_a / 2 or delta_ab eps^2 / 2 - eps^4 k_a k_b / 4) convolves; a type-2 NUFFT
evaluates the ten results at the vertices (two real channels packed in one complex): O(n
log n) work in place of the direct engine's pairs. The vertex itself (weight 1, offset 0) is
included, as in the direct engines' result. Taking the moments as kernels, not as moments
of the coordinates about one centre moved to each vertex afterwards, avoids a cancellation
that grows as (size / eps)^2 (tried first; its errors are in docs/performance.md).

Choices that decide the agreement with the direct engine:

- the vertices are split into clusters that no weight above 1e-16 joins (cells as wide as
  the truncation radius, joined where they touch), each transformed on its own: parts far
  apart need no grid between them;
- the transform is periodic: each axis's period is the extent plus the truncation radius of
  the direct engine (weights below 1e-16 dropped), so no periodic image of a vertex comes
  within reach of another;
- the modes kept are those where g's transform is above `SPECTRUM_CUTOFF` of its peak (the
  derivative kernels' transforms reach a little further than g's);
- FINUFFT's tolerance is `NUFFT_TOLERANCE`.

Bandwidths whose periods are close share the type-1 transform (the spreading of the vertices
onto the grid), each then cropping the modes it needs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..mesh.geometry import first_occurrences

NUFFT_TOLERANCE = 1e-13
SPECTRUM_CUTOFF = 1e-16
# The direct engine drops weights below this; the padding keeps periodic images as far.
PADDING_TOLERANCE = 1e-16
# Bandwidths share a type-1 transform when the shared (longer) periods cost at most this
# factor more grid than each one's own would.
SHARED_GRID_FACTOR = 2.0
# Products of coordinates in the order of the direct engines' sums.
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


@dataclass(frozen=True)
class Grid:
    """The periods (per axis) and mode counts of one bandwidth's transform."""

    periods: tuple[float, float, float]
    modes: tuple[int, int, int]

    @property
    def size(self) -> int:
        return math.prod(self.modes)


def padding(bandwidth: float) -> float:
    """The truncation radius of the direct engine: weights beyond it are below 1e-16."""
    return bandwidth * math.sqrt(math.log(1.0 / PADDING_TOLERANCE))


def mode_count(bandwidth: float, period: float) -> int:
    """An odd number of modes (-m..m) covering g's spectrum above SPECTRUM_CUTOFF.

    g's transform is proportional to exp(-eps^2 k^2 / 4), with k = 2 pi m / period.

    Examples
    --------
    >>> mode_count(0.08, 1.0)
    51
    """
    largest_k = 2.0 * math.sqrt(math.log(1.0 / SPECTRUM_CUTOFF)) / bandwidth
    return 2 * math.ceil(largest_k * period / (2.0 * math.pi)) + 1


def grid(extent: np.ndarray, bandwidth: float, padded_by: float | None = None) -> Grid:
    """The grid of `bandwidth` for a point set of this extent (per axis), its periods padded
    by the truncation radius of `padded_by` (default: the bandwidth itself)."""
    pad = padding(bandwidth if padded_by is None else padded_by)
    periods = tuple(float(e) + pad for e in extent)
    return Grid(periods, tuple(mode_count(bandwidth, p) for p in periods))


def share_groups(extent: np.ndarray, bandwidths: Sequence[float]) -> list[list[int]]:
    """Indices of the bandwidths grouped to share a type-1 transform, largest first.

    A group's periods are those of its largest bandwidth; a smaller bandwidth joins while
    its grid with those periods is at most SHARED_GRID_FACTOR times its own.

    Examples
    --------
    >>> share_groups(np.ones(3), [0.02, 0.08, 0.1, 0.12])
    [[3, 2, 1], [0]]
    """
    order = sorted(range(len(bandwidths)), key=lambda k: -bandwidths[k])
    groups: list[list[int]] = []
    for k in order:
        if groups:
            largest = bandwidths[groups[-1][0]]
            shared = grid(extent, bandwidths[k], padded_by=largest).size
            if shared <= SHARED_GRID_FACTOR * grid(extent, bandwidths[k]).size:
                groups[-1].append(k)
                continue
        groups.append([k])
    return groups


def transform_grids(extent: np.ndarray, bandwidths: Sequence[float]) -> list[tuple[Grid, list]]:
    """Per group: the type-1 grid (its smallest bandwidth's modes over the group's periods)
    and, per member, its own type-2 grid."""
    plans = []
    for group in share_groups(extent, bandwidths):
        largest = bandwidths[group[0]]
        members = [(k, grid(extent, bandwidths[k], padded_by=largest)) for k in group]
        finest = max((g for _, g in members), key=lambda g: g.size)
        plans.append((finest, members))
    return plans


def _kernel_factors(bandwidth: float, grid_: Grid) -> list[np.ndarray]:
    """Per axis, g's Fourier coefficients over the period (the product of the three is the
    periodic Gaussian's series: g is separable)."""
    factors = []
    for period, modes in zip(grid_.periods, grid_.modes, strict=True):
        k = 2.0 * math.pi * (np.arange(modes) - modes // 2) / period
        factors.append(
            math.sqrt(math.pi) * bandwidth / period * np.exp(-bandwidth * bandwidth * k * k / 4)
        )
    return factors


def _crop(modes: np.ndarray, inner: tuple[int, int, int]) -> np.ndarray:
    """The central `inner` modes (modes run -m..m in FINUFFT's default order)."""
    return modes[
        tuple(
            slice((o - i) // 2, (o - i) // 2 + i) for o, i in zip(modes.shape, inner, strict=True)
        )
    ]


def reach_clusters(vertices: np.ndarray, radius: float) -> list[np.ndarray]:
    """Indices of the vertices split into clusters farther than `radius` apart.

    Cells of side `radius`: two vertices within `radius` lie in the same or touching cells,
    so clusters of touching occupied cells never separate a pair within reach.

    Examples
    --------
    >>> points = np.array([[0.0, 0, 0], [0.5, 0, 0], [9.0, 0, 0]])
    >>> [c.tolist() for c in reach_clusters(points, 1.0)]
    [[0, 1], [2]]
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    cells = np.floor((vertices - vertices.min(axis=0)) / radius).astype(np.int64)
    first, cell_of = first_occurrences(cells)
    occupied = cells[first]
    # Cells are keyed by their coordinates packed in one integer (sorted, so searchable).
    span = occupied.max(axis=0) + 3
    keys = (occupied[:, 0] * span[1] + occupied[:, 1]) * span[2] + occupied[:, 2]
    rows, columns = [], []
    for offset in np.stack(np.meshgrid(*[[-1, 0, 1]] * 3), -1).reshape(-1, 3):
        moved = occupied + offset
        moved_keys = (moved[:, 0] * span[1] + moved[:, 1]) * span[2] + moved[:, 2]
        at = np.minimum(np.searchsorted(keys, moved_keys), len(keys) - 1)
        found = keys[at] == moved_keys
        rows.append(np.flatnonzero(found))
        columns.append(at[found])
    rows, columns = np.concatenate(rows), np.concatenate(columns)
    touching = coo_matrix((np.ones(len(rows)), (rows, columns)), shape=(len(keys),) * 2)
    count, label = connected_components(touching, directed=False)
    vertex_label = label[cell_of]
    order = np.argsort(vertex_label, kind="stable")
    return np.split(order, np.cumsum(np.bincount(vertex_label, minlength=count))[:-1])


def gauss_moment_sums(
    vertices: np.ndarray, bandwidths: Sequence[float], workers: int = 1
) -> np.ndarray:
    """Per bandwidth and vertex, sum_j w_ij [1, p, the six products p_a p_b], p = x_j - x_i,
    the vertex itself included: shape (n_bandwidths, n, 10), as the direct engines give.

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, _ = icosphere(2)
    >>> sums = gauss_moment_sums(V / 4, [0.1])
    >>> sums.shape, bool((sums[0, :, 0] >= 1).all())
    ((1, 162, 10), True)
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    sums = np.empty((len(bandwidths), len(vertices), 10))
    for cluster in reach_clusters(vertices, padding(max(bandwidths))):
        sums[:, cluster] = _cluster_sums(vertices[cluster], bandwidths, workers)
    return sums


def _cluster_sums(vertices: np.ndarray, bandwidths: Sequence[float], workers: int) -> np.ndarray:
    """`gauss_moment_sums` of one cluster."""
    import finufft  # Imported here: only this engine needs it.

    low, high = vertices.min(axis=0), vertices.max(axis=0)
    offsets = vertices - (low + high) / 2
    extent = high - low
    sums = np.empty((len(bandwidths), len(vertices), 10))
    options = {"eps": NUFFT_TOLERANCE, "nthreads": workers}
    ones = np.ones((1, len(vertices)), dtype=np.complex128)
    for type1_grid, members in transform_grids(extent, bandwidths):
        # Points scaled to [-pi, pi) per axis over the group's periods.
        points = [
            np.ascontiguousarray(2.0 * math.pi * offsets[:, d] / type1_grid.periods[d])
            for d in range(3)
        ]
        spread = finufft.Plan(1, type1_grid.modes, n_trans=1, isign=-1, **options)
        spread.setpts(*points)
        modes = spread.execute(ones)[0]
        del spread
        for k, own in members:
            convolved = _kernel_modes(_crop(modes, own.modes), bandwidths[k], own)
            gather = finufft.Plan(2, own.modes, n_trans=5, isign=1, **options)
            gather.setpts(*points)
            values = gather.execute(convolved)
            del gather, convolved
            sums[k, :, 0::2], sums[k, :, 1::2] = values.real.T, values.imag.T
        del modes
    return sums


def _kernel_modes(modes: np.ndarray, bandwidth: float, grid_: Grid) -> np.ndarray:
    """The vertices' modes times the transforms of the ten kernels, packed two to a channel:
    shape (5, *grid_.modes).

    With r = x_i - x_j, the sums about each vertex are convolutions of the vertices (weight
    1 each) with g(r), -r_a g(r) and r_a r_b g(r), whose transforms are g^(k),
    i (eps^2 / 2) k_a g^(k) and (delta_ab eps^2 / 2 - eps^4 k_a k_b / 4) g^(k). No moment is
    taken about a distant centre, so nothing cancels.
    """
    e2 = bandwidth * bandwidth
    waves = []
    for axis, (period, count) in enumerate(zip(grid_.periods, grid_.modes, strict=True)):
        shape = [1, 1, 1]
        shape[axis] = count
        waves.append((2.0 * math.pi * (np.arange(count) - count // 2) / period).reshape(shape))
    gaussian = modes.copy()
    for axis, factor in enumerate(_kernel_factors(bandwidth, grid_)):
        shape = [1, 1, 1]
        shape[axis] = len(factor)
        gaussian *= factor.reshape(shape)
    kernels = [gaussian] + [1j * (e2 / 2) * waves[a] * gaussian for a in range(3)]
    for a, b in _UPPER:
        kernels.append(((e2 / 2 if a == b else 0.0) - e2 * e2 / 4 * waves[a] * waves[b]) * gaussian)
    packed = np.empty((5, *grid_.modes), dtype=np.complex128)
    for c in range(5):
        packed[c] = kernels[2 * c] + 1j * kernels[2 * c + 1]
    return packed
