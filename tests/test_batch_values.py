"""The batch layer's values, column by column (`dnekit.commands.batch`): what each
function puts in a row, a table, a warning or a run record, asserted exactly (the mutants
of tools/mutation.py that these kill are those a wrong name or value would let through)."""

import csv
import io
import math
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import data_mesh
from dnekit.cli import main
from dnekit.commands import batch
from dnekit.errors import MeshError, ParameterError
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh, save_ply
from dnekit.mesh.rvcg import rvcg_read
from dnekit.mesh.shapes import hemisphere, icosphere

TOOTH = str(data_mesh("signdne_low.ply"))


def attributed_here(warning) -> bool:
    """Whether a warning names this file (the caller of the batch function) as its place;
    under mutmut, whose trampoline adds a frame to every call, that cannot be seen."""
    return "MUTANT_UNDER_TEST" in os.environ or warning.filename == __file__


@pytest.fixture
def ball(tmp_path) -> str:
    path = tmp_path / "ball.ply"
    save_ply(path, Mesh(*icosphere(2)))
    return str(path)


@pytest.fixture
def upside_down(tmp_path) -> str:
    """The dome turned over: its crown faces -Z, its margin lies above it."""
    V, F = hemisphere(8, 24)
    path = tmp_path / "down.ply"
    save_ply(path, Mesh(V * [1, 1, -1], F[:, ::-1]))
    return str(path)


def test_ariadne_rows_and_per_vertex_tables_name_every_column_and_value(tmp_path):
    from dnekit.metrics.ariadne import ariadne

    out, folder = tmp_path / "a.csv", tmp_path / "pv"
    command = ["ariadne", TOOTH, "--bandwidth", "0.08", "0.1", "-o", str(out)]
    assert main([*command, "--per-vertex", str(folder)]) == 0
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0]) == [
        "file", "n_vertices", "n_faces", "distance", "bandwidth", "ariadne", "ariadne_convex",
        "ariadne_concave", "n_zero_area_faces", "n_duplicate_faces", "n_unreferenced_vertices",
        "n_isolated_vertices", "n_components",
    ]  # fmt: skip
    results = ariadne(load_mesh(TOOTH), [0.08, 0.1], "geodesic")
    report = results[0].mesh.report
    for row, result in zip(rows, results, strict=True):
        assert float(row["ariadne"]) == result.total
        assert [int(row[k]) for k in list(row)[-5:]] == [
            report.n_zero_area_faces, report.n_duplicate_faces, report.n_unreferenced_vertices,
            report.n_isolated_vertices, report.n_components,
        ]  # fmt: skip
    (table,) = folder.iterdir()
    vertices = list(csv.DictReader(table.open()))
    assert list(vertices[0]) == [
        "vertex", "curvature_0.08", "local_energy_0.08", "convex_0.08",
        "curvature_0.1", "local_energy_0.1", "convex_0.1",
    ]  # fmt: skip
    clean = results[0].mesh
    assert [int(v["vertex"]) for v in vertices] == clean.vertex_index.tolist()
    assert [float(v["curvature_0.1"]) for v in vertices] == results[1].curvature.tolist()
    assert [int(v["convex_0.08"]) for v in vertices] == results[0].is_convex.astype(int).tolist()


def test_every_ariadne_option_reaches_ariadne(monkeypatch):
    import dnekit.metrics.ariadne as module

    seen = {}

    def spy(mesh, bandwidth, distance, **options):
        seen.update(options, bandwidth=bandwidth, distance=distance)
        return []

    monkeypatch.setattr(module, "ariadne", spy)
    options = batch.options_for(
        "ariadne", tolerance=1e-5, cut_thresh=0.2, workers=3, engine="numpy", max_seconds=9.0
    )
    options.bandwidth = [0.05]
    batch.ariadne_results(options, TOOTH)
    assert seen == {
        "bandwidth": [0.05], "distance": "geodesic", "cut_thresh": 0.2, "tolerance": 1e-5,
        "workers": 3, "engine": "numpy", "max_seconds": 9.0,
    }  # fmt: skip
    batch.ariadne_results(batch.options_for("ariadne"), TOOTH)
    assert seen["tolerance"] == module.DEFAULT_TOLERANCE


def test_a_crown_facing_down_is_warned_of_where_the_caller_measures_it(upside_down):
    options = batch.options_for("rfi")
    mesh = load_mesh(upside_down)
    with pytest.warns(UserWarning) as caught:
        same, columns = batch.oriented(options, mesh)
    (warning,) = caught
    assert str(warning.message) == (
        f"{mesh.name}: the crown faces -Z (its cervical margin lies above it); RFI, OPC and "
        "the other orientation-dependent metrics assume it faces +Z: use --orient cervix"
    )
    assert attributed_here(warning)
    assert same is mesh and columns == {"orient": "none", "rotation": ""}
    turned, columns = batch.oriented(batch.options_for("rfi", orient="cervix"), mesh)
    assert columns["orient"] == "cervix" and columns["rotation"]
    assert turned.vertices[:, 2].mean() > mesh.vertices[:, 2].mean()


def test_closed_and_open_surfaces_are_told_apart(ball):
    assert batch.is_closed(load_mesh(ball)) is True
    assert batch.is_closed(Mesh(*hemisphere(8, 24))) is False


def test_the_preset_column_names_the_default_preset():
    assert batch.preset_column(batch.METRICS["slope"], batch.options_for("slope")) == {
        "preset": "molar"
    }
    doolkit = batch.options_for("slope", slope_preset="doolkit")
    assert batch.preset_column(batch.METRICS["slope"], doolkit) == {"preset": "doolkit"}
    assert batch.preset_column(batch.METRICS["ariadne"], batch.options_for("metrics")) == {}


def test_a_metrics_columns_are_measured_on_the_mesh_as_its_program_reads_it(tmp_path):
    from dnekit.metrics.dne import dne

    path = tmp_path / "dome.ply"  # double-precision coordinates, which Rvcg rounds
    V, F = hemisphere(16, 48)
    save_ply(path, Mesh(V * 1.1 + 0.01, F))
    columns = batch.metric_columns(batch.METRICS["dne"], batch.options_for("dne"), str(path))
    assert float(columns["dne"]) == dne(rvcg_read(load_mesh(path))).dne
    assert float(columns["dne"]) != dne(load_mesh(path)).dne


def test_a_closed_surface_is_refused_by_metrics_that_need_a_margin_to_orient(ball):
    opcr = batch.METRICS["opcr"]
    with pytest.raises(MeshError, match="no cervical margin to orient by"):
        batch.metric_columns(opcr, batch.options_for("opcr", orient="cervix"), ball)
    columns = batch.metric_columns(opcr, batch.options_for("opcr", orient="none"), ball)
    assert columns["orient"] == "none" and float(columns["opcr"]) > 0


def test_the_rfi_row_carries_gamma_as_doolkit_reads_the_file_after_rfi_ungar():
    row = batch.rfi_row(batch.options_for("rfi"), TOOTH)
    gamma = batch.metric_columns(batch.METRICS["gamma"], batch.options_for("metrics"), TOOTH)
    assert row["gamma"] == gamma["gamma"] and isinstance(row["gamma"], str | float)
    names = list(row)
    assert names.index("gamma") == names.index("rfi_ungar") + 1


def test_unknown_metrics_are_named_with_the_choices():
    everything = ", ".join(batch.METRICS)
    with pytest.raises(ParameterError) as raised:
        batch.chosen_metrics("dne, nope, zilch")
    assert str(raised.value) == f"unknown metrics nope, zilch; choose from {everything}, or all"
    with pytest.raises(ParameterError) as raised:
        batch.chosen_metrics(" , ")
    assert str(raised.value) == f"unknown metrics (none given); choose from {everything}, or all"
    assert batch.chosen_metrics("slope,dne,slope") == ["slope", "dne"]


def test_the_wide_row_equals_each_metrics_own_columns():
    options = batch.options_for("metrics", metrics="all", orient="cervix")
    chosen = [batch.METRICS[name] for name in batch.chosen_metrics("all")]
    row = batch.metrics_row(chosen, options, TOOTH)
    for metric in chosen:
        own = batch.metric_columns(metric, options, TOOTH)
        assert {k: row[k] for k in own} == own, metric.name


def test_a_metric_that_does_not_apply_is_left_empty_with_one_warning(ball):
    options = batch.options_for("metrics", metrics="slope,rfi,opcr,dne", orient="cervix")
    chosen = [batch.METRICS[name] for name in batch.chosen_metrics(options.metrics)]
    with pytest.warns(UserWarning) as caught:
        row = batch.metrics_row(chosen, options, ball)
    (warning,) = caught
    rfi_reason = batch.METRICS["rfi"].not_applicable(True, "cervix")
    margin_reason = batch.METRICS["opcr"].not_applicable(True, "cervix")
    # one reason, the metrics it stops named together, in the order of the reasons met
    assert str(warning.message) == (
        f"{ball}: not measured (left empty): slope, opcr: {margin_reason}; rfi: {rfi_reason}"
    )
    assert attributed_here(warning)
    for name in ("slope", "rfi", "opcr"):
        empty = batch.empty_columns(batch.METRICS[name], options)
        assert empty and all(row[k] == "" for k in empty if k not in ("orient", "rotation"))
    assert float(row["dne"]) > 0
    assert list(row)[:2] == ["file", "slope"]
    # measured as it lies, slope and opcr apply
    options.orient = "none"
    with pytest.warns(UserWarning) as caught:
        row = batch.metrics_row(chosen, options, ball)
    assert [str(w.message) for w in caught] == [
        f"{ball}: not measured (left empty): rfi: {rfi_reason}"
    ]
    assert float(row["slope"]) > 0 and float(row["opcr"]) > 0


def test_per_vertex_names_take_as_many_folders_as_set_the_meshes_apart(tmp_path, monkeypatch):
    root = tmp_path.resolve()
    parts = "__".join(root.parts[1:])
    a, b, c = root / "a" / "tooth.ply", root / "b" / "tooth.ply", root / "c" / "a__tooth.ply"
    names = batch.per_vertex_names([str(a), str(b), str(c)])
    assert names == {
        str(a): f"{root.name}__a__tooth.ply.ariadne.csv",  # a__tooth.ply is c's: one more
        str(b): "b__tooth.ply.ariadne.csv",
        str(c): "c__a__tooth.ply.ariadne.csv",
    }
    # Deep paths apart only at their top folders.
    x, y = root / "x" / "s" / "t.ply", root / "y" / "s" / "t.ply"
    assert batch.per_vertex_names([str(x), str(y)]) == {
        str(x): "x__s__t.ply.ariadne.csv",
        str(y): "y__s__t.ply.ariadne.csv",
    }
    # The same file named twice: numbered from 2.
    monkeypatch.chdir(root)
    same = batch.per_vertex_names(["a/tooth.ply", "./a/tooth.ply", "a/../a/tooth.ply"])
    assert sorted(same.values()) == [
        f"2__{parts}__a__tooth.ply.ariadne.csv",
        f"3__{parts}__a__tooth.ply.ariadne.csv",
        f"{parts}__a__tooth.ply.ariadne.csv",
    ]
    assert batch.per_vertex_names(["t.ply"]) == {"t.ply": "t.ply.ariadne.csv"}


def test_a_run_record_holds_every_field_with_its_value(tmp_path, monkeypatch):
    from dnekit.provenance import lock_digest

    (tmp_path / "a.ply").write_bytes(b"abc")
    (tmp_path / "b.ply").write_bytes(b"defgh")
    record = batch.run_record(
        ["a.ply", "b.ply"], {"b.ply": "why"}, {"x": 1}, ["dnekit one", "dnekit two"],
        folder=tmp_path, digests={"b.ply": "known"},
    )  # fmt: skip
    assert record["dnekit_run_record"] == 1
    assert {"dnekit", "numpy", "shapely", "libigl"} <= set(record["versions"])
    assert record["lock_sha256"] == lock_digest()
    assert record["meshes"] == [
        {"file": "a.ply", "sha256": batch.sha256_of(tmp_path / "a.ply"), "bytes": 3},
        {"file": "b.ply", "sha256": "known", "bytes": 5},
    ]
    assert record["failed"] == {"b.ply": "why"} and record["settings"] == {"x": 1}
    assert record["command"] == "dnekit two" and record["commands"] == ["dnekit one", "dnekit two"]
    monkeypatch.chdir(tmp_path)  # no folder: the working directory
    assert batch.run_record(["a.ply"], {}, {}, ["c"])["meshes"][0]["bytes"] == 3
    assert batch.sha256_of(tmp_path / "a.ply") == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )


def test_cells_are_read_as_numbers_exactly():
    assert batch.as_number(True) is None and batch.as_number(None) is None
    assert batch.as_number(np.int64(3)) == 3 and type(batch.as_number(np.int64(3))) is int
    assert type(batch.as_number(np.float32(0.5))) is float
    for text, value in (("12", 12), (" -7 ", -7)):
        assert batch.as_number(text) == value and type(batch.as_number(text)) is int
    for text, value in (("1.5", 1.5), ("1e5", 1e5), ("1E5", 1e5), (".5", 0.5), ("2.", 2.0)):
        assert batch.as_number(text) == value and type(batch.as_number(text)) is float
    assert math.isnan(batch.as_number("NaN")) and batch.as_number("-INF") == -math.inf
    assert batch.as_number("inf") == math.inf
    for text in ("", "e5", "1e", "=1+2", "one", "1,5"):
        assert batch.as_number(text) is None, text


def test_csv_goes_to_a_file_or_standard_output_byte_for_byte(tmp_path, monkeypatch, capsysbinary):
    rows = [{"file": "t\udcff.ply", "dne": 1.5}]  # a file name that is not UTF-8
    path = tmp_path / "t.csv"
    batch.write_csv(path, rows)
    assert path.read_bytes() == b"file,dne\nt\xff.ply,1.5\n"
    batch.write_csv("-", rows)
    assert capsysbinary.readouterr().out == b"file,dne\nt\xff.ply,1.5\n"
    assert not Path("-").exists()
    batch.write_csv(None, rows)
    assert capsysbinary.readouterr().out == b"file,dne\nt\xff.ply,1.5\n"
    text = io.StringIO()  # a text stream in standard output's place (a notebook)
    monkeypatch.setattr("sys.stdout", text)
    batch.write_csv(None, rows)
    assert text.getvalue() == "file,dne\nt\ufffd.ply,1.5\n"


def test_the_options_of_a_command_start_from_its_defaults():
    options = batch.options_for("dne")
    assert options.meshes == ["<mesh>"] and options.keep_going is False
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        batch.options_for("metrics")


def test_a_metric_that_does_not_apply_says_its_own_reason_not_a_later_error(ball):
    with pytest.raises(MeshError) as raised:
        batch.metric_columns(
            batch.METRICS["opcr"], batch.options_for("opcr", orient="cervix"), ball
        )
    assert str(raised.value) == f"{ball}: " + batch.METRICS["opcr"].not_applicable(True, "cervix")
    with pytest.raises(MeshError) as raised:
        batch.metric_columns(batch.METRICS["rfi"], batch.options_for("rfi", orient="none"), ball)
    assert str(raised.value) == f"{ball}: " + batch.METRICS["rfi"].not_applicable(True, "none")


def test_a_preset_that_reads_the_file_as_given_is_read_so(tmp_path):
    from dnekit.metrics.dne import dne

    path = tmp_path / "dome.ply"  # double precision, which Rvcg's reading would round
    V, F = hemisphere(16, 48)
    save_ply(path, Mesh(V * 1.1 + 0.01, F))
    options = batch.options_for("dne", preset="morphotester")
    columns = batch.metric_columns(batch.METRICS["dne"], options, str(path))
    as_given = dne(load_mesh(path), preset="morphotester").dne
    assert float(columns["dne"]) == as_given
    wide = batch.options_for("metrics", metrics="dne", preset="morphotester")
    row = batch.metrics_row([batch.METRICS["dne"]], wide, str(path))
    assert float(row["dne"]) == as_given


def test_the_preset_column_names_molar_where_the_option_is_left_unset():
    options = batch.options_for("opc")
    assert options.opc_preset is None
    assert batch.preset_column(batch.METRICS["opc"], options) == {"preset": "molar"}


def test_a_left_empty_metric_has_the_columns_it_has_where_it_applies(ball, tmp_path):
    dome = tmp_path / "dome.ply"
    save_ply(dome, Mesh(*hemisphere(8, 24)))
    options = batch.options_for("metrics", metrics="all", orient="cervix")
    chosen = [batch.METRICS[name] for name in batch.chosen_metrics("all")]
    with pytest.warns(UserWarning):
        row = batch.metrics_row(chosen, options, ball)
    for metric in chosen:
        if metric.not_applicable(True, "cervix") is None:
            continue
        where_it_applies = batch.metric_columns(metric, options, str(dome))
        empty = {k: v for k, v in where_it_applies.items() if k not in ("orient", "rotation")}
        assert all(row[k] == "" for k in empty), metric.name
        assert set(batch.empty_columns(metric, options)) == set(where_it_applies), metric.name
    assert row["orient"] == row["rotation"] == ""  # nothing was turned


def test_the_patch_rows_name_their_columns_number_their_bins_and_read_as_rvcg(tmp_path):
    from dnekit.metrics.networks import patches_by_bins

    V, F = hemisphere(10, 40)
    path = tmp_path / "dome.ply"
    save_ply(path, Mesh(V, np.concatenate([F, F[:1]])))  # one face twice: Rvcg drops it
    from dnekit.commands.parser import build_parser

    words = ["patches", str(path), "--by", "orientation", "--bins", "4"]
    options = build_parser().parse_args(words)
    rows = batch.patch_rows(options, str(path))
    assert [list(r) for r in rows[:1]] == [
        [
            "file",
            "by",
            "bin",
            "lower",
            "upper",
            "n_patches",
            "n_faces",
            "area",
            "orient",
            "rotation",
        ]
    ]
    expected = patches_by_bins(rvcg_read(load_mesh(path)), "orientation", 4)
    assert [r["bin"] for r in rows] == [1, 2, 3, 4]
    assert [r["upper"] for r in rows] == ["90.0", "180.0", "270.0", "360.0"]
    assert [r["n_faces"] for r in rows] == [int(p.sizes.sum()) for p in expected]
    assert sum(r["n_faces"] for r in rows) == len(F)  # the repeated face is not counted
    options.min_faces, options.each_patch = 2, True
    each = batch.patch_rows(options, str(path))
    assert list(each[0]) == ["file", "by", "bin", "lower", "upper", "patch", "n_faces", "area",
                             "orient", "rotation"]  # fmt: skip
    assert float(each[0]["area"]) == expected[0].areas[0]
    options.min_faces = 10**6  # no patch anywhere: the file keeps one row
    assert batch.patch_rows(options, str(path)) == [
        {"file": str(path), "by": "orientation", "bin": "", "lower": "", "upper": "",
         "patch": "", "n_faces": 0, "area": "", "orient": "none", "rotation": ""}
    ]  # fmt: skip
    options.min_faces, options.each_patch = 50, False
    assert [r["n_patches"] for r in batch.patch_rows(options, str(path))] == [
        p.n_patches for p in patches_by_bins(rvcg_read(load_mesh(path)), "orientation", 4, None, 50)
    ]


def test_a_run_record_is_written_as_indented_json_with_a_final_newline():
    assert batch.record_bytes({"b": [1, "é"], "a": None}) == (
        b'{\n "b": [\n  1,\n  "\\u00e9"\n ],\n "a": null\n}\n'
    )
