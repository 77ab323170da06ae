"""`dnekit check`: one row per file, on every test mesh and every kind of bad input the suite
knows, with the reason for each file that cannot be measured and never a stop."""

import csv
import io
import os

import numpy as np
import pytest

import damaged
from conftest import data_mesh, data_mesh_names
from dnekit import Mesh, load_mesh
from dnekit.cli import main
from dnekit.inspection.check import CHECK_COLUMNS, check_file, metric_columns
from dnekit.mesh.formats import save_ply
from dnekit.mesh.orient import faces_down
from dnekit.mesh.rvcg import rvcg_read
from dnekit.metrics.registry import METRICS

PLY_HEADER = (
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
)

VERTICES_ONLY = PLY_HEADER.split("element face")[0] + "end_header\n"
TRIANGLE = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"


def write(folder, name, content):
    path = folder / name
    if isinstance(content, Mesh):
        save_ply(path, content)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


def two_pieces():
    tooth = damaged.tooth()
    far = tooth.vertices + [50.0, 0, 0]
    return Mesh(np.vstack([tooth.vertices, far]), np.vstack([tooth.faces, tooth.faces + len(far)]))


# name: (file content, measurable, text expected in its problem or warnings)
BAD_INPUT = {
    "truncated.ply": (PLY_HEADER + "0 0 0\n", 0, "truncated"),
    "nan.ply": (PLY_HEADER + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", 0, "NaN or infinite"),
    "point_cloud.ply": (
        PLY_HEADER.split("element face")[0] + "end_header\n0 0 0\n1 0 0\n0 1 0\n",
        0,
        "no faces",
    ),
    "garbage.ply": (b"\x00\x01binary garbage", 0, "not a PLY file"),
    "empty.obj": ("", 0, "no faces"),
    "bad_index.ply": (PLY_HEADER + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", 0, "refers to vertex 7"),
    "huge.ply": (PLY_HEADER + "0 0 0\n1e80 0 0\n0 1 0\n3 0 1 2\n", 0, "beyond 1e+75"),
    "tiny.ply": (PLY_HEADER + "0 0 0\n1e-80 0 0\n0 1e-80 0\n3 0 1 2\n", 0, "below 1e-75"),
    "long_body.ply": (
        PLY_HEADER + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" + "0 0 0\n" * 9000,
        0,
        "more than",
    ),
    "mesh.xyz": ("0 0 0\n", 0, "unsupported format"),
    "missing.ply": (None, 0, "no such file"),
    "flipped.ply": (damaged.flipped_tooth(0.05)[0], 0, "faces are flipped"),
    "mobius.ply": (damaged.mobius(), 0, "not orientable"),
    "folded.ply": (damaged.folded_tooth(), 1, "1 non-manifold edges"),
    "bowtie.ply": (damaged.bowtie_tooth(), 1, "1 non-manifold vertices"),
    "duplicated.ply": (damaged.duplicated_tooth(40), 1, ""),
    "sphere.ply": (damaged.sphere(), 1, ""),
    "two_pieces.ply": (two_pieces(), 1, "2 connected components"),
}


@pytest.fixture(scope="module")
def bad_input(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bad_input")
    paths = {}
    for name, (content, _, _) in BAD_INPUT.items():
        paths[name] = folder / name if content is None else write(folder, name, content)
    (folder / "a_folder.ply").mkdir()
    paths["a_folder.ply"] = folder / "a_folder.ply"
    os.mkfifo(folder / "fifo.ply")
    paths["fifo.ply"] = folder / "fifo.ply"
    return paths


def test_every_bad_input_gets_a_row_with_its_reason(bad_input):
    expected = {
        **{name: (measurable, text) for name, (_, measurable, text) in BAD_INPUT.items()},
        "a_folder.ply": (0, "is a directory"),
        "fifo.ply": (0, "is a FIFO"),
    }
    for name, path in bad_input.items():
        row = check_file(path)
        measurable, text = expected[name]
        assert row["measurable"] == measurable, (name, row["problem"])
        assert text in row["problem"] + row["warnings"], (name, row)
        assert list(row) == list(CHECK_COLUMNS) + metric_columns()
        if not measurable:
            assert row["problem"]
    counts = check_file(bad_input["duplicated.ply"])
    assert counts["duplicate_faces"] == 40 and counts["rvcg_dropped_faces"] == 40
    folded = check_file(bad_input["folded.ply"])
    assert (folded["non_manifold_edges"], folded["inconsistent_edges"]) == (1, 0)
    flipped = check_file(bad_input["flipped.ply"])
    assert flipped["inconsistent_edges"] > 0 and flipped["orientable"] == 1
    assert check_file(bad_input["mobius.ply"])["orientable"] == 0
    sphere = check_file(bad_input["sphere.ply"])
    assert (sphere["closed"], sphere["boundary_loops"], sphere["facing"]) == (1, 0, "")
    assert sphere["applies_dne"] == "yes" and sphere["applies_rfi"].startswith("no: RFI")
    assert sphere["applies_slope"].startswith("no: a closed surface has no cervical margin")
    assert check_file(bad_input["two_pieces.ply"])["components"] == 2


@pytest.mark.parametrize("name", data_mesh_names())
def test_every_test_mesh_is_checked_as_the_commands_read_it(name):
    path = data_mesh(name)
    row = check_file(path)
    mesh = load_mesh(path)
    assert row["measurable"] == 1 and row["problem"] == ""
    assert (row["vertices"], row["faces"]) == (mesh.n_vertices, mesh.n_faces)
    assert row["rvcg_dropped_faces"] == mesh.n_faces - rvcg_read(mesh).n_faces
    assert row["facing"] == ("-z" if faces_down(mesh) else "+z")
    assert row["closed"] == 0 and row["boundary_loops"] >= 1 and row["components"] >= 1
    assert row["unit_guess"] == "mm"  # teeth of 0.7 to 25 mm
    assert all(row[f"applies_{metric}"] == "yes" for metric in METRICS)
    extent = np.ptp(mesh.vertices, axis=0)
    assert [float(row[f"size_{axis}"]) for axis in "xyz"] == extent.tolist()


def test_check_command_writes_every_row_summarizes_and_sets_its_status(bad_input, tmp_path, capsys):
    good = [str(data_mesh("molar_Tooth.ply")), str(bad_input["folded.ply"])]
    out = tmp_path / "checks.csv"
    assert main(["check", *good, "--output", str(out)]) == 0
    err = capsys.readouterr().err
    assert "2 files: 2 can be measured, 0 cannot" in err
    assert "warning: 1 non-manifold edges" in err
    everything = [str(path) for path in bad_input.values()]
    assert main(["check", *everything]) == 1
    captured = capsys.readouterr()
    rows = list(csv.DictReader(io.StringIO(captured.out)))
    assert [row["file"] for row in rows] == everything
    assert list(rows[0]) == list(CHECK_COLUMNS) + metric_columns()
    cannot = sum(measurable == 0 for _, measurable, _ in BAD_INPUT.values()) + 2
    assert f"{len(everything) - cannot} can be measured, {cannot} cannot" in captured.err
    assert f"{bad_input['mobius.ply']}: cannot be measured: the surface is not orientable" in (
        captured.err
    )
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 2 and all(row["measurable"] == "1" for row in rows)


def test_degenerate_faces_count_repeated_corners_and_zero_areas(tmp_path):
    """A face with a repeated corner and a face of three distinct but collinear corners
    are both degenerate; the real Cercocebus molar holds two faces of repeated corners."""
    from dnekit.inspection.check import check_mesh
    from dnekit.mesh.shapes import grid

    vertices, faces = grid(4, 1.0)
    vertices = np.vstack([vertices, [[2.0, 0, 0], [3.0, 0, 0], [4.0, 0, 0]]])
    n = len(vertices)
    faces = np.vstack([faces, [[n - 3, n - 2, n - 1]], [[0, 1, 1]]])  # collinear, repeated
    row = check_mesh(Mesh(vertices, faces))
    assert row["degenerate_faces"] == 2 and row["duplicate_faces"] == 0
    assert check_mesh(Mesh(*grid(4, 1.0)))["degenerate_faces"] == 0
    assert check_file(data_mesh("Cercocebus_atys_89373.ply"))["degenerate_faces"] == 2


@pytest.mark.parametrize(
    "extent, unit",
    [(300.0, "µm"), (299.99, "mm"), (0.3, "mm"), (0.29999, "cm"), (0.03, "cm"), (3e-4, "m"),
     (2.9999e-4, ""), (0.3 - 1e-12, "cm"), (3e5 - 1e-6, "µm"), (3e5, "")],
)  # fmt: skip
def test_the_unit_guess_ranges_are_half_open(extent, unit):
    from dnekit.inspection.check import unit_guess

    assert unit_guess(extent) == unit


def test_the_summary_says_each_files_shape_size_unit_facing_and_what_does_not_apply():
    from dnekit.inspection.check import summary_lines

    def row(file, **values):
        base = {"file": file, "measurable": 1, "problem": "", "faces": 12000, "closed": 0,
                "boundary_loops": 1, "unit_guess": "mm", "facing": "+z", "warnings": "",
                "size_x": "10.0", "size_y": "8.25", "size_z": "5.5", "applies_dne": "yes",
                "applies_rfi": "no: a closed surface has no footprint",
                "applies_opcr": "no: a closed surface has no footprint"}  # fmt: skip
        return {**base, **values}

    rows = [
        row("a.ply"),
        row(
            "b.ply",
            boundary_loops=2,
            unit_guess="",
            facing="",
            applies_rfi="yes",
            applies_opcr="yes",
            warnings="one\x1ftwo",
        ),  # fmt: skip
        row("c.ply", closed=1, faces=999),
        row("d.ply", measurable=0, problem="truncated"),
    ]
    from dnekit.inspection import check

    rows[1]["warnings"] = check.WARNING_SEPARATOR.join(["one", "two"])
    assert summary_lines(rows) == [
        "dnekit check: 4 files: 3 can be measured, 1 cannot",
        "  a.ply: 12,000 faces, open, 1 boundary loop, crown facing +z, 10 x 8.25 x 5.5 mm?",
        "    not applicable: rfi, opcr: a closed surface has no footprint",
        "  b.ply: 12,000 faces, open, 2 boundary loops, 10 x 8.25 x 5.5",
        "    warning: one",
        "    warning: two",
        "  c.ply: 999 faces, closed, crown facing +z, 10 x 8.25 x 5.5 mm?",
        "    not applicable: rfi, opcr: a closed surface has no footprint",
        "  d.ply: cannot be measured: truncated",
    ]
    assert summary_lines(rows[:1])[0] == "dnekit check: 1 file: 1 can be measured, 0 cannot"


def test_a_file_that_defeats_a_check_is_its_own_row(tmp_path, monkeypatch):
    from dnekit.inspection import check

    broken = write(tmp_path, "truncated.ply", PLY_HEADER + "0 0 0\n")
    row = check_file(broken)
    assert row["measurable"] == 0
    assert row["problem"] == "file is truncated: it ends after 1 of 3 vertex records"
    assert str(broken) not in row["problem"]  # the problem alone; the file is its own column
    assert row["faces"] == "" and row["applies_dne"] == ""
    tooth = write(tmp_path, "tooth.ply", damaged.tooth())

    def defeated(mesh):
        raise ValueError("an array of the wrong shape")

    monkeypatch.setattr(check, "check_mesh", defeated)
    row = check_file(tooth)
    assert row["measurable"] == 0
    assert row["problem"] == "could not be checked (ValueError: an array of the wrong shape)"


def test_components_leave_out_stray_vertices_and_warnings_say_so():
    from dnekit.inspection.check import check_mesh

    tooth = damaged.tooth()
    stray = Mesh(np.vstack([tooth.vertices, [[90.0, 0, 0]]]), tooth.faces)
    row = check_mesh(stray)
    assert (row["components"], row["unreferenced_vertices"], row["warnings"]) == (1, 1, "")
    pieces = two_pieces()
    row = check_mesh(Mesh(np.vstack([pieces.vertices, [[90.0, 0, 0]]]), pieces.faces))
    assert row["components"] == 2
    assert row["warnings"] == (
        "2 connected components: under geodesic distance each vertex sees only its own, and "
        "correspondence re-meshing needs one"
    )
    row = check_mesh(damaged.bowtie_tooth())
    assert row["warnings"] == (
        "1 non-manifold vertices (faces meeting at a point in separate fans): measured; "
        "`dnekit prep repair IN OUT` splits them"
    )


def test_what_applies_where_rvcg_refuses_the_coordinates_or_the_mesh_cannot_be_measured():
    from dnekit.inspection.check import check_mesh
    from dnekit.metrics.registry import METRICS, defaults

    tooth = damaged.tooth()
    row = check_mesh(Mesh(tooth.vertices * 1e38, tooth.faces))  # beyond single precision
    refused = (
        "no: coordinates beyond single precision (3.4e38), which Rvcg and so molaR and doolkit "
        "use: rescale the mesh (to mm, say)"
    )
    for name, metric in METRICS.items():
        as_rvcg = metric.reads_as_rvcg(defaults(metric))
        assert row[f"applies_{name}"] == (refused if as_rvcg else "yes"), name
    assert row["rvcg_dropped_faces"] == "" and row["measurable"] == 1
    flipped = check_mesh(damaged.flipped_tooth(0.05)[0])
    assert {flipped[f"applies_{name}"] for name in METRICS} == {
        "no: the mesh cannot be measured (see problem)"
    }


def test_boundary_loops_are_counted():
    from dnekit.inspection.check import check_mesh
    from dnekit.mesh.shapes import grid

    assert check_mesh(damaged.tooth())["boundary_loops"] == 1
    vertices, faces = grid(6)
    # A hole: the four faces around the middle vertex left out.
    middle = int(np.argmin(np.linalg.norm(vertices[:, :2] - 0.5, axis=1)))
    holed = faces[~(faces == middle).any(axis=1)]
    row = check_mesh(Mesh(vertices, holed))
    assert (row["boundary_loops"], row["closed"]) == (2, 0)
    assert check_mesh(damaged.sphere())["boundary_loops"] == 0
