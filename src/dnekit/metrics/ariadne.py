"""ariaDNE: Dirichlet energy of the normal by weighted PCA (Shan et al., Methods Ecol. Evol.).

For every vertex x_i of the cleaned, unit-area mesh and a bandwidth eps:

- weights w_ij = exp(-d_ij^2 / eps^2) for every vertex j with w_ij > cut_thresh (x_i itself
  has weight 1), d geodesic or Euclidean;
- C_i = sum_j w_ij (x_j - x_i)(x_j - x_i)^T / sum_j w_ij, centred on x_i (not on the
  weighted mean), as the reference code does;
- of the six vectors +-v_k (eigenvectors of C_i) the one nearest the vertex normal is the
  chosen normal; curvature_i = lambda_k / (lambda_0 + lambda_1 + lambda_2);
- local energy_i = curvature_i * vertex area_i, ariaDNE = sum of local energies.

Truncation: weights below ``tolerance`` are dropped, so only pairs closer than
``eps * sqrt(ln(1 / tolerance))`` are ever formed (6.07 eps for the default 1e-16, below
the rounding of the sum of weights, which is at least 1). The distance work for the largest
bandwidth is shared by all the others.

Signed ariaDNE (our extension; the reference code has no sign for open surfaces): a vertex
is concave when its weighted neighbourhood centroid, sum_j w_ij x_j / sum_j w_ij, lies on
the side of the tangent plane that the chosen normal points to, and convex otherwise (a
centroid exactly in the plane counts as convex). The chosen normal follows the face
winding: a sphere wound outwards is all convex, its inside-out copy all concave.
"""

from __future__ import annotations

import importlib
import math
import multiprocessing
import signal
import warnings
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import ParameterError
from ..mesh.clean import CleanMesh, clean_mesh
from ..mesh.core import Mesh
from ..mesh.distances import DISTANCES, spatial_order, upper_distance_blocks
from ..mesh.geometry import edge_graph, vertex_areas, vertex_normals
from ..numerics.eigen import eigen_decomposition
from ..presets import ARIADNE_ENGINES, check_choice
from .engine_costs import describe, estimate, transform_share
from .gauss_transform import PADDING_TOLERANCE, gauss_moment_sums

DEFAULT_BANDWIDTHS = (0.02, 0.04, 0.06, 0.08, 0.10, 0.12)
DEFAULT_TOLERANCE = 1e-16
# Query vertices per block: at most 8 million distance entries (64 MB) and at most 96
# vertices, so that a block is a small patch and offsets from its centre stay small.
BLOCK_ENTRIES = 8_000_000
MAX_BLOCK = 96
# The unit-area frame's smallest meaningful bandwidth: a mesh would need 1e12 vertices to
# resolve it, and below about 1e-154 its square underflows.
MIN_BANDWIDTH = 1e-6
# Below this many vertices, starting worker processes costs more than it saves.
PARALLEL_MIN_VERTICES = 3000
ENGINES = ARIADNE_ENGINES
# The compiled Euclidean scan takes sources, and skips candidates, by blocks of this many
# consecutive (spatially ordered) vertices, each with its bounding sphere.
EUCLIDEAN_BLOCK = 32
# A bucket queue with buckets as wide as the shortest edge visits every bucket up to the
# truncation radius from every vertex: past this many buckets per mesh vertex (very uneven
# edges) the binary heap is cheaper.
MAX_BUCKETS_PER_VERTEX = 4


@dataclass(frozen=True)
class AriadneResult:
    """ariaDNE of one mesh at one bandwidth; per-vertex arrays follow ``mesh.vertices``."""

    bandwidth: float
    distance: str
    total: float
    convex: float
    concave: float
    curvature: np.ndarray
    local_energy: np.ndarray
    normals: np.ndarray
    is_convex: np.ndarray
    mesh: CleanMesh


def truncation_radius(bandwidth: float, tolerance: float) -> float:
    """Distance beyond which a weight exp(-d^2 / bandwidth^2) falls below `tolerance`.

    Examples
    --------
    >>> round(truncation_radius(0.08, 1e-16), 4)
    0.4856
    """
    if tolerance <= 0:
        return math.inf
    return bandwidth * math.sqrt(math.log(1.0 / tolerance))


def ariadne(
    mesh: Mesh | CleanMesh,
    bandwidths: float | Sequence[float] = DEFAULT_BANDWIDTHS,
    distance: str = "geodesic",
    cut_thresh: float = 0.0,
    tolerance: float = DEFAULT_TOLERANCE,
    block_size: int | None = None,
    workers: int = 1,
    engine: str = "auto",
    max_seconds: float | None = None,
) -> tuple[AriadneResult, ...]:
    """ariaDNE of a mesh for one or several bandwidths.

    Parameters
    ----------
    mesh : Mesh or CleanMesh
        A raw mesh is cleaned and brought to unit area first (see `clean_mesh`).
    bandwidths : float or sequence of float
        The bandwidths eps, in the unit-area frame.
    distance : "geodesic" or "euclidean"
    cut_thresh : float
        Weights not above this are left out (the reference's cutThresh, default 0).
    tolerance : float
        Weights below this are dropped; 0 keeps every pair (slow, exact).
    block_size : int, optional
        NumPy engine only: query vertices per block (memory use grows with it).
    workers : int
        Threads (direct and nufft engines) or processes (NumPy engine) sharing the work.
    engine : "auto", "direct", "numpy" or "nufft"
        "direct" runs the numba kernels of `dnekit.kernels`: a bounded Dijkstra or a
        block-culled scan per vertex that accumulates every bandwidth's moments as it goes.
        "numpy" is the readable reference they are tested against: dense blocks of
        distances (scipy's Dijkstra or cdist) weighed with NumPy; the two agree to about
        1e-13. "nufft" (Euclidean only, no cut_thresh) computes the moments as Gauss
        transforms (`dnekit.metrics.gauss_transform`): every vertex's curvature within 1e-9
        of the direct engine's, in O(n log n). "auto" (the default) takes the direct engine
        for geodesic distances, and for Euclidean ones splits the bandwidths between the
        direct and the nufft engines where the cost model (`dnekit.metrics.engine_costs`)
        expects that to be faster.
    max_seconds : float, optional
        Refuse (ParameterError, with the estimate) before any pair work where the cost
        model expects the run to take longer (`--max-seconds`); the geodesic estimate counts
        the pairs of the Euclidean ball, an upper bound.

    Returns
    -------
    tuple of AriadneResult
        One per bandwidth, in the order given.

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, F = icosphere(2)
    >>> result, = ariadne(Mesh(V, F), bandwidths=0.1)
    >>> bool(result.is_convex.all()), round(result.total, 3)
    (True, 0.051)
    """
    bandwidths = [float(b) for b in np.atleast_1d(bandwidths)]
    _check_parameters(
        mesh, bandwidths, distance, cut_thresh, tolerance, workers, engine, max_seconds
    )
    clean = mesh if isinstance(mesh, CleanMesh) else clean_mesh(mesh)
    vertices, faces = clean.vertices, clean.faces
    normals = vertex_normals(vertices, faces)
    areas = vertex_areas(vertices, faces)
    budget = None if max_seconds is None else (max_seconds, clean.path or "<array mesh>")
    sums = _weighted_sums(
        vertices,
        faces,
        bandwidths,
        distance,
        cut_thresh,
        tolerance,
        block_size,
        workers,
        engine,
        budget=budget,
    )
    curvature, chosen, side = _curvatures(sums, normals, bandwidths, workers, clean, cut_thresh)
    return _results(bandwidths, distance, curvature, chosen, side, areas, clean)


def _curvatures(sums, normals, bandwidths, workers, clean, cut_thresh):
    """Each bandwidth's curvature, chosen normal and side of every vertex from its weighted
    sums; a vertex with too few weighted neighbours is an error that names it."""
    n = len(normals)
    curvature = np.empty((len(bandwidths), n))
    chosen = np.empty((len(bandwidths), n, 3))
    side = np.empty((len(bandwidths), n))
    # The eigen-decompositions release the GIL: the bandwidths share the threads.
    threads = min(workers, len(bandwidths))
    if threads > 1:
        with ThreadPoolExecutor(threads) as pool:
            per_bandwidth = list(pool.map(_curvature, sums, [normals] * len(bandwidths)))
    else:
        per_bandwidth = [_curvature(sums[k], normals) for k in range(len(bandwidths))]
    for k, bandwidth in enumerate(bandwidths):
        curvature[k], chosen[k], side[k], degenerate = per_bandwidth[k]
        if degenerate.any():
            raise ParameterError(
                f"{clean.path or '<array mesh>'}: at bandwidth {bandwidth:g}, "
                f"{int(degenerate.sum())} vertices have fewer than 3 neighbours with a weight "
                f"above cut_thresh={cut_thresh:g} (first: vertex "
                f"{int(clean.vertex_index[np.flatnonzero(degenerate)[0]])}); the bandwidth is "
                "below the mesh resolution: use a larger one"
            )

    return curvature, chosen, side


def _results(bandwidths, distance, curvature, chosen, side, areas, clean):
    """One `AriadneResult` a bandwidth: the energy (curvature x vertex area), its total and
    its convex and concave parts."""
    results = []
    for k, bandwidth in enumerate(bandwidths):
        local = curvature[k] * areas
        is_convex = side[k] <= 0
        results.append(
            AriadneResult(
                bandwidth=bandwidth,
                distance=distance,
                total=float(local.sum()),
                convex=float(local[is_convex].sum()),
                concave=float(local[~is_convex].sum()),
                curvature=curvature[k],
                local_energy=local,
                normals=chosen[k],
                is_convex=is_convex,
                mesh=clean,
            )
        )
    return tuple(results)


def _check_parameters(
    mesh, bandwidths, distance, cut_thresh, tolerance, workers, engine, max_seconds=None
):
    if max_seconds is not None and not max_seconds > 0:
        raise ParameterError(f"max_seconds must be a positive number, got {max_seconds}")
    name = getattr(mesh, "path", None) or "<array mesh>"
    if not bandwidths:
        raise ParameterError(f"{name}: no bandwidth given")
    for bandwidth in bandwidths:
        if not (bandwidth > 0 and math.isfinite(bandwidth)):
            raise ParameterError(f"{name}: bandwidth must be a positive number, got {bandwidth}")
        if bandwidth < MIN_BANDWIDTH:
            raise ParameterError(
                f"{name}: bandwidth {bandwidth:g} is below any mesh's "
                f"resolution (at least {MIN_BANDWIDTH:g} in the unit-area "
                "frame)"
            )
    check_choice("distance", distance, DISTANCES)
    if engine == "nufft" and distance != "euclidean":
        raise ParameterError(
            "engine 'nufft' computes Euclidean ariaDNE only (geodesic distances are graph "
            "distances, not a convolution): use engine 'direct' or 'auto'"
        )
    if not 0 <= cut_thresh < 1:
        raise ParameterError(f"cut_thresh must be in [0, 1), got {cut_thresh}")
    if not 0 <= tolerance < 1:
        raise ParameterError(f"tolerance must be in [0, 1), got {tolerance}")
    if workers < 1:
        raise ParameterError(f"workers must be at least 1, got {workers}")
    check_choice("engine", engine, ENGINES)


# The six distinct entries of a symmetric 3 x 3 matrix, in the order the sums store them.
_UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def _weighted_sums(
    vertices,
    faces,
    bandwidths,
    distance,
    cut_thresh,
    tolerance,
    block_size,
    workers,
    engine,
    budget=None,
):
    """Per bandwidth, per vertex i: sum_j w_ij times [1, p, the six products p_a p_b] with
    p = x_j - x_i, as an (n_bandwidths, n, 10) array.

    Vertices are processed in a spatially coherent order (near vertices near in memory).
    """
    order = spatial_order(vertices)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    ordered, ordered_faces = vertices[order], rank[faces]
    threshold = max(cut_thresh, tolerance)
    by_transform = _transform_bandwidths(
        ordered, bandwidths, distance, cut_thresh, tolerance, workers, engine
    )
    if budget is not None:
        _check_budget(ordered, bandwidths, distance, by_transform, workers, *budget)
    sums = np.empty((len(bandwidths), len(vertices), 10))
    direct = [k for k in range(len(bandwidths)) if k not in by_transform]
    if by_transform:
        sums[by_transform] = gauss_moment_sums(
            ordered, [bandwidths[k] for k in by_transform], workers
        )
    if direct:
        chosen = [bandwidths[k] for k in direct]
        kernels = _kernels() if engine != "numpy" else None
        if kernels is not None:
            pairs = _compiled_sums(
                kernels, ordered, ordered_faces, chosen, distance, threshold, workers
            )
        else:
            pairs = _numpy_sums(
                ordered, ordered_faces, chosen, distance, threshold, block_size, workers
            )
        # Both engines leave the query vertex itself (weight 1, offset 0) out and add it
        # here: its moments, taken from a block centre and moved back, would only add
        # rounding error.
        pairs[:, :, 0] += 1.0
        sums[direct] = pairs
    return sums[:, rank]


def _check_budget(vertices, bandwidths, distance, by_transform, workers, max_seconds, name):
    """Refuse, with the model's estimate, a run expected to take longer than max_seconds."""
    expected = estimate(vertices, bandwidths, distance, by_transform, workers)
    if expected.seconds > max_seconds:
        names = ["the direct engine"] if len(by_transform) < len(bandwidths) else []
        engines = " and ".join(names + ["the Gauss transform"] * bool(by_transform))
        raise ParameterError(
            f"{name}: ariaDNE ({distance}, {len(vertices):,} vertices, bandwidths "
            f"{', '.join(f'{b:g}' for b in bandwidths)}; {engines}, {workers} thread(s)) "
            f"would take {describe(expected)} by the cost model, more than --max-seconds "
            f"{max_seconds:g}: raise --max-seconds to run it, or decimate the mesh first "
            "(dnekit prep decimate --method staged)"
        )


def _transform_bandwidths(vertices, bandwidths, distance, cut_thresh, tolerance, workers, engine):
    """Indices of the bandwidths whose moments the Gauss transform computes."""
    if engine in ("direct", "numpy") or distance != "euclidean":
        return []
    # The transform keeps every weight: it equals the direct engine's truncated sums only
    # where those drop no more than weights below 1e-16.
    exact = cut_thresh == 0 and tolerance <= PADDING_TOLERANCE
    if engine == "nufft":
        if not exact:
            raise ParameterError(
                "engine 'nufft' keeps every weight: it needs cut_thresh 0 and a tolerance "
                f"of at most {PADDING_TOLERANCE:g} (got {cut_thresh:g} and {tolerance:g}); "
                "use engine 'direct'"
            )
        return list(range(len(bandwidths)))
    if not exact:
        return []
    return transform_share(vertices, bandwidths, workers)


def _kernels():
    """The compiled kernels, or None (with a warning) where numba cannot be imported: the
    NumPy engine then stands in (same values, slower)."""
    try:
        # Imported here, not with dnekit: numba's import and start cost ~0.5 s.
        # Named absolutely: a relative name would break silently when this module moves.
        kernels = importlib.import_module("dnekit.kernels")
    except ImportError as error:
        warnings.warn(
            f"dnekit: the compiled ariaDNE kernels are unavailable ({error}); "
            "using the NumPy engine",
            RuntimeWarning,
            stacklevel=4,
        )
        return None
    return kernels


def bucket_width(lengths: np.ndarray, radius: float, n_vertices: int) -> float:
    """The bucket width of the geodesic kernel's queue, or 0 for its binary heap.

    Buckets narrower than the shortest edge make the bucket queue exact; the heap is taken
    where there is no radius or the buckets up to it would be too many.

    Examples
    --------
    >>> bucket_width(np.array([0.5, 1.0]), 2.0, 10) > 0, bucket_width(np.array([0.5]), np.inf, 10)
    (True, 0.0)
    """
    width = (lengths.min() if len(lengths) else 0.0) * (1 - 1e-9)
    too_many = radius / width > MAX_BUCKETS_PER_VERTEX * n_vertices if width > 0 else True
    if math.isfinite(radius) and not too_many:
        return float(width)
    return 0.0


def _compiled_sums(kernels, vertices, faces, bandwidths, distance, threshold, workers):
    """The weighted sums by the numba kernels (the `dnekit.kernels` module; vertices in
    spatial order)."""
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    coefficients = np.array([1.0 / (b * b) for b in bandwidths])
    # A little slack on the radii: the weight test (exponent > log threshold) decides.
    radii = np.array([truncation_radius(b, threshold) for b in bandwidths]) * (1 + 1e-9)
    log_threshold = math.log(threshold) if threshold > 0 else -math.inf
    n = len(vertices)
    if distance == "geodesic":
        graph = edge_graph(vertices, faces)
        lengths = graph.data.astype(np.float64)
        width = bucket_width(lengths, radii.max(), n)
        return kernels.geodesic_sums(
            vertices,
            graph.indptr.astype(np.uint32),
            graph.indices.astype(np.uint32),
            lengths,
            coefficients,
            radii,
            log_threshold,
            width,
            workers=workers,
        )
    starts = np.append(np.arange(0, n, EUCLIDEAN_BLOCK), n)
    centres = np.add.reduceat(vertices, starts[:-1]) / np.diff(starts)[:, None]
    spread = np.linalg.norm(vertices - np.repeat(centres, np.diff(starts), axis=0), axis=1)
    block_radii = np.maximum.reduceat(spread, starts[:-1]) * (1 + 1e-9)
    return kernels.euclidean_sums(
        vertices,
        starts.astype(np.int64),
        centres,
        block_radii,
        coefficients,
        radii,
        log_threshold,
        workers=workers,
    )


def _numpy_sums(vertices, faces, bandwidths, distance, threshold, block_size, workers):
    """The weighted sums by dense blocks of distances (the reference engine).

    A block's distances reach only the vertices after its first one, and every pair serves
    both its vertices. Offsets are taken from the block's mean position and then moved to
    each query vertex, so that the sums never involve large coordinates (no cancellation).
    """
    n = len(vertices)
    if block_size is None:
        block_size = int(np.clip(BLOCK_ENTRIES // max(n, 1), 16, MAX_BLOCK))
    blocks = [(start, min(start + block_size, n)) for start in range(0, n, block_size)]
    work = partial(
        _block_sums,
        vertices,
        faces,
        tuple(bandwidths),
        distance,
        threshold,
        truncation_radius(max(bandwidths), threshold),
    )
    if workers <= 1 or n < PARALLEL_MIN_VERTICES:
        return work(blocks)
    # Interleaved shares balance the work: early blocks reach more later vertices.
    shares = [blocks[w::workers] for w in range(workers)]
    # multiprocessing's Pool terminates its workers when the with-block is left by an
    # error or an interrupt, so none is left behind. An interrupt while the pool is being
    # made (its workers forked, their handler threads started) could leave it half made
    # and the process hanging or going on: the signals wait until it is whole.
    held = {signal.SIGINT, signal.SIGTERM}
    signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        pool = multiprocessing.get_context().Pool(workers, initializer=_worker_setup)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, held)
    with pool:
        return sum(pool.map(work, shares))


def _worker_setup():
    # Each worker is one core's share: BLAS threads of its own would only compete. An
    # interrupt is the main process's to handle: it terminates the workers, which then
    # end quietly (no handler inherited from the main process). A worker is forked while
    # the main process holds the signals back: it takes them again.
    threadpool_limits(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})


def _block_sums(vertices, faces, bandwidths, distance, threshold, radius, blocks):
    """The weighted sums contributed by the pairs of the given row blocks."""
    n = len(vertices)
    log_threshold = math.log(threshold) if threshold > 0 else -math.inf
    sums = np.zeros((len(bandwidths), n, 10))
    # Scratch space reused by every block: fresh arrays of this size cost page faults.
    largest = max(stop - start for start, stop in blocks) * n
    scratch = [np.empty(largest), np.empty(largest), np.empty(largest, dtype=bool)]
    for start, stop, distances in upper_distance_blocks(vertices, faces, radius, distance, blocks):
        rows = vertices[start:stop]
        origin = rows.mean(axis=0)
        row_moments = _moments(rows - origin)
        column_moments = _moments(vertices[start:] - origin)
        squared = distances * distances
        width = stop - start
        diagonal = np.arange(width)
        # Any distance is at least the straight line, so vertices farther from the block
        # centre than the block's own reach plus a bandwidth's radius cannot pair with it.
        reach = np.linalg.norm(rows - origin, axis=1).max()
        centre_distance = np.linalg.norm(vertices[start:] - origin, axis=1)
        for k, bandwidth in enumerate(bandwidths):
            near = centre_distance < reach + truncation_radius(bandwidth, threshold) * 1.000001
            # Gathering columns costs about as much as weighing them: only worth it when
            # most columns are out of reach.
            near = np.flatnonzero(near) if near.mean() < 0.5 else slice(None)
            shape = (width, len(column_moments) if isinstance(near, slice) else len(near))
            exponent, weights, kept = (
                buffer[: shape[0] * shape[1]].reshape(shape) for buffer in scratch
            )
            np.multiply(squared[:, near], -1.0 / (bandwidth * bandwidth), out=exponent)
            # Weights not above the threshold are dropped; skipping their exp also avoids
            # slow subnormal results.
            np.greater(exponent, log_threshold, out=kept)
            weights.fill(0.0)
            np.exp(exponent, out=weights, where=kept)
            weights[diagonal, diagonal] = 0.0
            sums[k, start:stop] += _moved(weights @ column_moments[near], origin - rows)
            # Pairs with later blocks count for those blocks' vertices too (symmetry).
            later = slice(stop, n) if isinstance(near, slice) else start + near[width:]
            sums[k, later] += _moved(weights[:, width:].T @ row_moments, origin - vertices[later])
    return sums


def _moments(offsets: np.ndarray) -> np.ndarray:
    """[1, y, y_a y_b for the six (a, b)] for each offset y, as (k, 10)."""
    products = [offsets[:, a] * offsets[:, b] for a, b in _UPPER]
    return np.column_stack([np.ones(len(offsets)), offsets, *products])


def _moved(sums: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """Sums of the moments of y turned into sums of the moments of y + shift."""
    total, first = sums[:, :1], sums[:, 1:4]
    moved = sums.copy()
    moved[:, 1:4] += total * shift
    for column, (a, b) in enumerate(_UPPER, start=4):
        moved[:, column] += (
            shift[:, a] * first[:, b]
            + first[:, a] * shift[:, b]
            + total[:, 0] * shift[:, a] * shift[:, b]
        )
    return moved


def _curvature(sums: np.ndarray, vertex_normal: np.ndarray):
    """Curvature, chosen normal, centroid side and degeneracy of every vertex.

    A vertex is degenerate when its weighted neighbours span at most a line (fewer than three
    points count), so that no tangent plane and no curvature exist.
    """
    total_weight = sums[:, :1]
    centroid_offset = sums[:, 1:4] / total_weight
    xx, xy, xz, yy, yz, zz = (sums[:, 4:] / total_weight).T
    covariance = np.stack(
        [np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1)], -2
    )
    # Jacobi rotations, not LAPACK's eigh: the same bits on every processor (dnekit.numerics.eigen).
    eigenvalues, eigenvectors = eigen_decomposition(covariance)
    with np.errstate(invalid="ignore", divide="ignore"):
        curvature_all = eigenvalues / eigenvalues.sum(axis=1, keepdims=True)
    # The reference picks, among the six vectors +v_k and -v_k, the one nearest to the
    # vertex normal in squared Euclidean distance; the first such in that order wins ties.
    candidates = np.concatenate([eigenvectors, -eigenvectors], axis=2)
    distance2 = ((vertex_normal[:, :, None] - candidates) ** 2).sum(axis=1)
    best = np.argmin(distance2, axis=1)
    rows = np.arange(len(best))
    chosen = candidates[rows, :, best]
    curvature = curvature_all[rows, best % 3]
    side = (centroid_offset * chosen).sum(axis=1)
    degenerate = ~(eigenvalues[:, 1] > 1e-12 * eigenvalues[:, 2])
    return curvature, chosen, side, degenerate
