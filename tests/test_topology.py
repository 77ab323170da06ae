"""Topology diagnosed as it is (dnekit.mesh.topology), repaired where it can be
(dnekit.prep.repair), and every refusal's advice followed to a result.

The damaged teeth are tests/damaged.py's: a pinched fold (four faces on one edge in two
consistent pairs, as in real molars that were once refused as wound inconsistently), a
bow-tie vertex, 5 % of the faces flipped, repeated faces, and a Möbius strip."""

import numpy as np
import pytest

import damaged
from dnekit import Mesh, load_mesh
from dnekit.cli import main
from dnekit.errors import MeshError, MeshReadError
from dnekit.mesh.formats import save_ply
from dnekit.mesh.geometry import boundary_faces, longest_boundary_loop
from dnekit.mesh.topology import coherent_orientation, non_manifold_vertices, topology
from dnekit.metrics.dne import dne
from dnekit.metrics.opc import face_adjacency, linked_pairs, opcr
from dnekit.prep.repair import repair


def saved(tmp_path, mesh, name):
    path = tmp_path / name
    save_ply(path, mesh)
    return path


def test_a_pinched_fold_is_measured_with_one_warning_line(tmp_path, capsys):
    folded = damaged.folded_tooth()
    counts = topology(folded.faces)
    assert (counts.non_manifold_edges, counts.inconsistent_edges, counts.orientable) == (
        1,
        0,
        True,
    )
    path = saved(tmp_path, folded, "folded.ply")
    with pytest.warns(UserWarning, match="1 non-manifold edges .*measured as the reference"):
        load_mesh(path)
    assert main(["metrics", str(path), "--metrics", "all", "--orient", "cervix"]) == 0
    out, err = capsys.readouterr()
    assert err.strip().splitlines() == [err.strip()]  # one line
    assert "1 non-manifold edges (three or more faces on one edge)" in err
    assert out.count("\n") == 2 and ",," not in out.splitlines()[1]  # every value measured
    # prep orient, once advised for such teeth, has nothing to turn: it is not a flip.
    assert main(["prep", "orient", str(path), str(tmp_path / "same.ply")]) == 0
    assert "0 faces turned" in capsys.readouterr().err


def test_faces_around_a_non_manifold_edge_are_linked_as_each_program_links_them():
    folded = damaged.folded_tooth()
    u, v, pair = damaged.interior_edge(damaged.tooth())
    tent = np.array([folded.n_faces - 2, folded.n_faces - 1])
    around = np.r_[pair, tent]
    adjacency = face_adjacency(folded.faces)
    assert sorted(adjacency.around.tolist()) == sorted(around.tolist())
    bins = np.zeros(folded.n_faces, dtype=np.int64)
    bins[around] = [3, 5, 3, 5]  # each bin twice on the edge: molaR joins each such pair
    linked = {tuple(p) for p in linked_pairs(bins, adjacency, "molar").tolist()}
    assert tuple(sorted((pair[0], tent[0]))) in linked
    assert tuple(sorted((pair[1], tent[1]))) in linked
    bins[around] = 3  # four of one bin: molaR joins none of them across the edge
    molar = {tuple(p) for p in linked_pairs(bins, adjacency, "molar").tolist()}
    everyone = {tuple(p) for p in linked_pairs(bins, adjacency, "morphotester").tolist()}
    inside = {tuple(sorted((a, b))) for a in around for b in around if a < b}
    assert not inside & molar and inside <= everyone
    # doolkit's own pairing shifts from such an edge on: dnekit pairs as doolkit, and says so.
    with pytest.warns(UserWarning, match="1 non-manifold edges: doolkit pairs the mesh's edges"):
        opcr(folded, "doolkit")
    from dnekit.metrics.opc import doolkit_face_pairs

    doolkit = {tuple(sorted(p)) for p in doolkit_face_pairs(folded.faces).tolist()}
    assert {tuple(p) for p in linked_pairs(bins, adjacency, "doolkit").tolist()} <= doolkit
    # A non-manifold edge is no boundary edge (molaR's, DNE's and ARC's boundary faces):
    # only the tent's own outer edges are, and the cervical margin stays the tooth's.
    legs = boundary_faces(folded.faces, folded.n_vertices, "leg")
    assert not legs[pair].any() and legs[tent].all()
    assert np.array_equal(
        longest_boundary_loop(folded.faces), longest_boundary_loop(damaged.tooth().faces)
    )


def test_a_bow_tie_vertex_is_counted_and_measured(tmp_path, capsys):
    bowtie = damaged.bowtie_tooth()
    u, _, _ = damaged.interior_edge(damaged.tooth())
    assert non_manifold_vertices(bowtie.faces).tolist() == [u]
    counts = topology(bowtie.faces)
    assert (counts.non_manifold_vertices, counts.non_manifold_edges) == (1, 0)
    path = saved(tmp_path, bowtie, "bowtie.ply")
    assert main(["dne", str(path)]) == 0
    capsys.readouterr()


def test_a_mobius_strip_is_refused_as_not_orientable(tmp_path, capsys):
    strip = damaged.mobius()
    turn, orientable = coherent_orientation(strip.faces)
    assert not orientable and topology(strip.faces).inconsistent_edges >= 1
    path = saved(tmp_path, strip, "mobius.ply")
    with pytest.raises(MeshReadError, match="mobius.ply: the surface is not orientable"):
        load_mesh(path)
    for command in (["dne", str(path)], ["prep", "repair", str(path), str(tmp_path / "o.ply")]):
        assert main(command) == 1
        err = capsys.readouterr().err
        assert "not orientable" in err and "no repair can orient it" in err
        assert "dnekit prep" not in err  # no advice that would not work
    assert not (tmp_path / "o.ply").exists()


def test_five_percent_flipped_faces_are_refused_and_repaired_to_the_tooths_values(tmp_path, capsys):
    flipped, count = damaged.flipped_tooth(0.05)
    path = saved(tmp_path, flipped, "flipped.ply")
    with pytest.raises(MeshReadError, match=f"\\({count} faces are flipped.*dnekit prep repair"):
        load_mesh(path)
    assert main(["prep", "repair", str(path), str(tmp_path / "fixed.ply")]) == 0
    assert f"{count} flipped faces turned back" in capsys.readouterr().err
    fixed, tooth = load_mesh(tmp_path / "fixed.ply"), damaged.tooth()
    assert np.array_equal(fixed.faces, tooth.faces)
    assert dne(fixed).dne == pytest.approx(dne(tooth).dne, rel=1e-9)


def test_repeated_faces_are_repaired_to_the_tooth_and_its_metrics():
    from dnekit.metrics.rfi import rfi

    repaired, report = repair(damaged.duplicated_tooth(40))
    tooth = damaged.tooth()
    assert report.changes() == ["40 duplicate faces removed"]
    assert np.array_equal(repaired.faces, tooth.faces)
    assert np.array_equal(repaired.vertices, tooth.vertices)
    assert dne(repaired).dne == pytest.approx(dne(tooth).dne, rel=1e-9)
    assert rfi(repaired).rfi == pytest.approx(rfi(tooth).rfi, rel=1e-9)
    assert opcr(repaired).opcr == opcr(tooth).opcr


def test_repair_splits_non_manifold_edges_and_vertices_and_keeps_every_face():
    for mesh, words in (
        (damaged.folded_tooth(), "1 non-manifold edge split"),
        (damaged.bowtie_tooth(), "1 vertex added by the splits"),
    ):
        repaired, report = repair(mesh)
        assert words in report.changes()
        # The split vertices' copies stay where the vertices were.
        assert {tuple(v) for v in repaired.vertices} <= {tuple(v) for v in mesh.vertices}
        assert repaired.n_faces == mesh.n_faces
        counts = topology(repaired.faces)
        assert counts.non_manifold_edges == counts.non_manifold_vertices == 0
        assert report.added_vertices >= 1
    clean, report = repair(damaged.tooth())
    assert report.changes() == [] and np.array_equal(clean.faces, damaged.tooth().faces)
    with pytest.raises(MeshError, match="not orientable"):
        repair(damaged.mobius())


def _closed(tmp_path):
    return saved(tmp_path, damaged.sphere(), "sphere.ply")


def _flipped(tmp_path):
    return saved(tmp_path, damaged.flipped_tooth(0.05)[0], "flipped.ply")


def _tooth(tmp_path):
    return saved(tmp_path, damaged.tooth(), "tooth.ply")


SMOOTH = ["prep", "smooth", "{mesh}", "{fixed}", "--method", "laplacian"]
# Every refusal whose message advises something, the advice taken, and the command again:
# (name, the mesh, the refused command, what its message advises, the advice as a command
# or None where it changes an option, the command that must then succeed). {mesh} is the
# file, {fixed} the advised command's output.
REFUSALS = [
    (
        "flipped faces",
        _flipped,
        ["dne", "{mesh}"],
        "`dnekit prep repair IN OUT`",
        ["prep", "repair", "{mesh}", "{fixed}"],
        ["dne", "{fixed}"],
    ),
    (
        "a closed surface turned by its cervix",
        _closed,
        ["slope", "{mesh}", "--orient", "cervix"],
        "--orient none measures it as it lies",
        None,
        ["slope", "{mesh}", "--orient", "none"],
    ),
    (
        "ariaDNE's time budget",
        _tooth,
        ["ariadne", "{mesh}", "--max-seconds", "0.0001"],
        "dnekit prep decimate --method staged",
        ["prep", "decimate", "{mesh}", "{fixed}", "--method", "staged", "--faces", "2000"],
        ["ariadne", "{fixed}", "--max-seconds", "60"],
    ),
    (
        "a bandwidth below the resolution",
        _tooth,
        ["ariadne", "{mesh}", "--bandwidth", "0.000002", "--distance", "euclidean"],
        "use a larger one",
        None,
        ["ariadne", "{mesh}", "--bandwidth", "0.08", "--distance", "euclidean"],
    ),
    (
        "the Gauss-transform engine on geodesic distances",
        _tooth,
        ["ariadne", "{mesh}", "--engine", "nufft"],
        "use engine 'direct' or 'auto'",
        None,
        ["ariadne", "{mesh}", "--engine", "auto"],
    ),
    (
        "a smoothing step that diverges",
        _tooth,
        [*SMOOTH, "--step", "5", "--iterations", "50"],
        "use a smaller step",
        None,
        [*SMOOTH, "--step", "0.5", "--iterations", "50"],
    ),
]


@pytest.mark.parametrize("case", REFUSALS, ids=[case[0] for case in REFUSALS])
def test_every_refusals_advice_works(tmp_path, capsys, case):
    _, make, refused, advice, advised, succeeds = case
    mesh = make(tmp_path)
    fixed = tmp_path / "fixed.ply"

    def filled(argv):
        return [a.format(mesh=mesh, fixed=fixed) for a in argv]

    assert main(filled(refused)) == 1
    err = capsys.readouterr().err
    assert advice in err, err
    if advised is not None:
        assert main(filled(advised)) == 0, capsys.readouterr().err
    capsys.readouterr()
    assert main(filled(succeeds)) == 0, capsys.readouterr().err
    assert capsys.readouterr().out.count("\n") >= 1 or fixed.exists()


def test_metrics_all_on_a_closed_surface_measures_what_applies_and_says_what_not(tmp_path, capsys):
    import csv
    import io

    from conftest import data_mesh
    from dnekit.metrics.registry import METRICS

    sphere = saved(tmp_path, damaged.sphere(), "sphere.ply")
    tooth = str(data_mesh("molar_Tooth.ply"))
    for orient in ("cervix", "none"):
        assert main(["metrics", str(sphere), tooth, "--metrics", "all", "--orient", orient]) == 0
        out, err = capsys.readouterr()
        rows = list(csv.DictReader(io.StringIO(out)))
        sphere_row, tooth_row = rows
        assert all(value != "" for key, value in tooth_row.items() if key != "rotation")
        assert sphere_row["dne"] != "" and sphere_row["ariadne_0.08"] != ""
        assert sphere_row["rfi"] == sphere_row["area_2d"] == ""
        assert (sphere_row["slope"] == "") == (orient == "cervix")
        # One warning, naming what was left out and why.
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "sphere.ply: not measured (left empty): rfi" in lines[0]
        left_out = [m for m, metric in METRICS.items() if metric.not_applicable(True, orient)]
        assert all(name in lines[0] for name in left_out)
    # A single metric's command refuses it, with the reason.
    assert main(["rfi", str(sphere)]) == 1
    assert "RFI compares an open crown surface" in capsys.readouterr().err


def test_a_face_whose_last_corner_repeats_its_first_is_not_used():
    from dnekit.mesh.topology import usable_faces

    faces = np.array([[0, 1, 2], [3, 4, 3], [5, 5, 6], [7, 8, 8], [2, 1, 3]])
    assert usable_faces(faces).tolist() == [True, False, False, False, True]


def test_a_real_tooth_with_repeated_corners_reads_without_a_false_non_manifold_warning():
    """Cercocebus_atys_89373.ply holds one face [a, b, a] and one [a, b, b]: left out of the
    topology, they make no edge of three faces."""
    import warnings

    from conftest import data_mesh
    from dnekit.mesh.formats import load_mesh

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = load_mesh(data_mesh("Cercocebus_atys_89373.ply"))
    faces = mesh.faces
    assert ((faces[:, 2] == faces[:, 0]) & (faces[:, 0] != faces[:, 1])).sum() == 1
    assert not [w for w in caught if "non-manifold" in str(w.message)], [
        str(w.message) for w in caught
    ]


def sheet_with_damage(copies: int) -> tuple[Mesh, int]:
    """A 10 x 10 sheet with `copies` of each damage repair mends: a repeated face (corners
    rotated), a face of three corners on a line, a face wound against the sheet, a tent of
    two faces on an interior edge (a non-manifold edge), a fan of two faces at an interior
    vertex (a non-manifold vertex), a vertex no face uses; and how many vertices it had
    before the damage."""
    from dnekit.mesh.shapes import grid

    vertices, faces = grid(10)
    vertices, faces = [*vertices], [*faces]
    n = len(vertices)
    row = 11  # vertices per row
    for k in range(copies):
        faces.append(faces[7 + 40 * k][[1, 2, 0]])  # repeated
        faces.append(np.array([3 * k, 3 * k + 1, 3 * k + 2]))  # on the bottom row: no area
        faces[60 + 40 * k] = faces[60 + 40 * k][::-1]  # flipped
        u, v = 3 * row + 3 + 4 * k, 3 * row + 4 + 4 * k  # an interior edge
        top = len(vertices)
        middle = (vertices[u] + vertices[v]) / 2
        vertices += [middle + [0, 0.03, 0.05], middle + [0, -0.03, 0.05]]
        faces += [np.array([u, v, top]), np.array([v, u, top + 1])]
        w = 7 * row + 2 + 4 * k  # an interior vertex
        fan = len(vertices)
        vertices += [vertices[w] + d for d in ([0.02, 0, 0.1], [0, 0.02, 0.1], [-0.02, 0, 0.1])]
        faces += [np.array([w, fan, fan + 1]), np.array([w, fan + 1, fan + 2])]
        vertices.append(np.array([5.0, 5.0, 5.0 + k]))  # used by no face
    return Mesh(np.array(vertices), np.array(faces), path=f"sheet{copies}.ply", n_triangulated=3), n


@pytest.mark.parametrize("copies", [1, 2])
def test_repair_counts_and_words_every_change(copies):
    mesh, _ = sheet_with_damage(copies)
    repaired, report = repair(mesh)
    c = copies
    assert (report.duplicate_faces, report.degenerate_faces, report.turned_faces) == (c, c, c)
    assert (report.split_edges, report.split_vertices, report.unreferenced_vertices) == (c, c, c)
    kept = mesh.n_vertices - c  # the strays
    assert report.added_vertices == repaired.n_vertices - kept > 0
    assert repaired.n_faces == mesh.n_faces - 2 * c  # the repeated and the lineal ones
    counts = topology(repaired.faces)
    assert counts.non_manifold_edges == counts.non_manifold_vertices == 0
    assert counts.inconsistent_edges == 0
    # Each split's new vertices are copies, where the vertex was (nothing moved).
    originals = {tuple(v) for v in mesh.vertices}
    assert all(tuple(v) in originals for v in repaired.vertices)
    assert (repaired.path, repaired.n_triangulated) == (mesh.path, 3)
    added = report.added_vertices
    assert report.changes() == [
        f"{c} duplicate face{'' if c == 1 else 's'} removed",
        f"{c} degenerate face{'' if c == 1 else 's'} removed",
        f"{c} flipped face{'' if c == 1 else 's'} turned back",
        f"{c} non-manifold edge{'' if c == 1 else 's'} split",
        f"{c} non-manifold {'vertex' if c == 1 else 'vertices'} split",
        f"{added} {'vertex' if added == 1 else 'vertices'} added by the splits",
        f"{c} unreferenced {'vertex' if c == 1 else 'vertices'} removed",
    ]


def test_a_surface_that_cannot_be_oriented_is_refused_naming_its_file():
    strip = damaged.mobius()
    named = Mesh(strip.vertices, strip.faces, path="strip.ply")
    with pytest.raises(MeshError, match="^strip.ply: .*not orientable"):
        repair(named)


def test_topology_counts_every_kind_of_face_and_edge():
    from dnekit.mesh.topology import Topology

    faces = np.array(
        [
            [0, 1, 2], [1, 3, 2],  # a sheet of two
            [4, 4, 5], [5, 4, 4], [4, 5, 4],  # a corner repeated, first, second or third pair
            [1, 2, 0],  # the first face again, its corners rotated
            [1, 2, 6],  # a third face on edge 1-2: a fin
            [7, 8, 9], [7, 10, 11],  # a bow-tie at 7
        ]
    )  # fmt: skip
    # Usable: the sheet, the fin and the bow-tie. Edges: 1-2 with three faces, twelve with
    # one. The fin's faces are one fan at 1 and at 2 (joined through edge 1-2); the
    # bow-tie's two at 7 are two.
    assert topology(faces) == Topology(
        degenerate_faces=3,
        duplicate_faces=1,
        boundary_edges=12,
        non_manifold_edges=1,
        non_manifold_vertices=1,
        inconsistent_edges=0,
        orientable=True,
    )
    # A Möbius strip has winding conflicts that no turn resolves.
    strip = topology(damaged.mobius().faces)
    assert strip.inconsistent_edges > 0 and not strip.orientable
    empty = topology(np.zeros((0, 3), dtype=np.int64))
    assert empty == Topology(0, 0, 0, 0, 0, 0, True)


def test_nothing_to_orient_or_split_in_no_faces():
    from dnekit.mesh.topology import edge_problems

    none = np.zeros((0, 3), dtype=np.int64)
    turn, orientable = coherent_orientation(none)
    assert turn.dtype == bool and turn.shape == (0,) and orientable is True
    found = non_manifold_vertices(none)
    assert found.dtype == np.int64 and found.shape == (0,)
    assert edge_problems(none) == (0, 0)


def test_a_sheet_of_two_opposite_windings_keeps_its_first_faces():
    # One face each way: a tie, which the sheet's first face decides.
    turn, orientable = coherent_orientation(np.array([[0, 1, 2], [1, 2, 3]]))
    assert orientable and turn.tolist() == [False, True]
    turn, _ = coherent_orientation(np.array([[1, 2, 3], [0, 1, 2], [3, 2, 4]]))
    assert turn.tolist() == [False, True, False]  # two against one: the two keep theirs


def test_the_messages_name_the_counts_and_the_repair():
    from dnekit.mesh.topology import non_manifold_message, winding_problem

    faces = np.array([[0, 1, 2], [1, 2, 3]])
    assert winding_problem(faces, 1) == (
        "inconsistent winding: 1 edges are traversed the same way by the two faces on them "
        "(1 faces are flipped against their neighbours, which turns their normals inside out "
        "and every normal-based metric wrong); `dnekit prep repair IN OUT` turns them back"
    )
    assert non_manifold_message(3) == (
        "3 non-manifold edges (three or more faces on one edge): measured as the reference "
        "programs measure them (docs/methods.md, 'Non-manifold edges'); `dnekit prep repair "
        "IN OUT` splits them"
    )


def test_faces_of_int32_count_as_int64_beyond_46341_vertices():
    # An edge's key is low * (vertices) + high: past 2**31 it needs 64 bits, whatever the
    # faces come as (pymeshlab's are int32).
    from dnekit.mesh.shapes import grid
    from dnekit.mesh.topology import edge_problems

    _, faces = grid(230)  # 53,361 vertices
    assert topology(faces.astype(np.int32)) == topology(faces)
    assert topology(faces).boundary_edges == 4 * 230
    faces[::7] = faces[::7, ::-1]  # conflicts to count
    assert edge_problems(faces.astype(np.int32)) == edge_problems(faces)
    turn, _ = coherent_orientation(faces.astype(np.int32))
    assert np.array_equal(turn, coherent_orientation(faces)[0]) and turn.sum() == len(faces[::7])


def test_edge_problems_count_a_fin():
    from dnekit.mesh.topology import edge_problems

    fin = np.array([[0, 1, 2], [1, 3, 2], [1, 2, 4]])
    assert edge_problems(fin) == (0, 1)
    assert edge_problems(np.array([[0, 1, 2], [1, 2, 3]])) == (1, 0)  # one conflict


def test_winding_conflicts_and_non_manifold_edges_count_what_they_say():
    from dnekit.mesh.topology import non_manifold_edges, winding_conflicts

    assert winding_conflicts(np.array([[0, 1, 2], [2, 1, 3]])) == 0
    assert winding_conflicts(np.array([[0, 1, 2], [1, 2, 3], [2, 3, 4]])) == 2  # the middle one
    fold = np.array([[0, 1, 2], [0, 1, 3], [1, 0, 4], [1, 0, 5]])
    assert (winding_conflicts(fold), non_manifold_edges(fold)) == (0, 1)
    # A repeated and a degenerate face are left out: no conflict, no fin.
    assert winding_conflicts(np.array([[0, 1, 2], [2, 0, 1], [1, 1, 2]])) == 0
    assert non_manifold_edges(np.array([[0, 1, 2], [2, 0, 1], [1, 2, 0]])) == 0
    none = np.zeros((0, 3), dtype=np.int64)
    assert winding_conflicts(none) == 0 and non_manifold_edges(none) == 0


def test_edge_keys_of_int32_faces_do_not_wrap_into_each_other():
    # With 100,000 vertices, edge (42949, 67297)'s key, 42949 * 100000 + 67297, is edge
    # (0, 1)'s plus 2**32: in 32 bits the two would be one edge traversed twice one way.
    from dnekit.mesh.topology import edge_problems, non_manifold_edges, winding_conflicts

    faces = np.array([[0, 1, 2], [42949, 67297, 99999]], dtype=np.int32)
    assert edge_problems(faces) == (0, 0) and winding_conflicts(faces) == 0
    assert non_manifold_edges(np.vstack([faces, [[0, 1, 3]]])) == 0


def test_a_fin_beside_a_manifold_edge_is_one_non_manifold_edge():
    from dnekit.mesh.topology import non_manifold_edges

    faces = np.array([[0, 1, 2], [2, 1, 3], [1, 2, 5], [3, 1, 6]])  # 1-2: three; 1-3: two
    assert non_manifold_edges(faces) == 1
