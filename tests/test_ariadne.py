import importlib
import sys

import numpy as np
import pytest

from ariadne_oracle import oracle_ariadne
from conftest import data_mesh, data_mesh_names
from dnekit import DEFAULT_BANDWIDTHS, Mesh, ParameterError, clean_mesh, load_mesh
from dnekit.mesh.geometry import boundary_vertices, edge_graph
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics.ariadne import DEFAULT_TOLERANCE, ariadne

DISTANCES = ("geodesic", "euclidean")


def assert_matches_oracle(
    clean,
    distance,
    bandwidths=DEFAULT_BANDWIDTHS,
    sample=None,
    tolerance=DEFAULT_TOLERANCE,
    total_rel=1e-13,
):
    """Totals within 1e-13 relative; per vertex, curvature within 1e-13 absolute.

    Curvature is a ratio in [0, 1/3], resolved by both programs to ~1e-15 absolute; on
    all but flat vertices (curvature near 1e-9) no program resolves it to 1e-13 relative.
    With `sample`, the oracle computes that many seeded vertices (every boundary vertex
    among them, up to a third of the sample) and the total is checked as the sum of the
    engine's local energies (each checked against the oracle's at the sampled vertices).
    """
    n = len(clean.vertices)
    at = None
    if sample is not None and sample < n:
        rng = np.random.default_rng(11)
        boundary = boundary_vertices(clean.faces, n)
        boundary = rng.permutation(boundary)[: sample // 3]
        inner = np.setdiff1d(np.arange(n), boundary)
        at = np.sort(
            np.concatenate([boundary, rng.choice(inner, sample - len(boundary), replace=False)])
        )
    expected = oracle_ariadne(clean.vertices, clean.faces, bandwidths, distance, at=at)
    results = ariadne(clean, bandwidths, distance, tolerance=tolerance)
    checked = slice(None) if at is None else at
    for result, (total, curvature, local) in zip(results, expected, strict=True):
        if at is None:
            assert result.total == pytest.approx(total, rel=total_rel)
        else:
            # The local energies (curvature x the oracle's vertex area) are checked below.
            assert result.total == pytest.approx(result.local_energy.sum(), rel=1e-13)
        np.testing.assert_allclose(
            result.curvature[checked], curvature[checked], rtol=0, atol=1e-13
        )
        # Vertex areas: Heron's formula in the oracle, cross products in the engine.
        np.testing.assert_allclose(
            result.local_energy[checked], local[checked], rtol=1e-12, atol=1e-13 / n
        )


def bumpy_surface(seed=0, n=14):
    """An open surface with curvature everywhere and irregular triangles."""
    vertices, faces = grid(n)
    rng = np.random.default_rng(seed)
    vertices[:, :2] += rng.uniform(-0.02, 0.02, (len(vertices), 2))
    x, y = vertices[:, 0], vertices[:, 1]
    vertices[:, 2] = 0.3 * np.sin(3 * x) * np.cos(2 * y) + 0.1 * x * x
    return vertices, faces


@pytest.mark.parametrize("distance", DISTANCES)
def test_engine_matches_oracle_on_synthetic_meshes(distance):
    # Untruncated: on these small, nearly flat meshes the weights below 1e-16 that the
    # default drops move totals by up to 5e-11 (the truncation test bounds that effect).
    # The nearly flat bumpy surface has a small total: 1e-12 relative is 4e-16 per vertex.
    for vertices, faces in (bumpy_surface(), icosphere(2)):
        assert_matches_oracle(
            clean_mesh(Mesh(vertices, faces)), distance, tolerance=0, total_rel=1e-12
        )


@pytest.mark.slow
@pytest.mark.parametrize("distance", DISTANCES)
@pytest.mark.parametrize("name", data_mesh_names())
def test_engine_matches_oracle_on_data_meshes(name, distance):
    # The literal oracle is quadratic (a dense n x n distance matrix): meshes above 2,000
    # vertices are checked at 1,000 of them, each over the whole mesh.
    clean = clean_mesh(load_mesh(data_mesh(name)))
    assert_matches_oracle(clean, distance, sample=1000 if clean.n_vertices > 2000 else None)


@pytest.mark.parametrize(
    ("distance", "matlab_value"),
    [("geodesic", 0.0712589537878), ("euclidean", 0.1054873495696)],
)
def test_matlab_reference_value_on_its_demo_molar(distance, matlab_value):
    # Values printed by the original MATLAB ariaDNE for its demo mesh data.ply at 0.08.
    mesh = load_mesh(data_mesh("callicebus_ariadne.ply"))
    (result,) = ariadne(mesh, 0.08, distance)
    assert result.total == pytest.approx(matlab_value, rel=1e-9)


@pytest.mark.parametrize("distance", DISTANCES)
def test_rotation_translation_and_scale_do_not_change_ariadne(distance):
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    rotation, _ = np.linalg.qr(np.random.default_rng(3).normal(size=(3, 3)))
    if np.linalg.det(rotation) < 0:
        rotation[:, 0] *= -1
    moved = Mesh(37.0 * mesh.vertices @ rotation.T + [120.0, -40.0, 7.5], mesh.faces)
    for before, after in zip(
        ariadne(mesh, distance=distance), ariadne(moved, distance=distance), strict=True
    ):
        assert after.total == pytest.approx(before.total, rel=1e-9)
        assert after.convex == pytest.approx(before.convex, rel=1e-9)


def test_sphere_is_convex_and_its_inside_out_copy_concave():
    vertices, faces = icosphere(3)
    (outward,) = ariadne(Mesh(vertices, faces), 0.1)
    (inward,) = ariadne(Mesh(vertices, faces[:, ::-1]), 0.1)
    assert outward.is_convex.all() and not inward.is_convex.any()
    assert outward.convex == outward.total and outward.concave == 0
    assert inward.concave == inward.total and inward.convex == 0
    assert inward.total == pytest.approx(outward.total, rel=1e-12)
    # Chosen normals follow the winding.
    assert (np.sum(outward.normals * vertices, axis=1) > 0.99).all()


def test_signed_parts_add_up_on_a_real_molar():
    (result,) = ariadne(load_mesh(data_mesh("molar_Tooth.ply")), 0.08)
    assert result.convex + result.concave == pytest.approx(result.total, rel=1e-14)
    assert result.convex > result.concave > 0


def test_flat_plane_has_no_energy():
    vertices, faces = grid(12)
    for result in ariadne(Mesh(vertices, faces), distance="euclidean"):
        assert result.total < 1e-20


def test_geodesic_neighbourhoods_stay_in_their_component():
    vertices, faces = icosphere(2)
    single = ariadne(Mesh(vertices, faces), 0.12, "geodesic")[0]
    # A second sphere 0.05 away in the unit-area frame of the pair.
    pair = Mesh(np.vstack([vertices, vertices + [2.1, 0, 0]]), np.vstack([faces, faces + 162]))
    with pytest.warns(UserWarning, match="2 connected components"):
        (geodesic,) = ariadne(pair, 0.12 / np.sqrt(2), "geodesic")
    with pytest.warns(UserWarning):
        (euclidean,) = ariadne(pair, 0.12 / np.sqrt(2), "euclidean")
    # Scaling a pair of spheres to unit area halves each sphere's area: the bandwidth
    # shrinks by sqrt(2) and each component alone gives the single sphere's curvature.
    np.testing.assert_allclose(geodesic.curvature[:162], single.curvature, rtol=1e-9)
    assert not np.allclose(euclidean.curvature[:162], single.curvature, rtol=1e-3)


def test_many_bandwidths_in_one_call_equal_separate_calls():
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    together = ariadne(mesh, DEFAULT_BANDWIDTHS, "geodesic")
    for result in together:
        (alone,) = ariadne(mesh, result.bandwidth, "geodesic")
        assert alone.total == pytest.approx(result.total, rel=1e-12)


def test_truncation_keeps_results_within_1e9_of_untruncated():
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    for distance in DISTANCES:
        exact = ariadne(clean, distance=distance, tolerance=0)
        default = ariadne(clean, distance=distance)
        for a, b in zip(exact, default, strict=True):
            assert b.total == pytest.approx(a.total, rel=1e-9)


def test_block_size_does_not_change_the_numpy_engine():
    clean = clean_mesh(Mesh(*bumpy_surface(1)))
    (reference,) = ariadne(clean, 0.06, "geodesic", engine="numpy")
    for block_size in (1, 7, 1000):
        (result,) = ariadne(clean, 0.06, "geodesic", block_size=block_size, engine="numpy")
        np.testing.assert_allclose(result.curvature, reference.curvature, rtol=1e-10, atol=1e-13)


def test_worker_processes_give_the_same_result_in_the_numpy_engine():
    clean = clean_mesh(load_mesh(data_mesh("Cercocebus_atys_89373.ply")))
    alone = ariadne(clean, (0.04, 0.1), "euclidean", engine="numpy")
    shared = ariadne(clean, (0.04, 0.1), "euclidean", workers=2, engine="numpy")
    # The workers' partial sums are added in another order, and their BLAS runs on one
    # thread: equal to rounding, as for another block size (2.3e-12 seen with NumPy 2.4).
    for a, b in zip(alone, shared, strict=True):
        np.testing.assert_allclose(b.curvature, a.curvature, rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("distance", DISTANCES)
def test_compiled_engine_gives_the_same_bits_with_any_number_of_threads(distance):
    # Each vertex's sums are made by one thread, in one order, whatever the sharing.
    clean = clean_mesh(load_mesh(data_mesh("signdne_normal.ply")))
    alone = ariadne(clean, (0.02, 0.12), distance, workers=1)
    for workers in (2, 3):
        for a, b in zip(
            alone, ariadne(clean, (0.02, 0.12), distance, workers=workers), strict=True
        ):
            assert b.total == a.total
            np.testing.assert_array_equal(b.curvature, a.curvature)
            np.testing.assert_array_equal(b.normals, a.normals)


def assert_engines_agree(clean, distance, bandwidths=DEFAULT_BANDWIDTHS, **options):
    """Totals and their signed parts within 1e-13 relative; curvature within 1e-12 absolute.

    Per vertex the NumPy engine is the less exact of the two: it moves moments taken from a
    block centre to each vertex, which costs up to ~1e-13 of a curvature's scale (both are
    checked against the literal oracle, where the compiled one is within ~1e-14).
    """
    compiled = ariadne(clean, bandwidths, distance, **options)
    reference = ariadne(clean, bandwidths, distance, engine="numpy", **options)
    for a, b in zip(compiled, reference, strict=True):
        assert a.total == pytest.approx(b.total, rel=1e-13)
        assert a.convex == pytest.approx(b.convex, rel=1e-13, abs=1e-13 * b.total)
        assert a.concave == pytest.approx(b.concave, rel=1e-13, abs=1e-13 * b.total)
        np.testing.assert_allclose(a.curvature, b.curvature, rtol=0, atol=1e-12)
        assert (a.is_convex != b.is_convex).mean() < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("distance", DISTANCES)
@pytest.mark.parametrize("name", data_mesh_names())
def test_compiled_engine_matches_numpy_engine_on_data_meshes(name, distance):
    assert_engines_agree(clean_mesh(load_mesh(data_mesh(name))), distance)


@pytest.mark.parametrize("distance", DISTANCES)
def test_compiled_engine_matches_numpy_engine_without_truncation(distance):
    # tolerance 0: every pair, and the geodesic kernel's heap instead of its buckets.
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    assert_engines_agree(clean, distance, tolerance=0)


def test_heap_and_bucket_dijkstra_give_the_same_result(monkeypatch):
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    buckets = ariadne(clean, DEFAULT_BANDWIDTHS, "geodesic")
    ariadne_module = importlib.import_module("dnekit.metrics.ariadne")
    lengths = edge_graph(clean.vertices, clean.faces).data
    assert ariadne_module.bucket_width(lengths, 0.73, clean.n_vertices) > 0
    monkeypatch.setattr(ariadne_module, "MAX_BUCKETS_PER_VERTEX", 0)
    assert ariadne_module.bucket_width(lengths, 0.73, clean.n_vertices) == 0.0
    heap = ariadne(clean, DEFAULT_BANDWIDTHS, "geodesic")
    for a, b in zip(buckets, heap, strict=True):
        assert a.total == pytest.approx(b.total, rel=1e-14)
        np.testing.assert_allclose(a.curvature, b.curvature, rtol=0, atol=1e-14)


def test_numpy_engine_stands_in_where_numba_is_missing(monkeypatch):
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    (reference,) = ariadne(clean, 0.08, "geodesic", engine="numpy")
    # A None entry in sys.modules makes `import dnekit.kernels` raise ImportError.
    monkeypatch.setitem(sys.modules, "dnekit.kernels", None)
    with pytest.warns(RuntimeWarning, match="kernels are unavailable.*using the NumPy engine"):
        (result,) = ariadne(clean, 0.08, "geodesic")
    assert result.total == reference.total


def test_compiled_exp_is_within_an_ulp_of_numpy():
    from dnekit.kernels.vector import _weights

    exponents = np.concatenate(
        [
            -np.geomspace(1e-300, 707.9, 200_000),
            np.random.default_rng(5).uniform(-707.9, 0, 200_000),
            [0.0],
        ]
    )
    out = np.empty_like(exponents)
    _weights(-exponents, len(exponents), 1.0, -np.inf, out)
    expected = np.exp(exponents)
    assert np.all(np.abs(out - expected) <= np.spacing(expected))
    # Not above the threshold, or at most exp(-708) (invisible beside a sum of weights >= 1):
    # left out.
    _weights(np.array([1.0, 2.0, 708.0]), 3, 1.0, -1.5, out)
    assert out[0] == np.exp(-1.0) and out[1] == 0.0
    _weights(np.array([708.0]), 1, 1.0, -np.inf, out)
    assert out[0] == 0.0


def test_vector_weights_are_the_bits_of_the_scalar_exp():
    from dnekit.kernels.vector import WEIGHT_WIDTH, _weights

    # Whole vectors of WEIGHT_WIDTH go through the vector instructions, a shorter tail
    # through the scalar `_exp`: one element at a time is the scalar path for every element.
    rng = np.random.default_rng(11)
    squared = np.concatenate(
        [[0.0, 1.5, 1.5000001, 708.0, 800.0, np.inf, 1e-300, 36.8], rng.uniform(0, 40, 994)]
    )
    assert len(squared) % WEIGHT_WIDTH == 2
    for coefficient, log_threshold in ((1.0, -np.inf), (1.0, -1.5), (25.0, np.log(1e-16))):
        together = np.empty_like(squared)
        _weights(squared, len(squared), coefficient, log_threshold, together)
        alone = np.empty(1)
        for t, value in enumerate(squared):
            _weights(np.array([value]), 1, coefficient, log_threshold, alone)
            assert together[t].tobytes() == alone[0].tobytes(), (t, value, coefficient)
        kept = -squared * coefficient > max(log_threshold, -708.0)
        assert np.all((together > 0) == kept)


def test_cut_thresh_leaves_out_small_weights():
    clean = clean_mesh(Mesh(*bumpy_surface(2)))
    (plain,) = ariadne(clean, 0.1, "euclidean")
    (result,) = ariadne(clean, 0.1, "euclidean", cut_thresh=0.05)
    ((expected_total, curvature, _),) = oracle_ariadne(
        clean.vertices, clean.faces, [0.1], "euclidean", cut_thresh=0.05
    )
    assert result.total == pytest.approx(expected_total, rel=1e-9)
    assert abs(result.total / plain.total - 1) > 1e-3


def test_bandwidth_below_mesh_resolution_is_an_error():
    mesh = Mesh(*bumpy_surface(2), path="coarse.ply")
    with pytest.raises(
        ParameterError,
        match="coarse.ply: at bandwidth 0.08, .* vertices have fewer than 3 neighbours",
    ):
        ariadne(mesh, 0.08, "euclidean", cut_thresh=0.5)


@pytest.mark.parametrize("bandwidth", [0.0, -0.1, float("nan"), float("inf")])
def test_bad_bandwidth_is_rejected(bandwidth):
    mesh = Mesh(*icosphere(1), path="ball.ply")
    with pytest.raises(ParameterError, match="ball.ply: bandwidth must be a positive number"):
        ariadne(mesh, bandwidth)


def test_bad_options_are_rejected():
    mesh = Mesh(*icosphere(1))
    with pytest.raises(ParameterError, match="unknown distance 'manhattan'.*geodesic, euclidean"):
        ariadne(mesh, 0.1, "manhattan")
    with pytest.raises(ParameterError, match="cut_thresh"):
        ariadne(mesh, 0.1, cut_thresh=1.0)


def test_the_compiled_kernels_are_what_ariadne_runs(monkeypatch):
    """ariaDNE's default engine runs dnekit.kernels, not the NumPy fallback (a module moved
    without its kernels' import path would fall back silently: same values, many times
    slower)."""
    import warnings

    kernels = importlib.import_module("dnekit.kernels")
    from dnekit.metrics.ariadne import _kernels

    assert _kernels() is kernels
    calls = {"geodesic_sums": 0, "euclidean_sums": 0}
    for name in calls:
        original = getattr(kernels, name)

        def counted(*args, _name=name, _original=original, **kwargs):
            calls[_name] += 1
            return _original(*args, **kwargs)

        monkeypatch.setattr(kernels, name, counted)
    clean = clean_mesh(load_mesh(data_mesh("signdne_low.ply")))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        (geodesic,) = ariadne(clean, 0.08, "geodesic")
        (euclidean,) = ariadne(clean, 0.08, "euclidean", engine="direct")
    assert calls == {"geodesic_sums": 1, "euclidean_sums": 1}
    (reference,) = ariadne(clean, 0.08, "geodesic", engine="numpy")
    assert geodesic.total == pytest.approx(reference.total, rel=1e-12)
