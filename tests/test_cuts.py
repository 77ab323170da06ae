"""Cuts and crops (`dnekit.prep.cutting`, `dnekit prep cut|crop|border`): molaR 6.0's plane
cut (its meshClip, run by tools/networks_reference.R) and doolkit 1.42's dkcrop() and
dkborder(), against the released programs' values (tests/data/networks) and constructed
cases."""

from pathlib import Path

import numpy as np
import pytest

from conftest import data_mesh, networks_reference, reference_mesh
from dnekit.cli import main
from dnekit.errors import ParameterError
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.geometry import face_cross_products
from dnekit.mesh.rvcg import rvcg_read, vcg_face_areas
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics import networks
from dnekit.prep import cutting

ROOT = Path(__file__).resolve().parents[1]
DOOLKIT = ROOT / "tests" / "data" / "doolkit"


def area(mesh) -> float:
    return float(vcg_face_areas(mesh.vertices, mesh.faces).sum())


def test_a_plane_cut_keeps_the_area_splits_crossing_faces_and_keeps_their_winding():
    V, F = icosphere(3)
    sphere = Mesh(V, F)
    cut = cutting.plane_cut(sphere, (0.3, -0.2, 1.0, -0.25))
    whole = np.linalg.norm(face_cross_products(V, F), axis=1).sum() / 2
    parts = [np.linalg.norm(face_cross_products(m.vertices, m.faces), axis=1).sum() / 2
             for m in (cut.above, cut.below)]  # fmt: skip
    assert sum(parts) == pytest.approx(whole, rel=1e-13)
    n = np.array([0.3, -0.2, 1.0])
    above = cut.above.vertices @ n - 0.25
    below = cut.below.vertices @ n - 0.25
    assert above.min() > -1e-15 and below.max() < 1e-15
    # The new vertices lie on the plane; the outward normals stay outward.
    for part in (cut.above, cut.below):
        centres = part.vertices[part.faces].mean(axis=1)
        assert (
            np.einsum("ij,ij->i", face_cross_products(part.vertices, part.faces), centres) > 0
        ).all()
    # Each crossing face is split into three: one on one side, two on the other.
    codes = (V @ n - 0.25 >= 0)[F]
    crossing = int((codes.any(axis=1) & ~codes.all(axis=1)).sum())
    whole_faces = int(codes.all(axis=1).sum()) + int((~codes.any(axis=1)).sum())
    assert len(cut.above.faces) + len(cut.below.faces) == whole_faces + 3 * crossing


def test_a_plane_through_vertices_leaves_no_zero_area_face_and_one_side_whole():
    V, F = grid(4)  # vertices at x = 0, 0.25, ..., 1
    cut = cutting.plane_cut(Mesh(V, F), cutting.parse_plane("x=0.5"))
    assert len(cut.above.faces) == len(cut.below.faces) == 16  # along grid lines: no split
    assert (vcg_face_areas(cut.above.vertices, cut.above.faces) > 0).all()
    assert area(cut.above) == area(cut.below) == pytest.approx(0.5, abs=1e-12)
    # A side no face reaches is None, the other the mesh as it was.
    everything = cutting.plane_cut(Mesh(V, F), cutting.parse_plane("z=-1"))
    assert everything.below is None and np.array_equal(everything.above.faces, F)


def test_planes_are_read_from_text_and_a_bad_one_is_refused():
    assert cutting.parse_plane("Y = -2") == (0.0, 1.0, 0.0, 2.0)
    assert cutting.axis_plane("z", 3.0, flip=True) == (0.0, 0.0, -1.0, 3.0)
    for bad in ("w=1", "z=", "1,2,3", "0,0,0,1", "z=nan", "a,b,c,d"):
        with pytest.raises(ParameterError, match="a plane is"):
            cutting.parse_plane(bad)


def test_plane_cuts_agree_with_molars_meshclip():
    rows = networks_reference("plane_cut.tsv")
    assert len(rows) >= 24
    meshes = {}
    for row in rows:
        name = row["mesh"]
        if row["side"].startswith("error:"):  # molaR fails on this cut (see SOURCES.md)
            continue
        if name not in meshes:
            meshes[name] = rvcg_read(load_mesh(reference_mesh(name)))
        plane = tuple(float(row[k]) for k in "abcd")
        cut = cutting.plane_cut(meshes[name], plane)
        side = cut.above if row["side"] == "meshA" else cut.below
        where = f"{name} plane {plane} {row['side']}"
        if int(row["n_faces"]) == 0:
            assert side is None, where
            continue
        assert (len(side.vertices), len(side.faces)) == (
            int(row["n_vertices"]),
            int(row["n_faces"]),
        ), where
        assert area(side) == pytest.approx(float(row["area"]), rel=1e-12), where
        for column, axis in (("x_sum", 0), ("z_sum", 2)):
            assert side.vertices[:, axis].sum() == pytest.approx(float(row[column]), rel=1e-12)


def test_dkborder_and_dkcrop_agree_with_doolkit():
    for row in networks_reference("dkborder.tsv"):
        mesh = rvcg_read(load_mesh(reference_mesh(row["mesh"])))
        want = [int(f) - 1 for f in row["faces"].split()]
        assert cutting.border_faces(mesh).tolist() == want, row["mesh"]
    rows = networks_reference("dkcrop.tsv")
    assert rows
    for row in rows:
        mesh = rvcg_read(load_mesh(reference_mesh(row["mesh"])))
        values = networks.face_values(mesh, "elevation")
        threshold = float(row["threshold"])
        if row["selection"].endswith("above median"):
            cropped = cutting.crop_by_value(mesh, values, above=threshold)
        else:  # doolkit's selection: elevation <= median
            cropped = cutting.crop(mesh, np.flatnonzero(values <= threshold))
        assert (len(cropped.vertices), len(cropped.faces)) == (
            int(row["n_vertices"]),
            int(row["n_faces"]),
        ), row["mesh"]
        assert area(cropped) == pytest.approx(float(row["area"]), rel=1e-12)
        assert cropped.vertices[:, 2].sum() == pytest.approx(float(row["z_sum"]), rel=1e-12)


def test_prep_cut_writes_both_sides_or_none_and_refuses_an_empty_side(tmp_path, capsys):
    tooth = str(data_mesh("molar_Tooth.ply"))
    kept, other = tmp_path / "crown.ply", tmp_path / "rest.ply"
    command = ["prep", "cut", tooth, str(kept), "--plane", "z=1", "--other", str(other)]
    assert main(command) == 0
    crown, rest = load_mesh(kept), load_mesh(other)
    assert crown.vertices[:, 2].min() >= 1 - 1e-12 and rest.vertices[:, 2].max() <= 1 + 1e-12
    below = tmp_path / "below.ply"
    assert main(["prep", "cut", tooth, str(below), "--plane", "z=1", "--keep", "below"]) == 0
    assert load_mesh(below).n_faces == rest.n_faces
    for path in (kept, other):
        path.unlink()
    assert main(["prep", "cut", tooth, str(kept), "--plane", "z=1000", "--other", str(other)]) == 1
    assert "no face lies above the plane z=1000" in capsys.readouterr().err
    assert not kept.exists() and not other.exists()


def test_prep_crop_and_border_write_doolkits_meshes(tmp_path):
    cusp = DOOLKIT / "doolkit_cusp.ply"
    mesh = rvcg_read(load_mesh(cusp))
    values = networks.face_values(mesh, "elevation")
    out = tmp_path / "top.ply"
    assert main(["prep", "crop", str(cusp), str(out), "--by", "elevation", "--above", "1"]) == 0
    assert load_mesh(out).n_faces == int((values > 1).sum())
    inner = tmp_path / "inner.ply"
    assert main(["prep", "border", str(cusp), str(inner), "--remove"]) == 0
    whole = load_mesh(cusp)
    assert load_mesh(inner).n_faces == whole.n_faces - len(cutting.border_faces(whole))
    with pytest.raises(ParameterError, match="a threshold"):
        cutting.crop_by_value(mesh, values)


def test_prep_cut_refuses_an_other_side_that_is_the_input_or_the_output(tmp_path, capsys):
    tooth = tmp_path / "tooth.ply"
    tooth.write_bytes(data_mesh("molar_Tooth.ply").read_bytes())
    kept = tmp_path / "crown.ply"
    before = tooth.read_bytes()
    for other, said in ((tooth, "would overwrite the input"), (kept, "OUT is also --other")):
        assert main(["prep", "cut", str(tooth), str(kept), "--plane", "z=1", "--other",
                     str(other)]) == 1  # fmt: skip
        assert said in capsys.readouterr().err
        assert not kept.exists() and tooth.read_bytes() == before
