"""The Gauss-transform (NUFFT) engine of Euclidean ariaDNE against the direct engine, and
the cost model that lets `auto` choose between them.

The direct engine agrees with the MATLAB reference to 1.45e-9 (test_paper_values) and with
the literal oracle to 1e-13 (test_ariadne); the transform must agree with it within 1e-9
relative in every vertex's curvature and 1e-12 in the totals, with the same convex flags.
"""

import numpy as np
import pytest

from conftest import data_mesh, data_mesh_names
from dnekit import DEFAULT_BANDWIDTHS, Mesh, ParameterError, clean_mesh, load_mesh
from dnekit.mesh.distances import spatial_order
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics import engine_costs, gauss_transform
from dnekit.metrics.ariadne import ariadne


def assert_transform_agrees(clean, bandwidths, direct=None, transform=None):
    """Curvature within 1e-9 relative at every vertex, totals (and convex, concave parts)
    within 1e-12 relative, the same convex flags."""
    direct = direct or ariadne(clean, bandwidths, "euclidean", engine="direct")
    transform = transform or ariadne(clean, bandwidths, "euclidean", engine="nufft")
    for ours, theirs in zip(transform, direct, strict=True):
        np.testing.assert_allclose(ours.curvature, theirs.curvature, rtol=1e-9, atol=0)
        assert ours.total == pytest.approx(theirs.total, rel=1e-12, abs=0)
        assert ours.convex == pytest.approx(theirs.convex, rel=0, abs=1e-12 * theirs.total)
        assert ours.concave == pytest.approx(theirs.concave, rel=0, abs=1e-12 * theirs.total)
        np.testing.assert_array_equal(ours.is_convex, theirs.is_convex)
        np.testing.assert_allclose(ours.normals, theirs.normals, rtol=0, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", data_mesh_names())
def test_transform_matches_direct_engine_on_data_meshes(name):
    """Every test mesh at every default bandwidth (auto would take the direct engine on
    these 10,000-20,000-face meshes: the transform is forced here, where it is least exact:
    the finest bandwidth's cancellation is the largest)."""
    clean = clean_mesh(load_mesh(data_mesh(name)))
    assert_transform_agrees(clean, DEFAULT_BANDWIDTHS)


def loop_subdivided(name, levels):
    import pymeshlab

    meshes = pymeshlab.MeshSet()
    meshes.load_new_mesh(str(data_mesh(name)))
    meshes.meshing_surface_subdivision_loop(
        iterations=levels, threshold=pymeshlab.PercentageValue(0)
    )
    mesh = meshes.current_mesh()
    return Mesh(mesh.vertex_matrix(), mesh.face_matrix())


@pytest.fixture(scope="module")
def subdivided():
    """signdne_normal Loop-subdivided twice: 128,000 faces, 64,000 vertices."""
    return clean_mesh(loop_subdivided("signdne_normal.ply", 2))


@pytest.mark.slow  # three engines on 64,000 vertices: half a minute
def test_auto_takes_the_transform_for_wide_bandwidths_on_a_subdivided_mesh(subdivided):
    """At 64,000 vertices the model gives the wide bandwidths to the transform; auto's
    values are the transform's for those and the direct engine's (bit for bit) for the
    rest, and the transform agrees with the direct engine."""
    bandwidths = (0.04, 0.08, 0.12)
    ordered = subdivided.vertices[spatial_order(subdivided.vertices)]
    share = engine_costs.transform_share(ordered, bandwidths)
    assert 2 in share
    auto = ariadne(subdivided, bandwidths, "euclidean")
    direct = ariadne(subdivided, bandwidths, "euclidean", engine="direct")
    transform = ariadne(subdivided, bandwidths, "euclidean", engine="nufft")
    for k in range(len(bandwidths)):
        chosen = transform if k in share else direct
        np.testing.assert_array_equal(auto[k].curvature, chosen[k].curvature)
    assert_transform_agrees(subdivided, bandwidths, direct, transform)


def test_auto_keeps_the_direct_engine_on_small_meshes():
    """On a 10,000-face tooth at the six default bandwidths the direct engine is faster: auto
    must give exactly its values (the workflow's tables do not change)."""
    clean = clean_mesh(load_mesh(data_mesh("molar_Tooth.ply")))
    ordered = clean.vertices[spatial_order(clean.vertices)]
    assert engine_costs.transform_share(ordered, DEFAULT_BANDWIDTHS) == []
    auto = ariadne(clean, DEFAULT_BANDWIDTHS, "euclidean")
    direct = ariadne(clean, DEFAULT_BANDWIDTHS, "euclidean", engine="direct")
    for ours, theirs in zip(auto, direct, strict=True):
        np.testing.assert_array_equal(ours.curvature, theirs.curvature)


def test_far_apart_parts_do_not_see_each_other_through_the_period():
    """Two spheres 40 units apart (in the unit-area frame): the periods are padded by the
    truncation radius, so neither part's periodic image comes within reach of the other;
    each sphere's curvature is that of the sphere alone."""
    vertices, faces = icosphere(3)
    far = np.vstack([vertices, vertices + [40.0, 0.0, 0.0]])
    both = np.vstack([faces, faces + len(vertices)])
    clean = clean_mesh(Mesh(far, both))
    assert_transform_agrees(clean, (0.05, 0.1))


def test_one_bandwidth_alone_and_among_several_agree():
    """A bandwidth computed alone and in a group sharing the spreading (other periods,
    other grids) agree with the direct engine, so with each other."""
    vertices, faces = grid(60)
    vertices[:, 2] = 0.2 * np.sin(4 * vertices[:, 0]) * np.cos(3 * vertices[:, 1])
    clean = clean_mesh(Mesh(vertices, faces))
    extent = clean.vertices.max(axis=0) - clean.vertices.min(axis=0)
    groups = gauss_transform.share_groups(extent, (0.06, 0.08, 0.1))
    assert len(groups) == 1 and len(groups[0]) == 3  # the three share one type-1 transform
    alone = ariadne(clean, 0.08, "euclidean", engine="nufft")
    together = ariadne(clean, (0.06, 0.08, 0.1), "euclidean", engine="nufft")
    # Curvatures down to 3e-5 on this gently waved sheet: within 1e-13 absolute.
    np.testing.assert_allclose(alone[0].curvature, together[1].curvature, rtol=1e-9, atol=1e-13)
    assert_transform_agrees(clean, (0.06, 0.08, 0.1), transform=together)


def test_share_groups_split_where_a_shared_grid_would_cost_too_much():
    groups = gauss_transform.share_groups(np.ones(3), DEFAULT_BANDWIDTHS)
    # Every bandwidth in exactly one group, widest first within each.
    assert sorted(k for group in groups for k in group) == list(range(6))
    # The widest first; the finest never on the widest's periods (4.6 times its own grid).
    assert groups[0][0] == 5 and 0 not in groups[0]
    for group in groups:
        assert [DEFAULT_BANDWIDTHS[k] for k in group] == sorted(
            (DEFAULT_BANDWIDTHS[k] for k in group), reverse=True
        )


def test_transform_refuses_what_it_cannot_compute():
    clean = clean_mesh(Mesh(*icosphere(2)))
    with pytest.raises(ParameterError, match="Euclidean ariaDNE only"):
        ariadne(clean, 0.1, "geodesic", engine="nufft")
    with pytest.raises(ParameterError, match="cut_thresh 0"):
        ariadne(clean, 0.1, "euclidean", cut_thresh=0.01, engine="nufft")
    with pytest.raises(ParameterError, match="tolerance"):
        ariadne(clean, 0.1, "euclidean", tolerance=1e-8, engine="nufft")
    # auto falls back to the direct engine for those, exactly.
    (auto,) = ariadne(clean, 0.1, "euclidean", cut_thresh=0.01)
    (direct,) = ariadne(clean, 0.1, "euclidean", cut_thresh=0.01, engine="direct")
    np.testing.assert_array_equal(auto.curvature, direct.curvature)


def test_cost_model_crossover():
    """The model's direct cost grows as n times the neighbours (so as n^2 at a fixed
    bandwidth), the transform's as n plus its grid: the transform wins past a size."""
    extent = np.array([1.0, 0.8, 0.6])
    small, large = 5_000, 1_000_000
    share = 0.2  # a fixed share of the surface within reach
    for n, faster in ((small, "direct"), (large, "nufft")):
        direct = engine_costs.direct_seconds(n, np.array([share * n]))
        transform = engine_costs.transform_seconds(n, extent, [0.1])
        assert (direct < transform) == (faster == "direct"), (n, direct, transform)
