"""Paired files in `dnekit app` (`dnekit.app.paired`), spoken to as a page speaks to it: an
outer enamel surface and its enamel-dentine junction paired by a sample sheet's edj_path or
typed in the files' table; their thickness is `dnekit thickness`'s, and the commands the run
record gives make both downloaded tables byte for byte; the thickness map is drawn only for a
paired file."""

import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import data_mesh
from dnekit.app.files import paired
from dnekit.errors import ParameterError

DOOLKIT = Path(__file__).parent / "data" / "doolkit"
OES, EDJ = "Pongo_EM.ply", "Pongo_DE.ply"
SOURCES = {
    OES: DOOLKIT / "doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply",
    EDJ: DOOLKIT / "doolkit_Pongo_pygmaeus_SMF-1117_DE_50k.ply",
    "low.ply": data_mesh("signdne_low.ply"),
}


def test_a_file_is_one_pairs_surface_or_one_pairs_junction():
    names = ["a.ply", "b.ply", "c.ply"]
    pairs = paired({}, names, "a.ply", "b.ply")
    assert pairs == {"a.ply": "b.ply"}
    assert paired(pairs, names, "a.ply", "c.ply") == {"a.ply": "c.ply"}  # another junction
    assert paired(pairs, names, "a.ply", "") == {}  # none
    for oes, edj, said in (
        ("a.ply", "x.ply", "no added file is named 'x.ply'"),
        ("c.ply", "c.ply", "a file is not its own EDJ"),
        ("b.ply", "c.ply", "b.ply is the EDJ of a.ply"),
        ("c.ply", "b.ply", "b.ply is already another file's EDJ"),
        ("c.ply", "a.ply", "a.ply is already another file's EDJ or has an EDJ of its own"),
    ):
        with pytest.raises(ParameterError, match=said):
            paired(pairs, names, oes, edj)


def test_a_run_measures_each_pair_after_its_files_and_says_why_one_has_no_thickness(
    tmp_path, monkeypatch
):
    """The run's jobs in real workers: the pair of two good files is measured once both are
    (its row `dnekit thickness`'s), a pair whose junction cannot be read is said."""
    import time

    from dnekit.app.runs import AppSettings
    from dnekit.app.session import Run
    from dnekit.app.workers import Workers
    from dnekit.commands.batch import thickness_row

    for name, path in SOURCES.items():
        shutil.copy(path, tmp_path / name)
    (tmp_path / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    names = [*SOURCES, "broken.ply"]
    workers = Workers(2)
    try:
        run = Run(workers, "tab", tmp_path, names, AppSettings(metrics=("dne",)),
                  {OES: EDJ, "low.ply": "broken.ply", "gone.ply": EDJ})  # fmt: skip
        assert run.pairs == [(OES, EDJ), ("low.ply", "broken.ply")]  # of the run's files only
        deadline = time.monotonic() + 120
        while (run.pending or run.waiting) and time.monotonic() < deadline:
            run.collect()
            time.sleep(0.1)
        assert not run.pending and run.measured() == 4 and list(run.failures()) == ["broken.ply"]
        monkeypatch.chdir(tmp_path)  # the row names the files as the app's folder holds them
        assert run.thickness_rows() == [thickness_row(OES, EDJ, False)]
        assert run.thickness_failures() == {
            "low.ply": "low.ply and its EDJ broken.ply: no thickness, broken.ply was not measured"
        }
    finally:
        workers.stop()


def run_recorded(folder: Path, record: dict) -> None:
    for command in record["commands"]:
        words = shlex.split(command)
        done = subprocess.run(
            [sys.executable, "-m", "dnekit.cli", *words[1:]], cwd=folder, capture_output=True
        )
        assert done.returncode == 0, done.stderr


@pytest.mark.slow
def test_paired_files_are_measured_recorded_and_mapped_as_the_commands_do(tmp_path):
    from app_process import App
    from shiny_client import ShinyClient, page_inputs

    app = App(tmp_path / "settings.json")
    client = ShinyClient(app.port, app.token)
    try:
        files = [(name, path.read_bytes()) for name, path in SOURCES.items()]
        client.upload("meshes", [(name, data, len(data)) for name, data in files])
        client.wait_for(lambda c: len(c.table("files")) == 3, 60, "the files")
        sheet = (
            "specimen_id\tpath\tgenus\tdiet\tedj_path\n"
            f"Pongo\tscans/{OES}\tPongo\tfrugivore\tscans/{EDJ}\n"
            "low\tlow.ply\tAlouatta\tfolivore\t\n"
        ).encode()
        client.update(**page_inputs(sheet_column="diet"))
        client.upload("sheet", [("sheet.tsv", sheet, len(sheet))])
        client.wait_for(lambda c: "paired with their EDJ" in c.text("message"), 20, "the sheet")
        assert "1 paired with their EDJ (edj_path)" in client.text("message")
        client.wait_for(lambda c: c.table("files")[0].get("measurable") == 1, 60, "the checks")
        cells = {row["file"]: row["edj"] for row in client.table("files")}
        assert cells == {OES: EDJ, EDJ: f"(the EDJ of {OES})", "low.ply": ""}

        # Typed in the files' table: a junction of its own is refused, with the reason.
        answer = client.call(
            "data_frame_patches_files", [{"row_index": 1, "column_index": 2, "value": "low.ply"}]
        )
        assert "is the EDJ of" in json.dumps(answer)
        client.update(**page_inputs())
        client.click("run")
        done = lambda c: str(c.values.get("progress", "")).startswith("Done")  # noqa: E731
        client.wait_for(done, 120, "the run")
        client.wait_for(lambda c: c.table("thickness"), 20, "the thickness table")
        assert client.text("thickness_progress") == "Enamel thickness of 1 of 1 pairs."
        # All done, the poll's timer stops: an idle page is sent nothing.
        client.pump(1.0)
        before = client.received
        client.pump(2.0)
        assert client.received == before
        (row,) = client.table("thickness")
        assert (row["oes"], row["edj"], row["method"]) == (OES, EDJ, "closest")
        # doolkit 1.42.2's oedist of this pair (tests/data/networks/oedist.tsv), to 6 digits
        assert row["thickness_mean"] == "1.16764" and row["n_faces"] == 30974
        status, headers, table = client.download("download_thickness_csv")
        assert status == 200 and "dnekit-thickness.csv" in headers["content-disposition"]
        _, _, metrics = client.download("download_csv")
        _, _, record_bytes = client.download("download_record")
        record = json.loads(record_bytes)
        assert record["pairs"] == [{"oes": OES, "edj": EDJ}] and record["thickness_failed"] == {}
        again = tmp_path / "again"
        again.mkdir()
        for name, path in SOURCES.items():
            shutil.copy(path, again / name)
        run_recorded(again, record)
        assert (again / "dnekit-thickness.csv").read_bytes() == table
        assert (again / "dnekit-metrics.csv").read_bytes() == metrics

        # The thickness map of the paired file; none for the junction itself.
        client.update(look_file=EDJ, map_layer="thickness")
        client.pump(0.3)
        client.click("look")
        client.wait_for(lambda c: "Not shown" in c.text("message"), 20, "the refusal")
        assert "measured with its enamel-dentine junction" in client.text("message")
        client.update(look_file=OES, map_layer="thickness")
        client.pump(0.3)
        client.click("look")
        client.wait_for(lambda c: c.values.get("map_image"), 120, "the thickness map")
        status, headers, png = client.download("download_map_png")
        assert status == 200 and png[:8] == b"\x89PNG\r\n\x1a\n"
        assert headers["content-disposition"].endswith('.thickness.png"')
        map_of = ["map", str(again / OES), "--layer", "thickness", "--edj", str(again / EDJ)]
        out = tmp_path / "map.png"
        from dnekit.cli import main

        # (the app's scale bar is in the file's units, which it is not told)
        assert main([*map_of, "--orient", "none", "--units", "file units", "-o", str(out)]) == 0
        assert png == out.read_bytes()  # the map `dnekit map --edj` draws

        # Unpaired (typed empty), the next run measures no pair.
        answer = client.call(
            "data_frame_patches_files", [{"row_index": 0, "column_index": 2, "value": ""}]
        )
        client.click("run")
        client.pump(1.0)
        client.wait_for(done, 120, "the second run")
        assert client.text("thickness_progress").startswith("No pairs")
        # The first run's maps went with it (another run's settings would draw others).
        sessions = app.root() / "sessions"
        assert list(sessions.glob("*/maps/*")) == [] and list(sessions.glob("*/views/*")) == []
    finally:
        client.close()
        log = app.stop()
    assert "Traceback" not in log, log[-3000:]
