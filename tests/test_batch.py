"""The batch layer (`dnekit.commands.batch`) that the command line, the app and the workflow share:
options with the commands' defaults, keep-going, the rows of `dnekit metrics` and
all-or-nothing writing."""

from pathlib import Path

import pytest

from conftest import data_mesh
from dnekit.cli import main
from dnekit.commands import batch
from dnekit.errors import MeshError, ParameterError

ROOT = Path(__file__).resolve().parents[1]
TEETH = ["molar_Tooth.ply", "callicebus_ariadne.ply", "signdne_low.ply"]


def test_options_have_the_command_lines_defaults_and_refuse_unknown_ones():
    options = batch.options_for("metrics")
    assert (options.metrics, options.orient, options.preset) == (
        "ariadne,dne,rfi,opcr",
        "none",
        "molar",
    )
    assert options.bandwidth == [0.08] and options.keep_going is False
    changed = batch.options_for("metrics", orient="cervix", metrics="all")
    assert (changed.orient, changed.metrics) == ("cervix", "all")
    with pytest.raises(ParameterError, match="dnekit metrics has no option 'colour'"):
        batch.options_for("metrics", colour="red")


def test_the_rows_of_metrics_are_the_commands_byte_for_byte(tmp_path, capsys):
    paths = [str(data_mesh(name)) for name in TEETH]
    arguments = ["--metrics", "all", "--orient", "cervix", "--distance", "euclidean"]
    out = tmp_path / "command.csv"
    assert main(["metrics", *paths, *arguments, "--output", str(out)]) == 0
    options = batch.options_for("metrics", metrics="all", orient="cervix", distance="euclidean")
    chosen = [batch.METRICS[name] for name in batch.chosen_metrics(options.metrics)]
    measured = batch.measure_each(paths, lambda p: [batch.metrics_row(chosen, options, p)], False)
    assert measured.failures == []
    assert batch.csv_bytes(measured.rows) == out.read_bytes()


def test_a_bad_file_stops_the_batch_or_is_reported_while_the_others_are_measured(tmp_path):
    broken = tmp_path / "broken.ply"
    broken.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")  # cut short
    paths = [str(data_mesh("molar_Tooth.ply")), str(broken), str(data_mesh("signdne_low.ply"))]
    options = batch.options_for("dne")
    metric = batch.METRICS["dne"]

    def rows_for(path):
        return [batch.metric_row(metric, options, path)]

    with pytest.raises(MeshError, match="broken.ply"):
        batch.measure_each(paths, rows_for, keep_going=False)
    said = []
    measured = batch.measure_each(paths, rows_for, True, lambda path, why: said.append(path))
    assert [row["file"] for row in measured.rows] == [paths[0], paths[2]]
    assert [path for path, _ in measured.failures] == said == [paths[1]]
    assert "broken.ply" in measured.failures[0][1]


def test_a_table_and_its_extra_files_are_written_together_or_not_at_all(tmp_path):
    rows = [{"file": "a.ply", "dne": "1.5"}]
    extra = tmp_path / "pv" / "a.csv"
    batch.write_table(rows, tmp_path / "out.csv", [(extra, b"vertex\n0\n")])
    assert (tmp_path / "out.csv").read_bytes() == b"file,dne\na.ply,1.5\n"
    assert extra.read_bytes() == b"vertex\n0\n"
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where a folder should be")
    with pytest.raises(OSError):
        batch.write_table(rows, tmp_path / "second.csv", [(blocked / "b.csv", b"x\n")])
    assert not (tmp_path / "second.csv").exists()


def test_a_metric_that_does_not_apply_is_a_mesh_error_naming_the_file(tmp_path):
    from dnekit.mesh.core import Mesh
    from dnekit.mesh.formats import save_ply
    from dnekit.mesh.shapes import icosphere

    ball = tmp_path / "ball.ply"
    save_ply(ball, Mesh(*icosphere(2)))
    with pytest.raises(MeshError, match="ball.ply.*closed|closed.*ball.ply"):
        batch.metric_columns(batch.METRICS["rfi"], batch.options_for("rfi"), str(ball))


def test_a_commands_run_record_reproduces_its_table(tmp_path):
    import json
    import shlex
    import shutil
    import subprocess
    import sys

    for name in TEETH:
        shutil.copy(data_mesh(name), tmp_path / name)
    (tmp_path / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\n")
    words = ["metrics", *TEETH, "broken.ply", "--metrics", "dne,rfi,slope", "--keep-going"]
    words += ["--orient", "cervix", "-o", "table.csv", "--record", "record.json"]
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", *words], cwd=tmp_path, capture_output=True
    )
    assert done.returncode == 1  # the broken file, reported; the others written
    record = json.loads((tmp_path / "record.json").read_text())
    assert record["command"] == shlex.join(["dnekit", *words]) == record["commands"][-1]
    assert [m["file"] for m in record["meshes"]] == [*TEETH, "broken.ply"]
    assert record["meshes"][0]["sha256"] == batch.sha256_of(tmp_path / TEETH[0])
    assert list(record["failed"]) == ["broken.ply"] and record["settings"]["orient"] == "cervix"
    assert record["versions"]["dnekit"] and record["lock_sha256"]
    table = (tmp_path / "table.csv").read_bytes()
    (tmp_path / "table.csv").unlink()
    again = shlex.split(record["command"])[1:]
    subprocess.run([sys.executable, "-m", "dnekit.cli", *again], cwd=tmp_path, capture_output=True)
    assert (tmp_path / "table.csv").read_bytes() == table


def test_a_record_may_not_be_the_table_or_an_input(tmp_path):
    tooth = str(data_mesh("signdne_low.ply"))
    assert (
        main(["dne", tooth, "-o", str(tmp_path / "t.csv"), "--record", str(tmp_path / "t.csv")])
        == 1
    )
    assert main(["dne", tooth, "--record", tooth]) == 1
    assert not (tmp_path / "t.csv").exists()


def test_a_table_for_standard_output_is_printed_only_after_its_files_are_written(
    tmp_path, monkeypatch, capsys
):
    """All or nothing, standard output included: a run record that cannot be written
    leaves nothing printed."""

    rows = [{"file": "a.ply", "dne": 1.5}]

    def fails(pairs):
        raise OSError(28, "No space left on device", str(pairs[0][0]))

    monkeypatch.setattr(batch, "write_all_atomically", fails)
    with pytest.raises(OSError, match="No space left"):
        batch.write_table(rows, None, [(tmp_path / "record.json", b"{}")])
    assert capsys.readouterr().out == ""
    monkeypatch.undo()
    batch.write_table(rows, "-", [(tmp_path / "record.json", b"{}")])
    assert capsys.readouterr().out == "file,dne\na.ply,1.5\n"
    assert (tmp_path / "record.json").read_bytes() == b"{}"
