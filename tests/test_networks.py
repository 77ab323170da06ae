"""Patches of any face value (`dnekit.metrics.networks`, `dnekit patches`): doolkit 1.42's
poly.network() and molaR 6.0's OPCbinareas(), against the released programs' values
(tests/data/networks, made by tools/networks_reference.R) and constructed cases."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from conftest import networks_reference, reference_mesh
from dnekit.cli import main
from dnekit.errors import ParameterError
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.rvcg import rvcg_read
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics import networks

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "networks"
DOOLKIT = ROOT / "tests" / "data" / "doolkit"


def rows_of_grid():
    """grid(3): 18 faces in three rows of 6 across Y; each face's row (0, 1, 2)."""
    V, F = grid(3)
    return F, np.floor(V[F][:, :, 1].mean(axis=1) * 3).astype(int)


def test_patches_join_faces_across_edges_and_a_bin_holds_both_its_ends():
    F, row = rows_of_grid()
    values = np.array([1.0, 2.0, 3.0])[row]
    low = networks.polygon_networks(F, values, 0.0, 2.0)
    assert low.n_patches == 1 and low.sizes.tolist() == [12]  # rows 1 and 2 touch
    assert networks.polygon_networks(F, values, 2.0, 3.0).sizes.tolist() == [12]
    # Rows 1 and 3 do not touch: two patches, numbered by their first face.
    apart = np.array([1.0, 5.0, 1.0])[row]
    result = networks.polygon_networks(F, apart, 0, 2, face_areas=np.full(18, 0.5))
    assert result.sizes.tolist() == [6, 6] and result.areas.tolist() == [3.0, 3.0]
    first = 1 if row[np.flatnonzero(row != 1)[0]] == 0 else 2
    assert result.patch.tolist() == [0 if r == 1 else (first if r == 0 else 3 - first) for r in row]


def test_small_patches_are_not_counted_and_a_face_without_a_value_is_in_none():
    from dnekit.metrics.opc import face_adjacency

    V, F = grid(3)
    a, b = face_adjacency(F).pairs[0]  # two faces that share an edge
    alone = next(f for f in range(18) if not set(F[f]) & (set(F[a]) | set(F[b])))
    values = np.full(18, 9.0)
    values[[a, b, alone]] = 1.0
    assert networks.polygon_networks(F, values, 0, 2).n_patches == 0  # min 3 faces
    two = networks.polygon_networks(F, values, 0, 2, min_faces=2)
    assert two.sizes.tolist() == [2]
    one = networks.polygon_networks(F, values, 0, 2, min_faces=1)
    assert sorted(one.sizes.tolist()) == [1, 2] and one.patch[alone] > 0
    values[a] = math.nan
    assert networks.polygon_networks(F, values, 0, 2, min_faces=1).sizes.tolist() == [1, 1]
    with pytest.raises(ParameterError, match="lower <= upper"):
        networks.polygon_networks(F, values, 2, 0)
    with pytest.raises(ParameterError, match="at least 1 face"):
        networks.polygon_networks(F, values, 0, 2, min_faces=0)


def test_orientation_is_doolkits_bearing_and_bins_split_the_sphere_evenly():
    V, F = icosphere(3)
    bearings = networks.face_orientations(Mesh(V, F))
    assert bearings.min() >= 0 and bearings.max() < 360
    centres = V[F].mean(axis=1)
    expected = np.degrees(np.arctan2(centres[:, 0], centres[:, 1])) % 360
    close = np.abs(((bearings - expected) + 180) % 360 - 180)
    assert np.median(close) < 1.0
    areas = [p.areas.sum() for p in networks.patches_by_bins(Mesh(V, F), "orientation", 4)]
    assert np.allclose(areas, areas[0], rtol=0.1)  # a sphere faces every way alike
    # A face of zero area has Morpho's normal (0, 0, 0): bearing 0.
    flat = Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), np.array([[0, 1, 2]]))
    assert networks.face_orientations(flat).tolist() == [0.0]


def test_poly_network_agrees_with_doolkit_patch_by_patch():
    rows = networks_reference("poly_network.tsv")
    assert len(rows) >= 100
    meshes = {}
    for row in rows:
        name = row["mesh"]
        if name not in meshes:
            meshes[name] = rvcg_read(load_mesh(reference_mesh(name)))
        mesh = meshes[name]
        values = networks.face_values(mesh, row["by"])
        from dnekit.mesh.rvcg import vcg_face_areas

        got = networks.polygon_networks(
            mesh.faces,
            values,
            float(row["lower"]),
            float(row["upper"]),
            int(row["min_size"]),
            vcg_face_areas(mesh.vertices, mesh.faces),
        )
        where = f"{name} {row['by']} bin {row['bin']} min {row['min_size']}"
        assert got.n_patches == int(row["n_patches"]), where
        want_sizes = [int(s) for s in row["sizes"].split()]
        assert sorted(got.sizes.tolist(), reverse=True) == want_sizes, where
        assert got.areas.sum() == pytest.approx(float(row["area"]), rel=1e-12, abs=1e-12), where


def test_bin_edges_are_doolkits_and_follow_the_value():
    rows = [r for r in networks_reference("poly_network.tsv") if r["min_size"] == "3"]
    for name in {r["mesh"] for r in rows}:
        mesh = rvcg_read(load_mesh(reference_mesh(name)))
        for by in ("slope", "orientation", "elevation"):
            mine = [r for r in rows if r["mesh"] == name and r["by"] == by]
            values = networks.face_values(mesh, by)
            edges = networks.bin_edges(values, by, len(mine))
            assert edges.tolist() == [float(r["lower"]) for r in mine] + [float(mine[-1]["upper"])]


def test_opc_bin_areas_agree_with_molars_including_its_choice_of_test():
    rows = networks_reference("opcbinareas.tsv")
    cases = {}
    for row in rows:
        key = (row["mesh"], float(row["rotation"]), int(float(row["minimum_faces"])),
               float(row["minimum_area"]))  # fmt: skip
        cases.setdefault(key, {})[row["bin"]] = float(row["area"])
    assert len(cases) >= 10
    meshes = {}
    for (name, rotation, min_faces, min_area), want in cases.items():
        if name not in meshes:
            meshes[name] = rvcg_read(load_mesh(reference_mesh(name)))
        got = networks.opc_bin_areas(meshes[name], rotation, min_faces, min_area)
        where = f"{name} rotation {rotation} faces {min_faces} area {min_area}"
        if set(want) == {""}:  # molaR: no test chosen, its bins unnamed and 0
            assert all(v == 0 for v in got.values()) and all(v == 0 for v in want.values())
            continue
        assert set(got) == {int(b) for b in want}, where
        for b, area in want.items():
            assert got[int(b)] == pytest.approx(area, rel=1e-12, abs=1e-12), where


def test_the_patches_command_writes_a_row_per_bin_or_per_patch(tmp_path):
    path = str(DOOLKIT / "doolkit_complex.ply")
    out = tmp_path / "bins.csv"
    assert main(["patches", path, "--by", "orientation", "--bins", "8", "-o", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    mesh = rvcg_read(load_mesh(path))
    expected = networks.patches_by_bins(mesh, "orientation", 8)
    assert [int(r["n_patches"]) for r in rows] == [p.n_patches for p in expected]
    assert [r["lower"] for r in rows] == [str(45.0 * k) for k in range(8)]
    assert float(rows[0]["area"]) == expected[0].areas.sum()
    each = tmp_path / "each.csv"
    assert main(["patches", path, "--by", "elevation", "--bins", "2", "--range", "0", "5",
                 "--min-faces", "50", "--each-patch", "-o", str(each)]) == 0  # fmt: skip
    patches = list(csv.DictReader(each.open()))
    by_bins = networks.patches_by_bins(mesh, "elevation", 2, (0, 5), 50)
    assert [int(r["n_faces"]) for r in patches] == [int(s) for p in by_bins for s in p.sizes]
    assert {r["patch"] for r in patches} >= {"1"}


def test_the_patches_command_refuses_a_bad_range_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out.csv"
    path = str(DOOLKIT / "doolkit_cusp.ply")
    assert main(["patches", path, "--by", "slope", "--range", "5", "1", "-o", str(out)]) == 1
    assert "low < high" in capsys.readouterr().err and not out.exists()


def test_at_non_manifold_edges_faces_are_paired_as_doolkit_pairs_them():
    """doolkit's OPC, OPCR and patches on constructed non-manifold surfaces (a fin on a
    sheet, two sheets crossing, three pages of a book), from the released doolkit."""
    import warnings

    from dnekit.mesh.rvcg import vcg_face_areas
    from dnekit.metrics.opc import face_adjacency, linked_pairs, opc_count, opcr

    want = {}
    for row in networks_reference("nonmanifold.tsv"):
        want.setdefault(row["mesh"], {})[row["what"]] = float(row["value"])
    assert set(want) == {f"nonmanifold_{n}.ply" for n in ("fin", "cross", "book")}
    for name, values in want.items():
        mesh = rvcg_read(load_mesh(REFERENCE / name))
        assert len(face_adjacency(mesh.faces).around) > 0  # it is non-manifold
        assert mesh.n_faces == values["n_faces"]
        assert vcg_face_areas(mesh.vertices, mesh.faces).sum() == pytest.approx(
            values["area"], rel=1e-12
        )
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            counted = opc_count(mesh, "doolkit")
        assert any("pairs the mesh's edges two by two" in str(w.message) for w in caught)
        assert counted.opc == values["opc"], name
        assert list(counted.per_bin) == [values[f"opc_bin{k}"] for k in range(1, 9)], name
        assert opc_count(mesh, "doolkit", -45, n_bins=4).opc == values["opc_bins4_rotation_-45"]
        assert opcr(mesh, "doolkit").opcr == values["opcr"], name
        bearings = networks.face_orientations(mesh)
        for k in range(1, 5):
            found = networks.polygon_networks(mesh.faces, bearings, 90.0 * (k - 1), 90.0 * k)
            assert found.n_patches == values[f"poly_network_orientation_{k}_patches"], (name, k)
            assert found.sizes.sum() == values[f"poly_network_orientation_{k}_faces"], (name, k)
    # Joining every two faces of a bin on such an edge (MorphoTester's rule) counts otherwise.
    mesh = rvcg_read(load_mesh(REFERENCE / "nonmanifold_cross.ply"))
    adjacency = face_adjacency(mesh.faces)
    bins = opc_count(mesh, "doolkit").face_bins
    assert not np.array_equal(
        linked_pairs(bins, adjacency, "doolkit"), linked_pairs(bins, adjacency, "morphotester")
    )
