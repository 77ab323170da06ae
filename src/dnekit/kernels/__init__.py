"""Compiled kernels of ariaDNE's pair work: the weighted moments of every vertex.

For each vertex i (a "source") and each bandwidth eps_k, the kernels return

    sum_j w_ijk * [1, p, p_a p_b for the six (a, b)],   p = x_j - x_i,
    w_ijk = exp(-d_ij^2 / eps_k^2), kept only where w_ijk > threshold,

over every vertex j other than i, with d geodesic (shortest path along mesh edges) or
Euclidean, as an (n_bandwidths, n, 10) array. They compute what the NumPy engine of
`dnekit.metrics.ariadne` computes (the reference the tests compare them with), each source's sums
apart and without n-wide rows:

- geodesic: the distances from 16 neighbouring sources at once, one lane of a vector
  each, by sweeps over a window around them in order of distance from their centre (see
  `_patch_distances`), so that each bandwidth's pairs lie in a prefix of the window; or,
  where a patch cannot be done so, a Dijkstra from each source that stops at the largest
  bandwidth's truncation radius and settles vertices in increasing distance, so that each
  bandwidth's pairs are a prefix of the settled list;
- Euclidean: vertices come in a spatially coherent order, cut into small blocks with a
  bounding sphere each; a block of sources visits only the blocks that can come within
  reach, nearest first, so that each bandwidth's candidates are a prefix again.

Offsets p are taken directly from the source (no shift of origin, so no cancellation).
Each source's sums are computed by one thread in a fixed order and written to its own row:
the result does not depend on the number of threads at all. The kernels release the GIL;
`geodesic_sums` and `euclidean_sums` hand batches of sources to Python threads.

Why a hand-written exp: numba compiles math.exp to a call of the C library's exp, one
element at a time (about 7 ns here), because the Intel SVML that would vectorize it is not
in the PyPI build of llvmlite. The weights are most of the arithmetic, so `vector._exp`,
a textbook exp (Cody-Waite reduction by ln 2, degree-13 Taylor polynomial, 2^k built from
its bits), is written without calls or branches, and `_weights_at` evaluates it eight
weights at a time in vector instructions (about 0.6 ns a weight; within 1 ulp of NumPy's exp
on the range used).

The package: `vector` (the LLVM intrinsics, the exp, the weights and moments), `dijkstra`
(the heap and bucket-queue Dijkstras and the source-by-source moments, with their named
work arrays `DijkstraScratch`), `patches` (16 sources at once, `PatchScratch`), `euclidean`
(the blocks of the Euclidean kernel) and `threads` (batches handed to Python threads);
this module holds the two entry points.
"""

from __future__ import annotations

import hashlib
from pathlib import Path


def _forget_stale_compilations() -> None:
    """Remove numba's compiled kernels when any kernel's source has changed since they were
    compiled. numba keys a cached function by its own file only, so a kernel compiled with an
    older version of a helper it inlines (`vector`'s exp and moments) would still be loaded:
    other bits than the code's, silently. The stamp is the hash of every source here."""
    folder = Path(__file__).resolve().parent
    cache = folder / "__pycache__"
    digest = hashlib.sha256(
        b"".join(path.read_bytes() for path in sorted(folder.glob("*.py")))
    ).hexdigest()
    stamp = cache / "dnekit-kernels.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for compiled in (*cache.glob("*.nbi"), *cache.glob("*.nbc")):
            compiled.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass  # a read-only installation: numba keeps its cache elsewhere


_forget_stale_compilations()

from .dijkstra import _geodesic_sources  # noqa: E402
from .euclidean import _euclidean_blocks  # noqa: E402
from .patches import _geodesic_patches  # noqa: E402
from .threads import _in_batches  # noqa: E402
from .vector import LANES  # noqa: E402

# Sources (geodesic) and blocks of sources (Euclidean) per batch of work: a few tens of
# milliseconds on a 10,000-vertex tooth.
GEODESIC_BATCH = 64
# Sources per batch of patches on one thread: no other thread waits for the last batch,
# and each batch makes work arrays as long as the mesh, so fewer, larger batches (measured
# in docs/performance.md, "The study").
GEODESIC_BATCH_ONE_THREAD = 512
EUCLIDEAN_BATCH = 4
# A batch of patches makes work arrays as long as the mesh (counted: about 270 bytes a vertex;
# measured: 1.8 ms at 64,000 vertices): large meshes get larger batches, at most about this
# many a mesh.
GEODESIC_MAX_BATCHES = 256


def geodesic_sums(
    vertices,
    indptr,
    indices,
    lengths,
    coefficients,
    radii,
    log_threshold,
    bucket_width,
    workers=1,
    patches=True,
):
    """Weighted moments over geodesic neighbours, as an (n_bandwidths, n, 10) array.

    Parameters
    ----------
    vertices : (n, 3) float64, C-contiguous
    indptr, indices, lengths : the edge graph in CSR form (uint32, uint32, float64)
    coefficients : (n_bandwidths,) 1 / eps_k^2
    radii : (n_bandwidths,) bandwidth k's pairs lie within radii[k] (its truncation
        radius, or inf); each Dijkstra stops at the largest
    log_threshold : float, weights not above exp(log_threshold) are left out
    bucket_width : float, below every edge length for the bucket queue; 0 for the heap
    workers : int, threads
    patches : bool, LANES sources at a time (`_patch_distances`, the default) or a Dijkstra
        from each source alone (the same distances; the reference of the tests)
    """
    arguments = (
        vertices,
        indptr,
        indices,
        lengths,
        coefficients,
        radii,
        log_threshold,
        bucket_width,
    )
    shape = (len(coefficients), len(vertices), 10)
    if not patches:
        return _in_batches(
            _geodesic_sources, len(vertices), GEODESIC_BATCH, arguments, workers, shape
        )
    n_patches = -(-len(vertices) // LANES)
    per_batch = GEODESIC_BATCH if workers > 1 else GEODESIC_BATCH_ONE_THREAD
    batch = max(per_batch // LANES, n_patches // GEODESIC_MAX_BATCHES)
    return _in_batches(_geodesic_patches, n_patches, batch, arguments, workers, shape)


def euclidean_sums(
    vertices,
    block_starts,
    block_centres,
    block_radii,
    coefficients,
    radii,
    log_threshold,
    workers=1,
):
    """Weighted moments over Euclidean neighbours, as an (n_bandwidths, n, 10) array.

    Vertices must be in a spatially coherent order; block b is vertices
    block_starts[b]..block_starts[b + 1] - 1, inside the sphere (block_centres[b],
    block_radii[b]). The other arguments are those of `geodesic_sums`.
    """
    arguments = (
        vertices,
        block_starts,
        block_centres,
        block_radii,
        coefficients,
        radii,
        log_threshold,
    )
    return _in_batches(
        _euclidean_blocks,
        len(block_starts) - 1,
        EUCLIDEAN_BATCH,
        arguments,
        workers,
        (len(coefficients), len(vertices), 10),
    )
