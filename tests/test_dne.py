import numpy as np
import pytest

from conftest import conformance_rows, data_mesh
from dnekit import Mesh, ParameterError, load_mesh
from dnekit.mesh.rvcg import rvcg_read
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics.dne import (
    BOUNDARY,
    DEGENERATE,
    dne,
    dne_options,
    dne_vertex_normals,
    face_energy,
)


def decimals(printed: str) -> int:
    return len(printed.split(".")[1]) if "." in printed else 0


def assert_printed(value: float, printed: str):
    """Equal to `printed` to every digit it shows."""
    assert round(value, decimals(printed)) == float(printed), (value, printed)


def load_for(preset, name):
    """The mesh as each program reads it: molaR through Rvcg (single precision, cleaned),
    MorphoTester at the precision of the text."""
    if preset == "molar":
        return rvcg_read(load_mesh(data_mesh(name), round_to_declared=True))
    return load_mesh(data_mesh(name))


MOLAR_QUANTITIES = {"Surface_DNE": "dne", "Convex_DNE": "convex", "Concave_DNE": "concave"}


@pytest.mark.parametrize(
    "row",
    [r for r in conformance_rows("molaR_vignette.tsv") if r["quantity"] in MOLAR_QUANTITIES],
    ids=lambda r: f"{r['mesh']}-{r['quantity']}",
)
def test_molar_preset_gives_molars_published_values(row):
    result = dne(load_for("molar", row["mesh"]), preset="molar")
    assert_printed(getattr(result, MOLAR_QUANTITIES[row["quantity"]]), row["value"])


MORPHOTESTER = conformance_rows("morphotester_expected_morphoresults.txt")


@pytest.mark.parametrize("row", MORPHOTESTER, ids=lambda r: r["Filename"])
def test_morphotester_preset_gives_morphotesters_expected_dne(row):
    mesh = load_for("morphotester", row["Filename"])
    assert mesh.n_faces == int(row["Mesh Face Number"])
    assert_printed(dne(mesh, preset="morphotester").dne, row["DNE"])


def test_morphotester_outliers_by_energy_times_area():
    # MorphoTester's own unit test expects 247.938 for this molar with outlier type
    # "energy x area" (tests/data/SOURCES.md).
    mesh = load_for("morphotester", "Theropithecus_gelada_1963-58.ply")
    result = dne(mesh, dne_options("morphotester", outlier_by="energy_area"))
    assert round(result.dne, 3) == 247.938


def test_face_energies_match_a_literal_per_face_loop():
    mesh = load_mesh(data_mesh("Cercocebus_atys_89373.ply"))
    normals = dne_vertex_normals(mesh.vertices, mesh.faces, "sum")
    energy, area, *_ = face_energy(mesh.vertices, mesh.faces, normals)
    # MorphoTester's unit test value for face 1 of this molar family is checked through
    # the totals above; here every face is recomputed with an explicit matrix inverse.
    for f in range(0, mesh.n_faces, 7):
        v = mesh.vertices[mesh.faces[f]]
        n = normals[mesh.faces[f]]
        b = np.array([v[1] - v[0], v[2] - v[0]])
        c = np.array([n[1] - n[0], n[2] - n[0]])
        g, h = b @ b.T, c @ c.T
        if abs(np.linalg.det(g)) < 1e-14:
            continue
        assert energy[f] == pytest.approx(np.trace(np.linalg.inv(g) @ h), rel=1e-9)
        assert area[f] == pytest.approx(0.5 * np.sqrt(np.linalg.det(g)), rel=1e-12)


def test_theropithecus_face_matches_morphotesters_unit_test_value():
    # MorphoTester's test_DNE: face 1 has e = 6.276453180651151, area 0.024020901165739069.
    mesh = load_mesh(data_mesh("Theropithecus_gelada_1963-58.ply"))
    energy, area, *_ = face_energy(
        mesh.vertices, mesh.faces, dne_vertex_normals(mesh.vertices, mesh.faces, "sum")
    )
    assert energy[1] == pytest.approx(6.276453180651151, rel=1e-13)
    assert area[1] == pytest.approx(0.024020901165739069, rel=1e-13)


def test_sphere_has_dne_8_pi_and_no_boundary():
    # A closed surface: molaR stops when asked to discard boundary faces; dnekit computes.
    for preset in ("molar", "morphotester"):
        result = dne(Mesh(*icosphere(4)), preset=preset)
        assert result.n_boundary_faces == 0
        assert result.dne == pytest.approx(8 * np.pi, rel=0.01)
        assert result.convex == result.dne


def test_degenerate_faces_are_skipped_and_counted():
    vertices, faces = grid(6)
    faces = np.vstack([faces, [[7, 7, 8]]])
    for preset in ("molar", "morphotester"):
        result = dne(Mesh(vertices, faces), preset=preset)
        assert result.excluded[-1] == DEGENERATE and result.n_degenerate_faces == 1
        assert np.isfinite(result.dne)


def test_boundary_modes():
    vertices, faces = grid(6)
    vertices[:, 2] = np.sin(3 * vertices[:, 0]) * np.cos(2 * vertices[:, 1])
    mesh = Mesh(vertices, faces)
    counts = {
        mode: dne(mesh, dne_options("molar", boundary=mode, outlier_percent=0))
        for mode in ("vertex", "leg", "none")
    }
    # 6 x 6 grid: 24 boundary edges; at two corners one triangle holds two of them, so 22
    # faces have a boundary leg. Faces with any boundary corner: all but the 2 * 4 * 4
    # faces of the inner squares, 72 - 32 = 40.
    assert counts["leg"].n_boundary_faces == 22
    assert counts["vertex"].n_boundary_faces == 40
    assert counts["none"].n_boundary_faces == 0
    assert counts["none"].dne > counts["leg"].dne > counts["vertex"].dne
    assert (counts["vertex"].excluded == BOUNDARY).sum() == 40


def test_separate_outlier_mode_differs_from_pooled():
    mesh = load_for("molar", "molar_Tooth.ply")
    pooled = dne(mesh, dne_options("molar"))
    separate = dne(mesh, dne_options("molar", outlier_mode="separate"))
    assert separate.dne != pooled.dne
    assert separate.n_outlier_faces >= 2


def test_per_face_values_come_back_in_file_units():
    mesh = load_for("molar", "molar_Tooth.ply")
    result = dne(mesh, preset="molar")
    assert result.area.sum() == pytest.approx(69.54166, rel=1e-6)
    assert (result.energy * result.area).sum() == pytest.approx(result.dne, rel=1e-12)


def test_bad_options_list_valid_choices():
    with pytest.raises(
        ParameterError, match="unknown preset 'moler'; choose one of molar, morphotester"
    ):
        dne_options("moler")
    with pytest.raises(
        ParameterError, match="unknown boundary 'edge'; choose one of vertex, leg, none"
    ):
        dne_options("molar", boundary="edge")
    with pytest.raises(ParameterError, match="outlier_percent"):
        dne_options("molar", outlier_percent=120)
