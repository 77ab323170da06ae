import csv

import numpy as np
import pytest

from dnekit import ParameterError, load_mesh
from dnekit.cli import main
from dnekit.mesh.geometry import boundary_edges, connected_components, face_areas
from dnekit.metrics.ariadne import ariadne
from dnekit.metrics.dne import dne
from dnekit.study.synthetic import (
    GENERA,
    MolarParameters,
    sin_surface,
    synthetic_molar,
    synthetic_sample,
)


def test_sin_surface_is_the_papers_construction():
    surface = sin_surface(2000, seed=3)
    x, y, z = surface.vertices.T
    assert surface.n_vertices == 2000
    assert (0 <= x).all() and (x <= 1).all() and (0 <= y).all() and (y <= 1).all()
    np.testing.assert_allclose(z, 0.3 * np.sin(2 * x) * np.sin(2 * y))
    # A Delaunay triangulation of n points with h on the hull has 2n - 2 - h triangles.
    hull = len(np.unique(boundary_edges(surface.faces)))
    assert surface.n_faces == 2 * 2000 - 2 - hull
    corners = surface.vertices[surface.faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    assert (normals[:, 2] > 0).all()
    np.testing.assert_array_equal(sin_surface(2000, 3).vertices, surface.vertices)
    assert not np.array_equal(sin_surface(2000, 4).vertices, surface.vertices)
    with pytest.raises(ParameterError, match="at least 3 points"):
        sin_surface(2)


@pytest.mark.parametrize("genus", list(GENERA))
def test_synthetic_molar_is_an_open_manifold_crown(genus):
    mesh = synthetic_molar(GENERA[genus][1], 60_000, seed=5)
    assert 60_000 <= mesh.n_faces <= 61_500
    pairs = np.sort(
        np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]),
        axis=1,
    )
    assert np.unique(pairs, axis=0, return_counts=True)[1].max() == 2
    assert connected_components(mesh.faces, mesh.n_vertices)[0] == 1
    assert len(boundary_edges(mesh.faces)) > 0
    areas = face_areas(mesh.vertices, mesh.faces)
    assert areas.min() > 0.3 * areas.mean()  # near-uniform: no slivers
    extent = np.ptp(mesh.vertices, axis=0)
    assert 2.5 < extent[:2].max() < 6 and 1 < extent[2] < 5  # millimetre-like


def test_placement_changes_position_but_not_the_metrics():
    params = GENERA["synthetic_callicebus"][1]
    placed = synthetic_molar(params, 8000, seed=2)
    aligned = synthetic_molar(params, 8000, seed=2, place=False)
    assert not np.allclose(placed.vertices, aligned.vertices)
    (a,), (b,) = ariadne(placed, 0.08, "euclidean"), ariadne(aligned, 0.08, "euclidean")
    assert a.total == pytest.approx(b.total, rel=1e-9)
    assert dne(placed, preset="morphotester").dne == pytest.approx(
        dne(aligned, preset="morphotester").dne, rel=1e-6
    )


def test_diets_differ_in_ariadne():
    values = {
        g: ariadne(synthetic_molar(p, 12_000, seed=1), 0.08, "euclidean")[0].total
        for g, (_, p) in GENERA.items()
    }
    assert values["synthetic_alouatta"] > 1.5 * values["synthetic_ateles"]
    assert values["synthetic_saimiri"] > 1.5 * values["synthetic_pithecia"]


def test_too_small_a_face_budget_and_bad_parameters_are_errors():
    with pytest.raises(ParameterError, match="500 faces cannot resolve this crown"):
        synthetic_molar(GENERA["synthetic_chiropotes"][1], 500)
    with pytest.raises(ParameterError, match="n_cusps must be 4 or 5"):
        MolarParameters(n_cusps=6)
    with pytest.raises(ParameterError, match="cusp_width must be positive"):
        MolarParameters(cusp_width=0)
    with pytest.raises(TypeError):
        MolarParameters(cusp_colour=1)


def test_sample_sheet_and_files_are_labelled_synthetic(tmp_path):
    sheet = synthetic_sample(tmp_path, seed=11, individuals=2, n_faces=12_000)
    with open(sheet, newline="") as stream:
        rows = list(csv.DictReader(stream, delimiter="\t"))
    assert len(rows) == 14
    assert list(rows[0])[:5] == ["specimen_id", "path", "genus", "diet", "source"]
    assert {r["source"] for r in rows} == {"synthetic"}
    assert sorted({r["diet"] for r in rows}) == [
        "folivore",
        "frugivore",
        "hard-object",
        "insectivore",
    ]
    assert all(r["specimen_id"].startswith("synthetic_") for r in rows)
    assert load_mesh(tmp_path / rows[0]["path"]).n_faces >= 11_700
    again = tmp_path / "again"
    synthetic_sample(again, seed=11, individuals=2, n_faces=12_000)
    assert (again / rows[3]["path"]).read_bytes() == (tmp_path / rows[3]["path"]).read_bytes()


def test_synth_commands(tmp_path):
    assert main(["synth", "sin", str(tmp_path / "sin.ply"), "--seed", "1", "--points", "300"]) == 0
    assert load_mesh(tmp_path / "sin.ply").n_vertices == 300
    assert (
        main(
            [
                "synth",
                "molars",
                str(tmp_path / "m"),
                "--seed",
                "2",
                "--individuals",
                "1",
                "--faces",
                "12000",
            ]
        )
        == 0
    )
    assert len(list((tmp_path / "m").glob("synthetic_*.ply"))) == 7


def test_trimmed_sin_surfaces_have_no_sliver_tilted_vertex():
    from dnekit.study.experiments import replicate_seed
    from dnekit.study.experiments.perturbations import SLIVER_CURVATURE

    # The study's own seeds: 2 of these 20 literal surfaces have a vertex that a hull
    # sliver tilts; no trimmed one does.
    counts = {}
    for construction in ("literal", "trimmed"):
        counts[construction] = 0
        for replicate in range(20):
            surface = sin_surface(2000, replicate_seed(20190401, "sin", replicate), construction)
            (result,) = ariadne(surface, 0.08, "geodesic")
            counts[construction] += int((result.curvature > SLIVER_CURVATURE).any())
            if construction == "trimmed":
                x, y, z = surface.vertices.T
                assert (0 <= x).all() and (x <= 1).all() and (0 <= y).all() and (y <= 1).all()
                np.testing.assert_allclose(z, 0.3 * np.sin(2 * x) * np.sin(2 * y))
                assert 1950 <= surface.n_vertices <= 2000
    assert counts == {"literal": 2, "trimmed": 0}
    with pytest.raises(ParameterError, match="choose one of literal, trimmed"):
        sin_surface(100, 1, "convex")


def smoothing_ratios(mesh):
    from dnekit.prep import smooth

    raw = dne(mesh).dne
    return [
        dne(smooth(mesh, method, 3)).dne / raw for method in ("hc_laplacian", "implicit_fairing")
    ]


@pytest.mark.parametrize("genus", sorted(GENERA))
def test_smoothing_lowers_dne_of_every_genus_as_on_real_teeth(genus):
    from dnekit.prep import decimate
    from dnekit.study.synthetic import DEFAULT_ROUGHNESS

    # As the workflow prepares it: generated rough at 60,000 faces, decimated to 10,000.
    mesh = decimate(
        synthetic_molar(GENERA[genus][1], 60_000, seed=4, roughness=DEFAULT_ROUGHNESS), 10_000
    )
    hc, fairing = smoothing_ratios(mesh)
    # On the shared real teeth HC Laplacian x3 leaves DNE at 0.36-0.81 of raw and
    # MorphoTester's fairing x3 at 0.48-0.85 (README, benchmarks/check_synthetic_sample.py).
    assert 0.36 <= hc <= 0.81, hc
    assert 0.48 <= fairing <= 0.85, fairing


def test_roughness_gives_smoothing_something_to_remove():
    from dnekit.prep import decimate
    from dnekit.study.synthetic import DEFAULT_ROUGHNESS, Roughness

    params = GENERA["synthetic_ateles"][1]
    ratios = {
        label: smoothing_ratios(
            decimate(synthetic_molar(params, 30_000, seed=4, roughness=roughness), 10_000)
        )
        for label, roughness in (("smooth", None), ("rough", DEFAULT_ROUGHNESS))
    }
    assert ratios["smooth"][0] > ratios["rough"][0] + 0.2
    # Seeded, and zero amplitude is no roughness at all.
    first, again = (synthetic_molar(params, 8000, 4, roughness=DEFAULT_ROUGHNESS) for _ in range(2))
    np.testing.assert_array_equal(first.vertices, again.vertices)
    flat = synthetic_molar(params, 8000, 4, roughness=Roughness(0.0))
    np.testing.assert_array_equal(flat.vertices, synthetic_molar(params, 8000, 4).vertices)
    with pytest.raises(ParameterError, match="amplitude must not be negative"):
        Roughness(-1.0)
