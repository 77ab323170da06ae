"""The geodesic patches: 16 neighbouring sources swept together through one window, one
vector lane each, and their moments."""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .dijkstra import _ball, _pair_buffers, _sources_by_dijkstra, dijkstra_scratch
from .vector import LANES, _add_moments, _push_lanes, _relax_vertex

# Each source of a patch first gets its exact distances out to this many times the patch's
# reach by a Dijkstra of its own: the centre's order is least like the source's own near
# the source, and mistakes there would spread outward (signdne_high, six bandwidths: 0.2 %
# of the window's lanes corrected by the backward sweep; in single tuning runs, seeds half
# as far took 1.4-1.5 times as long, twice as far 1.0-1.6).
SEED_REACH = 1.0
# The work arrays of one thread's patches (`patch_scratch`): the window's vertices and
# their distances from the patch's centre, a seed ball's vertices and distances, the lanes
# d (all inf between patches), the worklist of vertices and their membership flags, each
# bandwidth's end in the window, the window's coordinates, and the squared distances of
# every source of the patch to the window's vertices (a row each).
PatchScratch = namedtuple(
    "PatchScratch",
    [
        "window",
        "window_distance",
        "seed",
        "seed_distance",
        "d",
        "queue",
        "queued",
        "ends",
        "coordinates",
        "squares",
    ],
)


@njit(cache=True, nogil=True)
def patch_scratch(n, n_bandwidths):
    """The work arrays of `_patch_distances` and `_patch_moments` for a graph of n vertices
    (`PatchScratch`)."""
    return PatchScratch(
        np.empty(n, dtype=np.uint32),
        np.empty(n),
        np.empty(n, dtype=np.uint32),
        np.empty(n),
        np.full(n * LANES, np.inf),
        np.empty(n, dtype=np.uint32),
        np.zeros(n, dtype=np.bool_),
        np.empty(n_bandwidths, dtype=np.int64),
        np.empty((3, n)),
        np.empty((LANES, n)),
    )


@njit(cache=True, nogil=True)
def _patch_distances(
    first, count, vertices, indptr, indices, lengths, radius, width, dijkstra, patch
):
    """The distances from the `count` (<= LANES) sources first .. first + count - 1 at once.

    Returns the size W of the patch's window (its vertices are window[:W], in order of
    distance from the centre) and the reach, or W = -1 where the patch cannot be done so (a
    source farther than `radius` from the patch's centre, or in another component).
    d[v * LANES + k] is then the distance from source first + k to vertex v wherever that is
    within `radius` (larger or inf elsewhere), bit for bit what a Dijkstra from the source
    gives; the caller resets the window's lanes to inf.

    The window is every vertex within radius + reach of the centre (the source nearest the
    sources' mean; reach its largest distance to them), so it holds each source's whole ball
    and every shortest path in it. The distances are the unique fixed point of
    d(v) = min over neighbours u of fl(d(u) + length(u, v)), d(source) = 0, which is what
    Dijkstra computes, and they are found by Gauss-Seidel sweeps over the window in the
    centre's Dijkstra order, the LANES sources in the lanes of one vector operation per
    edge. That order is nearly each source's own, except near the source, where each source
    gets its exact distances out to SEED_REACH * reach by a Dijkstra first; so one forward
    sweep sets nearly every distance, one backward sweep finds those still too large, and a
    worklist of vertices pushes their corrections on, all lanes at once, until nothing
    changes (one vertex in five of the window on a 10,000-face molar at the paper's
    bandwidths). Then every edge satisfies the fixed point, so the distances are exact. On
    signdne_high at the six default bandwidths: 8.6e7 window entries for 8.2e7 pairs, about
    6 times faster than the Dijkstras (benchmarks/roofline_ariadne.py); each part's time at
    the paper's settings: benchmarks/bench_geodesic_parts.py.
    """
    centre, reach = _patch_centre(
        first, count, vertices, indptr, indices, lengths, radius, width, dijkstra, patch
    )
    if reach == np.inf:
        return -1, 0.0
    n_window = _window(centre, reach, radius, width, indptr, indices, lengths, dijkstra, patch)
    _seed_lanes(first, count, reach, indptr, indices, lengths, width, dijkstra, patch)
    n_queued = _sweeps(n_window, indptr, indices, lengths, patch)
    _worklist(n_queued, n_window, indptr, indices, lengths, radius, patch)
    return n_window, reach


@njit(cache=True, nogil=True)
def _patch_centre(first, count, vertices, indptr, indices, lengths, radius, width, dijkstra, patch):
    """The patch's centre (the source nearest the sources' mean) and its reach (its largest
    distance to a source), or reach inf where a source is farther than `radius` from it or
    in another component; patch.seed is scratch."""
    seed, seed_distance = patch.seed, patch.seed_distance
    last = first + count
    mean_x = mean_y = mean_z = 0.0
    for s in range(first, last):
        mean_x += vertices[s, 0]
        mean_y += vertices[s, 1]
        mean_z += vertices[s, 2]
    mean_x /= count
    mean_y /= count
    mean_z /= count
    centre = first
    nearest = np.inf
    for s in range(first, last):
        gap = (
            (vertices[s, 0] - mean_x) ** 2
            + (vertices[s, 1] - mean_y) ** 2
            + (vertices[s, 2] - mean_z) ** 2
        )
        if gap < nearest:
            nearest = gap
            centre = s
    # The reach, by Dijkstras from the centre growing from twice the straight-line reach
    # (a path is rarely twice as long) until they find every source.
    straight = 0.0
    for s in range(first, last):
        straight = max(
            straight,
            math.sqrt(
                (vertices[s, 0] - vertices[centre, 0]) ** 2
                + (vertices[s, 1] - vertices[centre, 1]) ** 2
                + (vertices[s, 2] - vertices[centre, 2]) ** 2
            ),
        )
    trial = min(2.0 * straight, radius)
    while True:
        found = _ball(centre, trial, width, indptr, indices, lengths, dijkstra, seed, seed_distance)
        n_found = 0
        farthest = 0.0
        for t in range(found):
            if seed[t] >= first and seed[t] < last:
                n_found += 1
                farthest = max(farthest, seed_distance[t])
        if n_found == count:
            return centre, farthest
        if trial >= radius:
            return centre, np.inf
        trial = min(max(2.0 * trial, 1e-3 * radius), radius)


@njit(cache=True, nogil=True)
def _window(centre, reach, radius, width, indptr, indices, lengths, dijkstra, patch):
    """The patch's window: every vertex within radius + reach of the centre, into
    patch.window in the order a Dijkstra from the centre settles them (the order in which
    the moments are summed) and patch.window_distance; returns how many."""
    return _ball(
        centre,
        (radius + reach) * (1 + 1e-9),
        width,
        indptr,
        indices,
        lengths,
        dijkstra,
        patch.window,
        patch.window_distance,
    )


@njit(cache=True, nogil=True)
def _seed_lanes(first, count, reach, indptr, indices, lengths, width, dijkstra, patch):
    """Each source's exact distances out to SEED_REACH * reach, by a Dijkstra of its own,
    into its lane of patch.d. Each seed ball lies in the window: d(centre, v) <= reach +
    SEED_REACH * reach."""
    seed, seed_distance, d = patch.seed, patch.seed_distance, patch.d
    for k in range(count):
        found = _ball(
            first + k,
            SEED_REACH * reach,
            width,
            indptr,
            indices,
            lengths,
            dijkstra,
            seed,
            seed_distance,
        )
        for t in range(found):
            d[np.intp(seed[t]) * LANES + k] = seed_distance[t]


@njit(cache=True, nogil=True)
def _sweeps(n_window, indptr, indices, lengths, patch):
    """The forward sweep over the window in the centre's order, then the backward sweep,
    which puts the vertices it lowers on the worklist; returns how many. Vertices outside
    the window keep inf lanes, so the sweeps can read every neighbour."""
    window, d, queue, queued = patch.window, patch.d, patch.queue, patch.queued
    for i in range(n_window):
        v = window[i]
        _relax_vertex(d, np.intp(v) * LANES, indices, lengths, indptr[v], indptr[v + 1])
    n_queued = 0
    for i in range(n_window - 1, -1, -1):
        v = window[i]
        if _relax_vertex(d, np.intp(v) * LANES, indices, lengths, indptr[v], indptr[v + 1]):
            queue[n_queued] = v
            queued[v] = True
            n_queued += 1
    return n_queued


@njit(cache=True, nogil=True)
def _worklist(n_queued, n_window, indptr, indices, lengths, radius, patch):
    """Push the lanes of the n_queued vertices on patch.queue to their neighbours, and of
    every vertex that lowers in turn, until nothing changes: a circular queue of vertices,
    each in it at most once. A path longer than the radius is not followed, so no vertex
    outside the window is ever set."""
    d, queue, queued = patch.d, patch.queue, patch.queued
    capacity = n_window
    head = 0
    tail = n_queued % capacity
    while n_queued > 0:
        v = queue[head]
        head = head + 1 if head + 1 < capacity else 0
        n_queued -= 1
        queued[v] = False
        base = np.intp(v) * LANES
        for e in range(indptr[v], indptr[v + 1]):
            u = indices[e]
            if _push_lanes(d, np.intp(u) * LANES, base, lengths[e], radius) and not queued[u]:
                queued[u] = True
                queue[tail] = u
                tail = tail + 1 if tail + 1 < capacity else 0
                n_queued += 1


@njit(cache=True, nogil=True)
def _patch_moments(
    first,
    count,
    n_window,
    reach,
    vertices,
    coefficients,
    radii,
    log_threshold,
    patch,
    px,
    py,
    pz,
    weights,
    sums,
):
    """sums[:, first + k] from the distances `_patch_distances` left in `patch`, whose lanes
    it then resets to inf.

    The window is in order of distance from the centre, so bandwidth b's pairs of every
    source lie among the window's first ends[b] vertices, those within radii[b] + reach of
    the centre: each source's pairs are taken in window order, and each bandwidth weighs that
    prefix of them. The few in it beyond the bandwidth's radius from the source weigh 0, so
    sorting the pairs by distance would cost more than it saves.
    """
    _window_rows(first, count, n_window, reach, vertices, radii, patch)
    for k in range(count):
        _source_offsets(vertices, first + k, n_window, patch.coordinates, px, py, pz)
        _add_moments(
            first + k,
            patch.squares[k],
            px,
            py,
            pz,
            patch.ends,
            coefficients,
            log_threshold,
            weights,
            sums,
        )


@njit(cache=True, nogil=True)
def _window_rows(first, count, n_window, reach, vertices, radii, patch):
    """patch.squares[k, :W] the squared distances of source first + k to the window's
    vertices (inf to itself: its own pair is added by the caller, and an infinite distance
    weighs 0), patch.coordinates[:, :W] their coordinates and patch.ends each bandwidth's
    end in the window. Each window vertex's lanes are read once, and reset to inf."""
    (window, window_distance, _, _, d, _, _, ends, coordinates, squares) = patch
    n_bandwidths = len(radii)
    ends[:n_bandwidths] = 0
    for i in range(n_window):
        v = window[i]
        coordinates[0, i] = vertices[v, 0]
        coordinates[1, i] = vertices[v, 1]
        coordinates[2, i] = vertices[v, 2]
        for b in range(n_bandwidths):
            if window_distance[i] <= (radii[b] + reach) * (1 + 1e-9):
                ends[b] = i + 1
        base = np.intp(v) * LANES
        for k in range(count):
            value = d[base + k]
            squares[k, i] = value * value
        d[base : base + LANES] = np.inf
        if v >= first and v < first + count:
            squares[v - first, i] = np.inf


@njit(cache=True, nogil=True)
def _source_offsets(vertices, source, n_window, coordinates, px, py, pz):
    """px, py, pz[:W] = the window's coordinates minus the source's."""
    x0 = vertices[source, 0]
    y0 = vertices[source, 1]
    z0 = vertices[source, 2]
    for i in range(n_window):
        px[i] = coordinates[0, i] - x0
        py[i] = coordinates[1, i] - y0
        pz[i] = coordinates[2, i] - z0


@njit(cache=True, nogil=True)
def patch_buckets(radius, width):
    """Buckets the Dijkstras of a patch need: its window reaches at most twice `radius`."""
    return int(2 * radius * (1 + 1e-8) / width) + 3 if width > 0 else 1


@njit(cache=True, nogil=True)
def _geodesic_patches(
    first,
    last,
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    sums,
):
    """The moments of the sources of patches first .. last - 1 (LANES sources each); a patch
    `_patch_distances` cannot do goes source by source (`_geodesic_sources`)."""
    n = len(vertices)
    largest = radii.max()
    dijkstra = dijkstra_scratch(n, indptr, indices, patch_buckets(largest, bucket_width))
    patch = patch_scratch(n, len(radii))
    buffers = _pair_buffers(n)
    _, px, py, pz, weights = buffers
    for p in range(first, last):
        start = p * LANES
        count = min(LANES, n - start)
        n_window, reach = _patch_distances(
            start, count, vertices, indptr, indices, lengths, largest, bucket_width, dijkstra, patch
        )
        if n_window < 0:
            # In the patch's own work arrays, not new ones as long as the mesh for every
            # refused patch (at tiny bandwidths nearly every patch is refused).
            _sources_by_dijkstra(
                start,
                start + count,
                vertices,
                indptr,
                indices,
                lengths,
                coefficients,
                radii,
                log_threshold,
                bucket_width,
                dijkstra,
                buffers,
                sums,
            )
        else:
            _patch_moments(
                start,
                count,
                n_window,
                reach,
                vertices,
                coefficients,
                radii,
                log_threshold,
                patch,
                px,
                py,
                pz,
                weights,
                sums,
            )
