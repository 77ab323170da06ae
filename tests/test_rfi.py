import numpy as np
import pytest

from conftest import conformance_rows, data_mesh, data_mesh_names
from dnekit import Mesh, MeshError, ParameterError, load_mesh
from dnekit.mesh.shapes import grid, hemisphere, icosphere, revolution
from dnekit.metrics import rfi as rfi_module
from dnekit.metrics.rfi import MolarStop, alpha_hull_footprint, projected_area, rfi


def turned(vertices, degrees):
    turn = np.radians(degrees)
    return (
        vertices
        @ np.array([[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]]).T
    )


def test_tooth_areas_match_molar():
    # molaR vignette: RFI(Tooth) three-D area 69.54166; molaR's alpha-hull footprint 21.32687.
    result = rfi(load_mesh(data_mesh("molar_Tooth.ply")))
    assert round(result.area_3d, 5) == 69.54166
    assert result.area_2d == pytest.approx(21.32687, rel=0.02)
    assert result.rfi == pytest.approx(0.5 * np.log(result.area_3d / result.area_2d))


@pytest.mark.parametrize("threads", [2, 3])
def test_union_in_pieces_gives_the_same_area(threads):
    tooth = load_mesh(data_mesh("molar_Tooth.ply"))
    whole = projected_area(tooth.vertices, tooth.faces, method="triangles")
    assert projected_area(
        tooth.vertices, tooth.faces, workers=threads, method="triangles"
    ) == pytest.approx(whole, rel=1e-12)
    # Overlaps across the cut between pieces count once: a sphere's halves both cover the
    # disc, and each piece (a slab in X) holds faces of both halves.
    vertices, faces = icosphere(4)
    assert projected_area(vertices, faces, workers=threads, method="triangles") == pytest.approx(
        projected_area(vertices, faces, method="triangles"), rel=1e-12
    )


@pytest.mark.parametrize("name", data_mesh_names())
def test_outline_gives_the_union_of_the_triangles_on_every_data_mesh(name):
    mesh = load_mesh(data_mesh(name))
    for turned_by in (0.0, 90.0):  # also seen from the side: folds everywhere
        vertices = turned(mesh.vertices, 33.0)
        if turned_by:
            vertices = vertices[:, [0, 2, 1]]
        assert projected_area(vertices, mesh.faces) == pytest.approx(
            projected_area(vertices, mesh.faces, method="triangles"), rel=1e-9
        )


def test_outline_of_folded_and_layered_surfaces():
    # A sheet folded over itself (an overhang): the fold is an outline edge, and the part
    # under the overhang counts once.
    vertices, faces = grid(20)
    x = vertices[:, 0]
    vertices[:, 0] = np.where(x < 0.6, x, 1.2 - x)  # folded back at x = 0.6
    vertices[:, 2] = np.where(x < 0.6, 0.0, 0.1 * (x - 0.6))
    sheet = Mesh(vertices, faces)
    assert projected_area(vertices, faces) == pytest.approx(0.6, rel=1e-12)
    signed = rfi_module._signed_projected_areas(vertices, faces)
    fold = rfi_module.outline_edges(faces, signed)
    assert np.isclose(vertices[fold, 0], 0.6).all(axis=1).sum() == 20  # the fold line
    assert rfi(sheet).area_2d == pytest.approx(0.6, rel=1e-12)
    # Two layers (a sphere, and it again above): the disc, once.
    vertices, faces = icosphere(3)
    double = np.vstack([vertices, vertices + [0.2, 0, 3]])
    both = np.vstack([faces, faces + len(vertices)])
    assert projected_area(double, both) == pytest.approx(
        projected_area(double, both, method="triangles"), rel=1e-12
    )


def test_covered_by_boxes_is_every_point_geos_finds_in_some_triangle(monkeypatch):
    # Each point against the triangles whose bounding box holds it (edges included), then
    # the exact test: the cells an STRtree query of every triangle finds; some points
    # exactly on corners and edges, and collinear triangles that GEOS decides.
    import shapely

    rng = np.random.default_rng(5)
    corners = rng.random((500, 1, 2)) + 0.1 * rng.random((500, 3, 2))
    corners[:20] = corners[:20, :1] + np.array([[0.0, 0.0], [0.05, 0.0], [0.1, 0.0]])
    points = np.vstack(
        [
            rng.random((300, 2)),
            corners[:40, 0],  # on corners
            corners[20:40].mean(axis=1),  # inside
            corners[:20, 0] + [0.025, 0.0],  # on a collinear triangle
            corners[:20, 0] + [0.15, 0.0],  # beyond one, on its line
        ]
    )
    tree = shapely.STRtree(shapely.polygons(corners))
    expected = np.zeros(len(points), dtype=bool)
    expected[tree.query(shapely.points(points), predicate="intersects")[0]] = True
    covered = rfi_module._covered_by_boxes(corners, points)
    assert 50 < expected.sum() < len(points) - 50
    assert np.array_equal(covered, expected)
    assert covered[-40:-20].all()
    # Many points in many boxes: the tree's turn.
    assert rfi_module._covered_by_boxes(corners, rng.random((4000, 2))) is None


def test_the_tree_search_of_covered_cells_gives_the_same_area(monkeypatch):
    vertices, faces = grid(20)
    x = vertices[:, 0]
    vertices[:, 0] = np.where(x < 0.6, x, 1.2 - x)  # a fold: cells on both sides
    vertices[:, 2] = np.where(x < 0.6, 0.0, 0.1 * (x - 0.6))
    double = np.vstack([vertices, vertices + [0.3, 0.2, 1.0]])
    both = np.vstack([faces, faces + len(vertices)])
    searched = projected_area(double, both)
    monkeypatch.setattr(rfi_module, "MAX_BOX_PAIRS_PER_TRIANGLE", -1)
    assert projected_area(double, both) == searched
    assert searched == pytest.approx(projected_area(double, both, method="triangles"), rel=1e-12)


MORPHOTESTER = conformance_rows("morphotester_expected_morphoresults.txt")


@pytest.mark.parametrize("row", MORPHOTESTER, ids=lambda r: r["Filename"])
def test_morphotester_areas_and_ratio(row):
    mesh = load_mesh(data_mesh(row["Filename"]))
    raster = rfi(mesh, projection="raster")
    assert round(raster.area_3d, 3) == float(row["Surface Area"])
    assert raster.area_2d == pytest.approx(float(row["Outline Area"]), rel=0.01)
    assert raster.ratio == pytest.approx(float(row["RFI"]), rel=0.01)
    # The exact footprint is smaller: MorphoTester's outlines add pixels.
    assert rfi(mesh).area_2d < raster.area_2d


def test_projected_area_counts_overlaps_once():
    vertices, faces = icosphere(3)
    # Upper and lower halves both project onto the unit disc.
    assert projected_area(vertices, faces) == pytest.approx(np.pi, rel=0.01)
    doubled = Mesh(np.vstack([vertices, vertices + [0, 0, 5]]), np.vstack([faces, faces + 642]))
    assert projected_area(doubled.vertices, doubled.faces) == pytest.approx(
        projected_area(vertices, faces), rel=1e-12
    )


def test_flat_sheet_has_rfi_zero():
    result = rfi(Mesh(*grid(5)))
    assert result.ratio == pytest.approx(1, rel=1e-12) and abs(result.rfi) < 1e-12


def test_mesh_without_projected_area_is_an_error():
    vertices, faces = grid(3)
    wall = Mesh(vertices[:, [0, 2, 1]], faces, path="wall.ply")
    with pytest.raises(MeshError, match="wall.ply: the projection onto the XY plane has no area"):
        rfi(wall)
    with pytest.raises(ParameterError, match="exact, raster"):
        rfi(Mesh(*grid(3)), projection="pixels")


def test_molar_alpha_hull_footprint_of_tooth():
    # molaR 6.0's built vignette: RFI(Tooth, alpha = 0.08): RFI = 0.5909791,
    # 3D area = 69.54166, 2D area = 21.32687.
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    result = rfi(tooth, "alpha_hull", alpha=0.08)
    assert round(result.rfi, 7) == 0.5909791
    assert round(result.area_3d, 5) == 69.54166
    assert round(result.area_2d, 5) == 21.32687
    assert result.alpha_adjustment_needed is False
    assert rfi(tooth).alpha_adjustment_needed is None
    # molaR 6.0's default alpha is 0.075 (its sources; the vignette's prose says 0.06).
    assert rfi(tooth, "alpha_hull").area_2d != result.area_2d


def test_molar_stops_on_hills():
    # molaR's RFI stops with "alpha adjustment required" on its own Hills.
    hills = load_mesh(data_mesh("molar_Hills.ply"), round_to_declared=True)
    footprint = alpha_hull_footprint(hills.vertices)
    assert footprint.stops
    assert footprint.reason == "alpha adjustment required (a point of the alpha hull is on no arc)"
    assert np.isnan(footprint.area)
    # Hills is a regular grid: molaR's duplicate test drops half its points, which is why.
    assert footprint.n_dropped_distinct > 0.4 * hills.n_vertices
    with pytest.warns(UserWarning, match="molaR's duplicate test left 13860 vertices"):
        with pytest.raises(MolarStop, match="molar_Hills.ply: molaR's RFI stops at alpha 0.075"):
            rfi(hills, "alpha_hull")


def test_alpha_hull_of_analytic_shapes():
    # A flat disk: RFI 0; a hemisphere: ln(sqrt(2 pi) / sqrt(pi)) = ln(2) / 2; a cone of
    # side angle a: ln(1 / cos a) / 2. Turned off the axes, so that no two vertices share
    # an x or a y value (molaR's duplicate test would drop them).
    disk = revolution(np.linspace(0, 1, 40), np.zeros(40), 256)
    dome = hemisphere(48, 128)
    cone = revolution(np.linspace(0, 1, 60), np.linspace(0.5, 0, 60), 256)
    expected = (0.0, 0.5 * np.log(2), 0.5 * np.log(1 / np.cos(np.arctan(0.5))))
    for (vertices, faces), value in zip((disk, dome, cone), expected, strict=True):
        mesh = Mesh(turned(vertices, 7.3), faces)
        for projection in ("exact", "alpha_hull"):
            result = rfi(mesh, projection)
            assert result.rfi == pytest.approx(value, abs=2e-3), projection
            if projection == "alpha_hull":
                assert not result.alpha_adjustment_needed


def test_molar_duplicate_test_is_reproduced_and_reported():
    # On an axis-symmetric mesh many vertices share an x with one vertex and a y with
    # another; molaR drops them from the hull, and dnekit warns.
    # On this coarse dome molaR stops too (R 4.2.2: interp's S-hull, "triangle collapsed!");
    # dnekit, triangulating otherwise, stops at the hull's test.
    vertices, faces = hemisphere(16, 64)
    with pytest.warns(UserWarning, match="molaR's duplicate test left"):
        with pytest.raises(MolarStop, match="alpha adjustment required"):
            rfi(Mesh(vertices, faces), "alpha_hull")


def test_molar_footprint_depends_on_position_the_exact_one_does_not():
    tooth = load_mesh(data_mesh("molar_Tooth.ply"), round_to_declared=True)
    moved = Mesh(tooth.vertices + [100.0, -50.0, 20.0], tooth.faces)
    # molaR's alpha is relative to its position-dependent centroid size.
    assert rfi(moved, "alpha_hull").area_2d == pytest.approx(21.6463, rel=1e-4)
    assert rfi(tooth, "alpha_hull").area_2d == pytest.approx(21.3232, rel=1e-4)
    assert rfi(moved).area_2d == pytest.approx(rfi(tooth).area_2d, rel=1e-12)
    spun = Mesh(turned(tooth.vertices, 30.0), tooth.faces)
    assert rfi(spun).area_2d == pytest.approx(rfi(tooth).area_2d, rel=1e-9)
    # molaR's RFI does not depend on the unit: its 3D area (VCGlib's, in single precision)
    # to the float's rounding
    for scale in (1e-6, 1e6):
        scaled = Mesh(tooth.vertices * scale, tooth.faces)
        assert rfi(scaled, "alpha_hull").rfi == pytest.approx(
            rfi(tooth, "alpha_hull").rfi, rel=1e-7
        )
        assert rfi(scaled, "alpha_hull").area_2d == pytest.approx(
            rfi(tooth, "alpha_hull").area_2d * scale**2, rel=1e-12
        )


def test_closed_surface_has_no_footprint():
    with pytest.raises(MeshError, match="ball.ply: the mesh is a closed surface"):
        rfi(Mesh(*icosphere(2), path="ball.ply"))


def test_the_point_in_triangle_test_is_geos_on_edges_corners_and_slivers():
    # The compiled point-in-triangle test against GEOS's intersects, pair by pair, where the
    # sign decides narrowly: points on the edges and corners of lattice triangles and one
    # unit in the last place beside them, and collinear (degenerate) triangles with points
    # on them and beyond them on their line, which it leaves to GEOS.
    import shapely

    rng = np.random.default_rng(7)
    lattice = rng.integers(0, 4, size=(400, 3, 2)) / 3
    slivers = np.repeat(rng.random((20, 1, 2)), 3, axis=1)
    slivers[:, :, 0] += np.array([0.0, 0.25, 0.5])  # three points on a horizontal line
    corners = np.concatenate([lattice, slivers, rng.random((200, 3, 2))])
    on_lattice = rng.integers(0, 7, size=(300, 2)) / 6
    points = np.concatenate(
        [
            on_lattice,
            np.nextafter(on_lattice, 2.0),
            np.nextafter(on_lattice, -1.0),
            slivers[:, 0] + [0.125, 0.0],  # on a sliver
            slivers[:, 0] + [0.75, 0.0],  # beyond it, on its line
            rng.random((200, 2)),
        ]
    )
    triangle = np.repeat(np.arange(len(corners)), 60)
    cell = rng.integers(0, len(points), size=len(triangle))
    sliver = 400 + np.arange(20)
    triangle = np.concatenate([triangle, sliver, sliver])
    cell = np.concatenate([cell, 900 + np.arange(20), 920 + np.arange(20)])
    from dnekit.kernels.footprint import points_in_triangles

    inside = np.empty(len(triangle), dtype=np.int8)
    points_in_triangles(corners, points, triangle, cell, inside)
    geos = shapely.intersects(shapely.polygons(corners[triangle]), shapely.points(points[cell]))
    decided = inside >= 0
    assert np.array_equal(inside[decided] == 1, geos[decided])
    assert not decided[-40:].any() and decided.mean() > 0.5  # the slivers go to GEOS
    assert geos[-40:-20].all() and not geos[-20:].any()
    assert 1000 < geos.sum() < len(geos) - 1000
