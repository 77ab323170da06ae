"""The geodesic kernel's patches (16 sources at once) against Dijkstras from each source.

The distances must be bit for bit what a Dijkstra gives (here scipy's, independent of the
kernels); the moments made from them must agree with the source-by-source kernel to
rounding, on real and on awkward meshes (two interleaved components, which no patch can
span, and uneven edges, where the kernel takes its heap instead of its bucket queue).
"""

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from conftest import data_mesh
from dnekit import DEFAULT_BANDWIDTHS, clean_mesh, kernels, load_mesh
from dnekit.mesh.distances import spatial_order
from dnekit.mesh.geometry import edge_graph
from dnekit.mesh.shapes import grid
from dnekit.metrics.ariadne import bucket_width, truncation_radius


def bumpy(n=30, seed=0):
    vertices, faces = grid(n)
    rng = np.random.default_rng(seed)
    vertices[:, :2] += rng.uniform(-0.3, 0.3, (len(vertices), 2)) / n
    x, y = vertices[:, 0], vertices[:, 1]
    vertices[:, 2] = 0.3 * np.sin(5 * x) * np.cos(4 * y)
    return vertices, faces


def two_sheets(n=20):
    """Two bumpy sheets 1e-3 apart, not joined: kd-tree patches mix their vertices."""
    vertices, faces = bumpy(n)
    lifted = vertices + [0.0, 0.0, 1e-3]
    return np.vstack([vertices, lifted]), np.vstack([faces, faces + len(vertices)])


def kernel_inputs(vertices, faces, bandwidths, tolerance=1e-16, heap=False):
    """The kernels' arguments, vertices in spatial order as the engine gives them."""
    order = spatial_order(vertices)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    vertices = np.ascontiguousarray(vertices[order])
    graph = edge_graph(vertices, rank[faces])
    radii = np.array([truncation_radius(b, tolerance) for b in bandwidths]) * (1 + 1e-9)
    lengths = graph.data.astype(np.float64)
    width = 0.0 if heap else bucket_width(lengths, radii.max(), len(vertices))
    log_threshold = math.log(tolerance) if tolerance > 0 else -math.inf
    return graph, (
        vertices,
        graph.indptr.astype(np.uint32),
        graph.indices.astype(np.uint32),
        lengths,
        np.array([1 / (b * b) for b in bandwidths]),
        radii,
        log_threshold,
        width,
    )


def patch_distances(arguments, first):
    """(window size, reach, d) of the patch starting at source `first`, from the kernel."""
    vertices, indptr, indices, lengths, _, radii, _, width = arguments
    n = len(vertices)
    radius = radii.max()
    scratch = kernels.dijkstra.dijkstra_scratch(
        n, indptr, indices, kernels.patches.patch_buckets(radius, width)
    )
    patch = kernels.patches.patch_scratch(n, len(radii))
    count = min(kernels.LANES, n - first)
    n_window, reach = kernels.patches._patch_distances(
        first, count, vertices, indptr, indices, lengths, radius, width, scratch, patch
    )
    return n_window, reach, patch.d.reshape(n, kernels.LANES)[:, :count].T


@pytest.mark.parametrize("heap", [False, True])
@pytest.mark.parametrize("bandwidth", [0.05, 0.2, 1.0])
def test_patch_distances_are_dijkstras_bit_for_bit(bandwidth, heap):
    vertices, faces = bumpy()
    graph, arguments = kernel_inputs(vertices, faces, [bandwidth], heap=heap)
    radius = arguments[5].max()
    n = len(arguments[0])
    assert (arguments[7] > 0) != heap
    done = 0
    for first in range(0, n, kernels.LANES):
        n_window, reach, distances = patch_distances(arguments, first)
        if n_window < 0:
            continue  # a patch wider than the radius: left to the Dijkstras (below)
        done += 1
        assert 0 <= reach <= radius
        sources = np.arange(first, first + len(distances))
        expected = dijkstra(graph, indices=sources, limit=radius)
        within = expected <= radius
        # The same pairs within the radius, and exactly the same distances for them.
        np.testing.assert_array_equal(distances <= radius, within)
        np.testing.assert_array_equal(distances[within], expected[within])
    assert done >= 0.8 * n / kernels.LANES


def test_patches_set_lanes_only_in_their_window_and_leave_every_lane_inf():
    # One set of work arrays serves every patch of a batch: a lane the worklist set outside
    # the window would never be reset, and the next patch would read it as a distance.
    vertices, faces = bumpy()
    _, arguments = kernel_inputs(vertices, faces, [0.05, 0.1])
    vertices, indptr, indices, lengths, _, radii, _, width = arguments
    n, lanes = len(vertices), kernels.LANES
    scratch = kernels.dijkstra.dijkstra_scratch(
        n, indptr, indices, kernels.patches.patch_buckets(radii.max(), width)
    )
    patch = kernels.patches.patch_scratch(n, len(radii))
    for first in range(0, n, lanes):
        count = min(lanes, n - first)
        n_window, reach = kernels.patches._patch_distances(
            first, count, vertices, indptr, indices, lengths, radii.max(), width, scratch, patch
        )
        assert n_window > 0
        window = patch.window[:n_window].astype(np.int64)
        distances = patch.d.reshape(n, lanes).copy()
        outside = np.ones(n, dtype=bool)
        outside[window] = False
        assert np.isinf(distances[outside]).all()
        assert not patch.queued.any()  # the worklist is empty again
        kernels.patches._window_rows(first, count, n_window, reach, vertices, radii, patch)
        assert np.isinf(patch.d).all()
        # Each source's row: its squared distances in window order, inf to itself.
        expected = distances[window, :count].T ** 2
        expected[window[None, :] == np.arange(first, first + count)[:, None]] = np.inf
        np.testing.assert_array_equal(patch.squares[:count, :n_window], expected)


def test_patch_distances_without_a_radius_cover_the_whole_surface():
    vertices, faces = bumpy(n=12)
    graph, arguments = kernel_inputs(vertices, faces, [0.1], tolerance=0)
    assert math.isinf(arguments[5].max()) and arguments[7] == 0.0
    _, _, distances = patch_distances(arguments, 0)
    np.testing.assert_array_equal(distances, dijkstra(graph, indices=np.arange(16)))


def test_a_patch_across_two_components_is_left_to_the_dijkstras():
    vertices, faces = two_sheets()
    _, arguments = kernel_inputs(vertices, faces, [0.1])
    n = len(arguments[0])
    refused = [
        first for first in range(0, n, kernels.LANES) if patch_distances(arguments, first)[0] < 0
    ]
    assert refused  # the test needs at least one patch with both sheets in it
    lanes = kernels.geodesic_sums(*arguments, patches=True)
    alone = kernels.geodesic_sums(*arguments, patches=False)
    for first in refused:  # those sources go the same way: the same bits
        np.testing.assert_array_equal(
            lanes[:, first : first + kernels.LANES], alone[:, first : first + kernels.LANES]
        )
    np.testing.assert_allclose(lanes, alone, rtol=1e-13, atol=1e-13 * np.abs(alone).max())


def assert_sums_agree(arguments, workers=1):
    lanes = kernels.geodesic_sums(*arguments, workers=workers, patches=True)
    alone = kernels.geodesic_sums(*arguments, workers=workers, patches=False)
    # Each moment relative to its largest value over the mesh: the sums are the same terms
    # added in another order.
    scale = np.abs(alone).max(axis=1, keepdims=True)
    assert np.all(np.abs(lanes - alone) <= 1e-13 * scale)
    return lanes


@pytest.mark.parametrize("heap", [False, True])
def test_patch_moments_agree_with_the_dijkstras_on_a_bumpy_surface(heap):
    vertices, faces = bumpy()
    _, arguments = kernel_inputs(vertices, faces, (0.3, 0.05, 0.1), heap=heap)
    assert_sums_agree(arguments)


@pytest.mark.parametrize("name", ["signdne_low.ply", "signdne_normal.ply"])
def test_patch_moments_agree_with_the_dijkstras_on_real_teeth(name):
    clean = clean_mesh(load_mesh(data_mesh(name)))
    _, arguments = kernel_inputs(clean.vertices, clean.faces, DEFAULT_BANDWIDTHS)
    one = assert_sums_agree(arguments)
    # Each patch is made whole by one thread: the same bits with any number of them.
    np.testing.assert_array_equal(kernels.geodesic_sums(*arguments, workers=2), one)


def test_batch_size_does_not_change_a_bit(monkeypatch):
    # Large meshes get larger batches of patches (fewer work arrays); each patch is made
    # whole by one call, so the batching cannot change the sums.
    vertices, faces = bumpy()
    _, arguments = kernel_inputs(vertices, faces, (0.05, 0.1))
    default = kernels.geodesic_sums(*arguments, workers=2)
    monkeypatch.setattr(kernels, "GEODESIC_MAX_BATCHES", 1)  # one batch for the whole mesh
    np.testing.assert_array_equal(kernels.geodesic_sums(*arguments, workers=2), default)
    # One thread takes larger batches than two.
    np.testing.assert_array_equal(kernels.geodesic_sums(*arguments, workers=1), default)


@pytest.mark.parametrize("kept", [0, 1, 7, 8, 9, 20, 31, 32, 33, 37])
def test_moments_stop_after_the_last_eight_with_a_weight_bit_for_bit(kept):
    # The candidates of one source: the first `kept` within reach, then a shell of squares
    # whose weights are 0; the moments over the multiple of eight that holds every kept one
    # must be those over all 37 (negative offsets included: zero weights give -0.0 terms).
    from dnekit.kernels.vector import _add_moments, _moments, _summed_count, _weights

    rng = np.random.default_rng(kept)
    count, coefficient, log_threshold = 37, 100.0, math.log(1e-16)
    squared = np.concatenate(
        [rng.uniform(0, 0.3, kept), rng.uniform(0.37, 2.0, count - kept)]  # 100 * 0.37 > 36.8
    )
    px, py, pz = rng.normal(size=(3, count))
    expected = -(-kept // 8) * 8 if -(-kept // 8) * 8 <= 32 else count
    assert _summed_count(squared, count, coefficient, log_threshold) == expected
    weights = np.empty(count)
    _weights(squared, count, coefficient, log_threshold, weights)
    assert (weights[kept:] == 0).all() and (weights[:kept] > 0).all()
    whole = np.zeros(10)
    _moments(weights, px, py, pz, count, whole)
    sums = np.full((1, 1, 10), np.nan)
    _add_moments(
        0,
        squared,
        px,
        py,
        pz,
        np.array([count]),
        np.array([coefficient]),
        log_threshold,
        np.empty(count),
        sums,
    )
    assert sums[0, 0].tobytes() == whole.tobytes()


def test_compiled_add_at_is_numpys_add_at_bit_for_bit():
    from dnekit.kernels.scatter import add_at

    rng = np.random.default_rng(5)
    index = rng.integers(0, 50, size=3000)  # every row many times, in no order
    for dtype in (np.float32, np.float64):
        for shape in ((3000,), (3000, 3)):
            values = (rng.normal(size=shape) * 10.0 ** rng.integers(-6, 6, size=shape)).astype(
                dtype
            )
            expected = np.zeros((50,) + shape[1:], dtype=dtype)
            np.add.at(expected, index, values)
            got = np.zeros_like(expected)
            add_at(got, index, values)
            assert got.tobytes() == expected.tobytes(), (dtype, shape)
    with pytest.raises(IndexError, match="outside 0..49"):
        add_at(np.zeros(50), np.array([3, 50]), np.ones(2))
