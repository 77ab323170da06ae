"""Enamel thickness from paired surfaces (`dnekit.metrics.thickness`, `dnekit thickness`,
`dnekit map --layer thickness`): doolkit 1.42's oedist() (Morpho's meshDist) on doolkit's
Pongo pair (tests/data/networks, made by tools/networks_reference.R) and shells of known
thickness."""

import csv
from pathlib import Path

import numpy as np
import pytest

from dnekit.cli import main
from dnekit.errors import MeshError, ParameterError
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.rvcg import rvcg_read, vcg_vertex_normals
from dnekit.mesh.shapes import grid
from dnekit.metrics.thickness import thickness

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "networks"
DOOLKIT = ROOT / "tests" / "data" / "doolkit"
OES = DOOLKIT / "doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply"
EDJ = DOOLKIT / "doolkit_Pongo_pygmaeus_SMF-1117_DE_50k.ply"


def bumpy_shell(turn: np.ndarray | None = None):
    """An outer surface of heights 0.3 + 0.1 sin over a flat junction twice as wide (so
    that every vertex's closest point is the one straight below), optionally turned."""
    V, F = grid(30)
    outer = V.copy()
    outer[:, 2] = 0.3 + 0.1 * np.sin(5 * V[:, 0]) * np.cos(3 * V[:, 1])
    W, G = grid(4, size=3.0)
    inner = W - [1.0, 1.0, 0.0]
    if turn is not None:
        outer, inner = outer @ turn.T, inner @ turn.T
    return Mesh(outer, F), Mesh(inner, G)


def test_a_shell_over_a_plane_is_as_thick_as_its_heights():
    oes, edj = bumpy_shell()
    result = thickness(oes, edj)
    heights = oes.vertices[:, 2]
    assert np.abs(result.vertex - heights).max() < 1e-12
    assert np.abs(result.face - heights[oes.faces].mean(axis=1)).max() < 1e-12
    assert result.mean == pytest.approx(result.face.mean(), abs=0)
    assert result.maximum == pytest.approx(heights[oes.faces].mean(axis=1).max(), abs=1e-12)
    # Along the normals: the height over the normal's vertical part (Rvcg's normals).
    along = thickness(oes, edj, ray=True)
    normals = vcg_vertex_normals(oes.vertices, oes.faces)
    vertical = np.abs(normals[:, 2]) / np.linalg.norm(normals, axis=1)
    assert np.abs(along.vertex - heights / vertical).max() < 1e-12


def test_thickness_does_not_depend_on_the_frame():
    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    flat = thickness(*bumpy_shell())
    turned = thickness(*bumpy_shell(q))
    assert np.abs(flat.vertex - turned.vertex).max() < 1e-12
    # (the face areas are Rvcg's, in single precision, which the turn rounds otherwise)
    assert turned.area_weighted_mean == pytest.approx(flat.area_weighted_mean, rel=1e-6)


def read_tsv(name: str) -> list[dict]:
    with open(REFERENCE / name, newline="") as stream:
        return list(csv.DictReader(stream, delimiter="\t"))


def pongo():
    return rvcg_read(load_mesh(OES)), rvcg_read(load_mesh(EDJ))


def test_oedist_agrees_with_doolkit_on_its_pongo_pair():
    oes, edj = pongo()
    (want,) = [row for row in read_tsv("oedist.tsv") if row["ray"] == "FALSE"]
    got = thickness(oes, edj)
    assert len(got.face) == int(want["n_faces"])
    sample = [row for row in read_tsv("oedist_faces.tsv") if row["ray"] == "FALSE"]
    index = np.array([int(row["face"]) - 1 for row in sample])
    theirs = np.array([float(row["oedist"]) for row in sample])
    # Rvcg finds the closest point in single precision: agreement to its rounding.
    assert np.abs(got.face[index] - theirs).max() < 2e-6
    for name, value in (("mean", got.mean), ("median", got.median), ("max", got.maximum),
                        ("weighted", got.weighted_area)):  # fmt: skip
        assert value == pytest.approx(float(want[name]), rel=1e-6), name


def test_along_the_normals_dnekit_takes_the_nearest_hit_where_rvcg_may_miss_one():
    """Rvcg's ray walk through its grid misses some hits that exist: where it hits, dnekit
    hits at the same distance or nearer (the hit Rvcg missed); where no ray of Rvcg hits,
    Morpho takes the closest point (docs/methods.md says how often)."""
    from dnekit.metrics.thickness import closest_distances, ray_distances

    oes, edj = pongo()
    rows = read_tsv("oedist_ray_vertices.tsv")
    index = np.array([int(row["vertex"]) - 1 for row in rows])
    hit = np.array([row["hit"] == "1" for row in rows])
    theirs = np.abs(np.array([float(row["distance"]) for row in rows]))
    normals = vcg_vertex_normals(oes.vertices, oes.faces)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    mine = ray_distances(oes.vertices[index], normals[index], edj)
    assert np.isfinite(mine[hit]).all()  # every hit of Rvcg's, dnekit finds one too
    # Rvcg intersects in single precision, with coordinates of ~10 mm: 1e-6 of them
    same = np.abs(mine[hit] - theirs[hit]) < 1e-4
    assert same.mean() > 0.99
    assert (mine[hit][~same] < theirs[hit][~same]).all()  # the others: a nearer hit
    closest = closest_distances(oes.vertices[index], edj)
    assert np.abs(theirs[~hit] - closest[~hit]).max() < 2e-6
    assert 0.7 < hit.mean() < 0.9  # how often Rvcg's rays hit, on this pair


def test_the_thickness_command_writes_its_tables_all_or_none(tmp_path, capsys):
    out, per_face = tmp_path / "t.csv", tmp_path / "faces.csv"
    command = ["thickness", str(OES), str(EDJ), "-o", str(out), "--per-face", str(per_face)]
    assert main(command) == 0
    (row,) = csv.DictReader(out.open())
    result = thickness(rvcg_read(load_mesh(OES)), rvcg_read(load_mesh(EDJ)))
    assert float(row["thickness_mean"]) == result.mean
    assert float(row["thickness_max"]) == result.maximum
    assert len(list(csv.DictReader(per_face.open()))) == len(result.face)
    # Surfaces that do not overlap are refused, nothing written.
    far = tmp_path / "far.ply"
    from dnekit.mesh.formats import save_ply

    edj = load_mesh(EDJ)
    save_ply(far, Mesh(edj.vertices + 1000.0, edj.faces))
    out.unlink(), per_face.unlink()
    command[2] = str(far)
    assert main(command) == 1
    assert "do not overlap" in capsys.readouterr().err
    assert not out.exists() and not per_face.exists()


def test_a_pair_in_two_frames_is_refused_and_a_flat_junction_below_is_not():
    oes, edj = bumpy_shell()  # a flat junction 0.2-0.4 below: boxes apart in z, yet a pair
    assert thickness(oes, edj).maximum < 0.41
    far = Mesh(edj.vertices + [0.0, 0.0, -50.0], edj.faces)  # another frame
    with pytest.raises(ParameterError, match="do not overlap .* further than either is large"):
        thickness(oes, far)


def test_an_empty_surface_is_refused():
    oes, edj = bumpy_shell()
    with pytest.raises(MeshError, match="enamel-dentine junction has no faces"):
        thickness(oes, Mesh(edj.vertices, np.empty((0, 3), dtype=np.int64)))


def test_the_thickness_map_needs_its_junction(tmp_path):
    out = tmp_path / "map.png"
    arguments = ["map", str(OES), "--layer", "thickness", "-o", str(out), "--orient", "none"]
    assert main([*arguments, "--distance", "euclidean"]) == 1 and not out.exists()
    with pytest.raises(ParameterError, match="needs --edj"):
        from dnekit.inspection.maps import map_of

        map_of(load_mesh(OES), "thickness", out, orient="none")


def test_the_thickness_tables_are_distinct_files_and_none_is_an_input(tmp_path, capsys):
    out, vertices = tmp_path / "t.csv", tmp_path / "v.csv"
    assert (
        main(["thickness", str(OES), str(EDJ), "-o", str(out), "--per-vertex", str(vertices)]) == 0
    )
    result = thickness(*pongo())
    rows = list(csv.DictReader(vertices.open()))
    assert [float(r["distance"]) for r in rows] == result.vertex.tolist()
    for extra, said in ((["--per-face", str(out)], "--output is also --per-face"),
                        (["--per-vertex", str(OES)], "would overwrite the input")):  # fmt: skip
        out.unlink(missing_ok=True)
        assert main(["thickness", str(OES), str(EDJ), "-o", str(out), *extra]) == 1
        assert said in capsys.readouterr().err and not out.exists()


def test_the_thickness_command_takes_pairs_one_row_each_and_keeps_going(tmp_path, capsys):
    """`dnekit thickness OES EDJ [OES EDJ ...]`: one row a pair, each the row of that pair
    alone; an odd number of files is refused; a bad pair stops the command (nothing
    written), or with --keep-going is said and the others written (exit status 1)."""
    from dnekit.mesh.formats import save_ply

    rng = np.random.default_rng(5)
    turn, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    files = []
    for k, shell in enumerate((bumpy_shell(), bumpy_shell(turn))):
        for surface, mesh in zip(("oes", "edj"), shell, strict=True):
            files.append(tmp_path / f"{surface}{k}.ply")
            save_ply(files[-1], mesh)
    both, alone = tmp_path / "both.csv", tmp_path / "alone.csv"
    assert main(["thickness", *map(str, files), "-o", str(both)]) == 0
    rows = list(csv.DictReader(both.open()))
    assert [(r["oes"], r["edj"]) for r in rows] == [(str(files[0]), str(files[1])),
                                                    (str(files[2]), str(files[3]))]  # fmt: skip
    for k, row in enumerate(rows):
        assert main(["thickness", str(files[2 * k]), str(files[2 * k + 1]), "-o", str(alone)]) == 0
        assert list(csv.DictReader(alone.open())) == [row]
    # (the surfaces read as doolkit reads them, Rvcg, in single precision)
    heights = bumpy_shell()[0].vertices[:, 2]
    assert float(rows[0]["thickness_max"]) == pytest.approx(
        heights[bumpy_shell()[0].faces].mean(axis=1).max(), rel=1e-6
    )
    capsys.readouterr()
    out = tmp_path / "out.csv"
    assert main(["thickness", *map(str, files[:3]), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "pairs of surfaces" in err and "3 files given" in err and str(files[2]) in err
    far = tmp_path / "far.ply"
    edj = bumpy_shell()[1]
    save_ply(far, Mesh(edj.vertices + 1000.0, edj.faces))
    bad = [str(files[0]), str(far), *map(str, files[2:])]
    assert main(["thickness", *bad, "-o", str(out)]) == 1 and not out.exists()
    assert "do not overlap" in capsys.readouterr().err
    assert main(["thickness", *bad, "-o", str(out), "--keep-going"]) == 1
    assert "do not overlap" in capsys.readouterr().err
    assert list(csv.DictReader(out.open())) == rows[1:]
    out.unlink()
    two = ["thickness", *map(str, files), "-o", str(out), "--per-face", str(tmp_path / "f.csv")]
    assert main(two) == 1 and "tables of one pair" in capsys.readouterr().err
    assert not out.exists()
