"""Dijkstras of the geodesic kernel: from one source out to a radius, by a binary heap or a
bounded bucket queue, settling vertices in increasing distance; and the moments of sources
taken one Dijkstra each (where a patch of 16 cannot be done)."""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

from .vector import _add_moments

# The work arrays of one thread's Dijkstras, made once a batch (`dijkstra_scratch`): each
# vertex's tentative distance; the queue's entries (key, vertex, next entry of its bucket;
# the heap uses the first two as its keys and vertices); the buckets' first and last
# entries; one vertex's better neighbours (vertex, key) while it is settled; the settled
# vertices and their distances in increasing distance.
DijkstraScratch = namedtuple(
    "DijkstraScratch",
    [
        "distance",
        "entry_key",
        "entry_vertex",
        "entry_next",
        "bucket_head",
        "bucket_end",
        "better_vertex",
        "better_key",
        "settled",
        "settled_distance",
    ],
)


@njit(cache=True, nogil=True)
def _ball_by_heap(
    source,
    indptr,
    indices,
    lengths,
    radius,
    distance,
    heap_key,
    heap_vertex,
    settled,
    settled_distance,
):
    """Dijkstra from `source` within `radius` with a binary heap; returns how many it settled.

    settled[:count] are those vertices in increasing distance, settled_distance their
    distances. `distance` must be inf everywhere on entry and is left so. The heap is lazy:
    a vertex may sit in it several times, only the entry matching its distance counts.
    """
    distance[source] = 0.0
    heap_key[0] = 0.0
    heap_vertex[0] = source
    size = 1
    count = 0
    while size > 0:
        key = heap_key[0]
        vertex = heap_vertex[0]
        # Pop: move the last entry to the root and sift it down.
        size -= 1
        if size > 0:
            last_key = heap_key[size]
            last_vertex = heap_vertex[size]
            hole = 0
            while True:
                child = 2 * hole + 1
                if child >= size:
                    break
                if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                    child += 1
                if heap_key[child] >= last_key:
                    break
                heap_key[hole] = heap_key[child]
                heap_vertex[hole] = heap_vertex[child]
                hole = child
            heap_key[hole] = last_key
            heap_vertex[hole] = last_vertex
        if key != distance[vertex]:
            continue  # stale: the vertex was reached by a shorter path, or is settled
        settled[count] = vertex
        settled_distance[count] = key
        count += 1
        # Settled: later entries of this vertex and relaxations towards it fail.
        distance[vertex] = -1.0
        for e in range(indptr[vertex], indptr[vertex + 1]):
            neighbour = indices[e]
            candidate = key + lengths[e]
            if candidate < distance[neighbour] and candidate <= radius:
                distance[neighbour] = candidate
                hole = size
                size += 1
                while hole > 0:
                    parent = (hole - 1) >> 1
                    if heap_key[parent] <= candidate:
                        break
                    heap_key[hole] = heap_key[parent]
                    heap_vertex[hole] = heap_vertex[parent]
                    hole = parent
                heap_key[hole] = candidate
                heap_vertex[hole] = neighbour
    for t in range(count):
        distance[settled[t]] = np.inf
    return count


@njit(cache=True, nogil=True)
def _ball_by_buckets(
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
):
    """Dijkstra from `source` within `radius` with a bucket queue; returns how many it settled.

    Bucket b holds the tentative distances in [b * width, (b + 1) * width). With `width`
    below the shortest edge, no vertex of a bucket can shorten the path to another of the
    same bucket, so a bucket's vertices are all final when it is reached and can be taken
    in any order: the distances are Dijkstra's, with no heap to keep. settled[:count] come
    bucket by bucket; bucket_end[b] is how many were settled up to bucket b. Buckets are
    linked lists of entries, lazy as in `_ball_by_heap`. `distance` must be inf and `head`
    -1 everywhere on entry; both are left so. better_vertex and better_key are scratch
    space as long as the largest vertex degree.
    """
    inverse_width = 1.0 / width
    distance[source] = 0.0
    entry_vertex[0] = source
    entry_key[0] = 0.0
    entry_next[0] = -1
    head[0] = 0
    n_entries = 1
    pending = 1
    count = 0
    bucket = 0
    while pending > 0:
        entry = head[bucket]
        while entry != -1:
            head[bucket] = entry_next[entry]
            pending -= 1
            vertex = entry_vertex[entry]
            key = entry_key[entry]
            if key == distance[vertex]:
                settled[count] = vertex
                settled_distance[count] = key
                count += 1
                distance[vertex] = -1.0
                # First the neighbours it brings nearer, without a branch (whether it
                # does is hard to predict), then their entries.
                n_better = 0
                for e in range(indptr[vertex], indptr[vertex + 1]):
                    neighbour = indices[e]
                    candidate = key + lengths[e]
                    better_vertex[n_better] = neighbour
                    better_key[n_better] = candidate
                    n_better += (candidate < distance[neighbour]) & (candidate <= radius)
                for b in range(n_better):
                    neighbour = better_vertex[b]
                    candidate = better_key[b]
                    distance[neighbour] = candidate
                    target = int(candidate * inverse_width)
                    entry_vertex[n_entries] = neighbour
                    entry_key[n_entries] = candidate
                    entry_next[n_entries] = head[target]
                    head[target] = n_entries
                    n_entries += 1
                pending += n_better
            entry = head[bucket]
        bucket_end[bucket] = count
        bucket += 1
    bucket_end[bucket:] = count
    for t in range(count):
        distance[settled[t]] = np.inf
    return count


@njit(cache=True, nogil=True)
def dijkstra_scratch(n, indptr, indices, n_buckets):
    """The work arrays of `_ball_by_buckets` (and, first five of them, `_ball_by_heap`) for
    a graph of n vertices: distance, entry key / vertex / next (or heap key / vertex),
    bucket heads, bucket ends, the two better-neighbour buffers, settled vertices and their
    distances. A vertex's entries come from its relaxations, so there are at most as many as
    directed edges, plus the source's."""
    # Vertex numbers are unsigned: numba then skips its test for a negative (wrapped-around)
    # index at every array access, about a fifth of the Dijkstra's time
    # (roofline_ariadne.py). Entry links keep -1 as their end, so stay signed.
    largest_degree = np.max(indptr[1:] - indptr[:-1]) if n > 0 else 0
    return DijkstraScratch(
        np.full(n, np.inf),
        np.empty(len(indices) + 1),
        np.empty(len(indices) + 1, dtype=np.uint32),
        np.empty(len(indices) + 1, dtype=np.int32),
        np.full(n_buckets, -1, dtype=np.int32),
        np.empty(n_buckets, dtype=np.int32),
        np.empty(largest_degree, dtype=np.uint32),
        np.empty(largest_degree),
        np.empty(n, dtype=np.uint32),
        np.empty(n),
    )


@njit(cache=True, nogil=True)
def _pair_buffers(n):
    """Squared distances, offsets (x, y, z) and weights of up to n candidates: rows of one
    block, each contiguous."""
    buffers = np.empty((5, n))
    return buffers[0], buffers[1], buffers[2], buffers[3], buffers[4]


@njit(cache=True, nogil=True)
def _geodesic_sources(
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
    """The moments of sources first .. last - 1 (see `geodesic_sums`), a Dijkstra each."""
    n = len(vertices)
    n_buckets = int(radii.max() / bucket_width) + 2 if bucket_width > 0 else 1
    _sources_by_dijkstra(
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
        dijkstra_scratch(n, indptr, indices, n_buckets),
        _pair_buffers(n),
        sums,
    )


@njit(cache=True, nogil=True)
def _sources_by_dijkstra(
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
    dijkstra,
    buffers,
    sums,
):
    """`_geodesic_sources` in given work arrays (`dijkstra_scratch`, with at least the
    buckets up to the largest radius, and `_pair_buffers`), which a patch's fallback shares."""
    n_bandwidths = len(coefficients)
    largest = radii.max()
    bucket_end, settled, settled_distance = (
        dijkstra.bucket_end,
        dijkstra.settled,
        dijkstra.settled_distance,
    )
    # The buckets `_ball` closes: those up to the largest radius.
    n_buckets = min(int(largest / bucket_width) + 2, len(bucket_end)) if bucket_width > 0 else 1
    squared, px, py, pz, weights = buffers
    counts = np.empty(n_bandwidths, dtype=np.int64)
    for source in range(first, last):
        count = _ball(
            source,
            largest,
            bucket_width,
            indptr,
            indices,
            lengths,
            dijkstra,
            settled,
            settled_distance,
        )
        if bucket_width > 0:
            # Bandwidth k's pairs all lie in the buckets up to the one of its radius.
            for k in range(n_bandwidths):
                counts[k] = bucket_end[min(int(radii[k] / bucket_width), n_buckets - 1)] - 1
        else:
            for k in range(n_bandwidths):
                counts[k] = np.searchsorted(settled_distance[1:count], radii[k], side="right")
        # The source itself is settled first (distance 0); its pairs come after it.
        x0 = vertices[source, 0]
        y0 = vertices[source, 1]
        z0 = vertices[source, 2]
        for t in range(count - 1):
            j = settled[t + 1]
            squared[t] = settled_distance[t + 1] * settled_distance[t + 1]
            px[t] = vertices[j, 0] - x0
            py[t] = vertices[j, 1] - y0
            pz[t] = vertices[j, 2] - z0
        _add_moments(
            source, squared, px, py, pz, counts, coefficients, log_threshold, weights, sums
        )


@njit(cache=True, nogil=True)
def _ball(source, radius, width, indptr, indices, lengths, dijkstra, settled, settled_distance):
    """Dijkstra from `source` within `radius` (bucket queue where width > 0, else the heap)
    into settled[:count], settled_distance[:count]; returns count."""
    (
        distance,
        entry_key,
        entry_vertex,
        entry_next,
        head,
        bucket_end,
        better_vertex,
        better_key,
        _,
        _,
    ) = dijkstra
    if width > 0:
        # Only the buckets this radius can reach are closed at the end.
        ends = bucket_end[: min(int(radius / width) + 2, len(bucket_end))]
        return _ball_by_buckets(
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
            ends,
        )
    return _ball_by_heap(
        source,
        indptr,
        indices,
        lengths,
        radius,
        distance,
        entry_key,
        entry_vertex,
        settled,
        settled_distance,
    )
