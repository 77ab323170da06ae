"""The app's settings, run record and measurement of one file (`dnekit.app.runs`), without a
browser: the commands it records reproduce its rows byte for byte, with and without a
preparation; settings survive a file; bad settings are refused with the reason."""

import json
import shlex
import shutil
import subprocess
import sys
from dataclasses import asdict

import pytest

from conftest import data_mesh
from dnekit.app import runs as app_runs
from dnekit.commands import batch
from dnekit.errors import ParameterError

TEETH = ["molar_Tooth.ply", "signdne_low.ply"]


@pytest.fixture()
def folder(tmp_path):
    for name in TEETH:
        shutil.copy(data_mesh(name), tmp_path / name)
    return tmp_path


def run_commands(folder, commands):
    for command in commands:
        words = shlex.split(command)
        assert words[0] == "dnekit"
        done = subprocess.run(
            [sys.executable, "-m", "dnekit.cli", *words[1:]], cwd=folder, capture_output=True
        )
        assert done.returncode in (0, 1), done.stderr
    return (folder / "dnekit-metrics.csv").read_bytes()


@pytest.mark.parametrize(
    "settings",
    [
        app_runs.AppSettings(metrics=("dne", "rfi", "opc"), convention="doolkit", orient="none"),
        app_runs.AppSettings(
            metrics=("ariadne", "dne", "slope"),
            convention="exact",
            bandwidths=(0.06, 0.1),
            distance="euclidean",
            prepare="decimate",
            prepare_faces=3000,
        ),
        app_runs.AppSettings(
            metrics=("dne", "arc"), prepare="smooth", smooth_method="taubin", smooth_iterations=5
        ),
        app_runs.AppSettings(metrics=("dne", "rfi"), prepare="cut", cut_plane="z=2.5"),
        app_runs.AppSettings(metrics=("dne",), prepare="cut", cut_plane="-0,0,-1,2.5"),
        app_runs.AppSettings(
            metrics=("dne", "opcr"),
            prepare="crop",
            crop_by="slope",
            crop_keep="below",
            crop_threshold=60.000000000000014,
        ),  # fmt: skip
        app_runs.AppSettings(metrics=("dne", "rfi"), prepare="border"),
    ],
    ids=["as-given", "decimated", "smoothed", "cut", "cut-below", "crop", "border"],
)
def test_the_recorded_commands_reproduce_the_rows_byte_for_byte(folder, settings, tmp_path):
    outcomes = [app_runs.measure_file(str(folder), name, asdict(settings)) for name in TEETH]
    ok = [outcome for outcome in outcomes if outcome[0] == "ok"]
    if settings.prepare == "decimate":
        # signdne_low has 1,999 faces: it cannot be decimated to 3,000, and says so.
        assert outcomes[1][0] == "error" and "signdne_low.ply" in outcomes[1][1]
        assert len(ok) == 1
    else:
        assert len(ok) == 2
    rows = [outcome[1] for outcome in ok]
    assert rows[0]["file"] == app_runs.measured_name(settings, TEETH[0])
    if settings.prepare == "cut":  # above z = 2.5, or below it for the plane -z + 2.5 = 0
        from dnekit.mesh.formats import load_mesh

        heights = load_mesh(folder / rows[0]["file"]).vertices[:, 2]
        if settings.cut_plane.startswith(
            "-"
        ):  # a plane the command line must not take as an option
            assert heights.max() <= 2.5 + 1e-12
        else:
            assert heights.min() >= 2.5 - 1e-12
    if settings.prepare in ("crop", "border"):  # doolkit's dkcrop and dkborder's remainder
        from dnekit.mesh.formats import load_mesh
        from dnekit.metrics.networks import face_values
        from dnekit.prep.cutting import border_faces

        for name, row in zip(TEETH, rows, strict=True):
            given, prepared = load_mesh(folder / name), load_mesh(folder / row["file"])
            if settings.prepare == "crop":
                from dnekit.mesh.rvcg import rvcg_read

                kept = face_values(rvcg_read(given), "slope") < settings.crop_threshold
                assert len(prepared.faces) == kept.sum() < len(given.faces)
            else:
                border = border_faces(given)
                assert len(prepared.faces) == len(given.faces) - len(border) and len(border)
    again = tmp_path / "again"
    again.mkdir()
    for name in TEETH:
        shutil.copy(data_mesh(name), again / name)
    expected = batch.csv_bytes(batch.spreadsheet_safe(rows))  # what the app downloads
    assert run_commands(again, app_runs.commands(settings, TEETH)) == expected


def test_the_convention_sets_every_preset():
    words = app_runs.metric_arguments(app_runs.AppSettings(convention="exact"))
    assert words[words.index("--preset") + 1] == "molar"
    assert words[words.index("--rfi-preset") + 1] == "exact"
    options = app_runs.options(app_runs.AppSettings(convention="morphotester"))
    assert (options.preset, options.opc_preset, options.rfi_preset) == ("morphotester",) * 3


def test_settings_are_saved_loaded_and_taken_from_a_run_record(folder, tmp_path):
    settings = app_runs.AppSettings(metrics=("dne",), convention="doolkit", bandwidths=(0.05,))
    path = tmp_path / "conf" / "settings.json"
    assert app_runs.load_settings(path) == app_runs.AppSettings()  # none saved yet
    app_runs.save_settings(settings, path)
    assert app_runs.load_settings(path) == settings
    record = app_runs.run_record(settings, folder, TEETH, {"x.ply": "x.ply: broken"})
    assert app_runs.settings_from(json.loads(json.dumps(record))) == settings
    assert [m["file"] for m in record["meshes"]] == TEETH
    assert record["meshes"][0]["sha256"] == batch.sha256_of(folder / TEETH[0])
    assert record["command"] == record["commands"][-1] and "--keep-going" in record["command"]
    assert record["versions"]["dnekit"] and record["failed"] == {"x.ply": "x.ply: broken"}


@pytest.mark.parametrize(
    "change, reason",
    [
        ({"metrics": ("nope",)}, "unknown metrics nope"),
        ({"metrics": ()}, "none chosen"),
        ({"convention": "matlab"}, "unknown convention"),
        ({"bandwidths": (0.08, 0.08)}, "given twice"),
        ({"bandwidths": (-1.0,)}, "positive"),
        ({"prepare": "melt"}, "unknown preparation"),
        ({"orient": "sideways"}, "unknown distance or orientation: geodesic, sideways"),
        ({"distance": "manhattan"}, "unknown distance or orientation: manhattan, cervix"),
        ({"smooth_method": "sandpaper"}, "unknown preparation"),
        ({"prepare_faces": 3}, "at least 4 faces"),
        ({"smooth_iterations": 0}, "1 iteration"),
        ({"cut_plane": "w=1"}, "a plane is x=H, y=H, z=H or A,B,C,D"),
        ({"cut_keep": "sideways"}, "a cut keeps the side above or below, not 'sideways'"),
        ({"max_file_mb": 0.0}, "the limits must be positive"),
        ({"max_file_mb": 300.0, "max_session_mb": 200.0}, "no larger than a session's"),
    ],
)
def test_bad_settings_are_refused_with_the_reason(change, reason):
    with pytest.raises(ParameterError, match=reason):
        app_runs.AppSettings(**change).checked()


def test_a_file_that_is_not_settings_is_refused_with_its_name(tmp_path):
    path = tmp_path / "settings.json"
    path.write_text('{"colour": "red"}')
    with pytest.raises(ParameterError, match="not settings of dnekit app: colour"):
        app_runs.load_settings(path)
    path.write_text("{not json")
    with pytest.raises(ParameterError, match="settings.json: not dnekit app settings"):
        app_runs.load_settings(path)


def test_a_prepared_copys_name_fits_in_255_bytes():
    settings = app_runs.AppSettings(prepare="smooth")
    long = "é" * 125 + ".obj"  # 254 bytes
    prepared = app_runs.measured_name(settings, long)
    assert prepared.startswith("prepared/") and prepared.endswith(".ply")
    assert len(prepared.split("/", 1)[1].encode()) <= 255
    assert app_runs.measured_name(settings, "tooth.obj") == "prepared/tooth.obj.ply"
    assert app_runs.measured_name(settings, "tooth.PLY") == "prepared/tooth.PLY"
    assert app_runs.measured_name(app_runs.AppSettings(), long) == long


@pytest.mark.parametrize(
    "change, reason",
    [
        ({"metrics": ("dne", "bogus", "worse")}, "^unknown metrics bogus, worse$"),
        ({"metrics": ()}, r"^unknown metrics \(none chosen\)$"),
        ({"bandwidths": (0.0,)}, "^bandwidths must be positive numbers$"),
        ({"bandwidths": (0.08, 0.08)}, "^a bandwidth is given twice$"),
        ({"prepare_faces": 3}, "^a preparation needs at least 4 faces and 1 iteration$"),
        ({"smooth_iterations": 0}, "^a preparation needs at least 4 faces and 1 iteration$"),
        ({"max_file_mb": 0.0}, "^the limits must be positive numbers, a file's no larger than "
         "a session's: max_file_mb 0, max_session_mb 2000$"),
        ({"max_session_mb": float("inf"), "max_file_mb": 1.0}, "max_session_mb inf$"),
        ({"crop_by": "colour"}, "^a crop keeps the faces above or below a threshold of slope, "
         "inclination, orientation, elevation, angularity, dne, arc, not above of colour$"),
        ({"crop_keep": "inside"}, "not inside of elevation$"),
        ({"crop_threshold": float("nan")}, "^a crop's threshold is a number, not nan$"),
        ({"thickness_method": "calipers"}, "^the thickness is measured to the closest point or "
         "along the normal \\(ray\\), not 'calipers'$"),
    ],
)  # fmt: skip
def test_each_bad_setting_is_said_exactly(change, reason):
    with pytest.raises(ParameterError, match=reason):
        app_runs.AppSettings(**change).checked()


def test_the_limits_of_the_settings_are_allowed():
    # The smallest preparation, one iteration, a small file limit, a file as large as a session.
    settings = app_runs.AppSettings(
        prepare_faces=4, smooth_iterations=1, max_file_mb=0.5, max_session_mb=0.5
    )
    assert settings.checked() is settings


@pytest.mark.parametrize(
    "data, reason",
    [
        ([1, 2], "^not settings of dnekit app: not a JSON object$"),
        ({"settings": 3}, "^not settings of dnekit app: its settings are not an object$"),
        ({"colour": 1, "speed": 2}, "^not settings of dnekit app: colour, speed$"),
        ({"metrics": "dne"}, "^not settings of dnekit app: metrics is not a list$"),
        ({"prepare_faces": "many"}, "^not settings of dnekit app: '<' not supported"),
    ],
)
def test_what_is_not_settings_is_said(data, reason):
    with pytest.raises(ParameterError, match=reason):
        app_runs.settings_from(data)


def test_saving_keeps_a_fixed_token_and_the_file_its_owners(tmp_path):
    import stat

    path = tmp_path / "settings.json"
    token = "a" * 43
    path.write_text(json.dumps({"token": token}))
    app_runs.save_settings(app_runs.AppSettings(), path)
    saved = json.loads(path.read_text())
    assert saved["token"] == token and saved["metrics"] == ["ariadne", "dne", "rfi", "opcr"]
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert path.read_text().startswith('{\n "metrics": [\n  "ariadne"')  # one space a level
    plain = tmp_path / "plain.json"
    app_runs.save_settings(app_runs.AppSettings(), plain)
    assert "token" not in json.loads(plain.read_text())


def test_the_run_record_names_each_files_group_and_given_name(folder):
    names = sorted(p.name for p in folder.iterdir())
    record = app_runs.run_record(
        app_runs.AppSettings(), folder, names, {},
        groups={names[0]: "folivore", names[1]: ""},
        given_names={names[0]: names[0], names[1]: "tooth.ply"},
    )  # fmt: skip
    assert len(record["commands"]) == 1  # nothing to prepare: only dnekit metrics
    meshes = {m["file"]: m for m in record["meshes"]}
    assert meshes[names[0]]["group"] == "folivore" and "group" not in meshes[names[1]]
    assert meshes[names[1]]["given_name"] == "tooth.ply" and "given_name" not in meshes[names[0]]
    assert record["commands"][-1].endswith("--output dnekit-metrics.csv -- " + " ".join(names))


def test_a_long_name_is_cut_to_fit_255_bytes_with_its_ply_suffix():
    settings = app_runs.AppSettings(prepare="decimate")
    name = "é" * 125 + ".obj"  # 254 bytes: with ".ply", 258; cut a character at a time
    measured = app_runs.measured_name(settings, name)
    assert measured == f"{app_runs.PREPARED_FOLDER}/" + "é" * 125 + "..ply"
    assert len(measured.split("/", 1)[1].encode()) == 255
    assert app_runs.measured_name(app_runs.AppSettings(), name) == name  # nothing prepared


def test_a_name_the_app_kept_as_given_has_no_given_name(folder):
    names = sorted(p.name for p in folder.iterdir())
    record = app_runs.run_record(
        app_runs.AppSettings(), folder, names, {}, given_names={names[1]: "tooth.ply"}
    )
    meshes = {m["file"]: m for m in record["meshes"]}
    assert "given_name" not in meshes[names[0]] and meshes[names[1]]["given_name"] == "tooth.ply"


def test_a_bad_fixed_token_is_refused_naming_the_file(tmp_path):
    path = tmp_path / "settings.json"
    path.write_text(json.dumps({"token": "short"}))
    with pytest.raises(ParameterError, match=f"^{path}: token"):
        app_runs.load_token(path)


def test_a_worker_measures_a_prepared_copy_quietly_and_passes_on_its_warnings(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)  # the worker changes to the session's folder
    shutil.copy(data_mesh("Cercocebus_atys_89373.ply"), tmp_path / "c.ply")
    settings = app_runs.AppSettings(metrics=("arc",), prepare="decimate", prepare_faces=2000)
    kind, row, warned = app_runs.measure_file(str(tmp_path), "c.ply", asdict(settings))
    assert kind == "ok" and row["file"] == "prepared/c.ply"
    assert (tmp_path / "prepared" / "c.ply").is_file()
    assert capsys.readouterr() == ("", "")  # the preparation's report is not printed
    plain = app_runs.AppSettings(metrics=("arc",))
    kind, row, warned = app_runs.measure_file(str(tmp_path), "c.ply", asdict(plain))
    assert kind == "ok" and any("Voronoi area below single precision" in w for w in warned)


def test_a_worker_passes_on_the_warnings_of_a_file_that_then_fails(tmp_path, monkeypatch):
    import warnings

    from dnekit.commands import batch
    from dnekit.errors import MeshError

    def warns_then_fails(metrics, options, path):
        warnings.warn("a warning before the failure", UserWarning, stacklevel=1)
        raise MeshError("cannot be measured", path)

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(batch, "metrics_row", warns_then_fails)
    shutil.copy(data_mesh("molar_Tooth.ply"), tmp_path / "t.ply")
    kind, reason, warned = app_runs.measure_file(
        str(tmp_path), "t.ply", asdict(app_runs.AppSettings())
    )
    assert (kind, reason, warned) == (
        "error",
        "t.ply: cannot be measured",
        ["a warning before the failure"],
    )


PONGO = ("doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply", "doolkit_Pongo_pygmaeus_SMF-1117_DE_50k.ply")


@pytest.mark.parametrize(
    "settings",
    [
        app_runs.AppSettings(metrics=("dne",), orient="none"),
        pytest.param(
            app_runs.AppSettings(
                metrics=("dne", "opcr"),
                prepare="decimate",
                prepare_faces=20_000,
                thickness_method="ray",
            ),
            marks=pytest.mark.slow,  # two 50,000-face surfaces decimated, then again
        ),  # fmt: skip
    ],
    ids=["as-given", "decimated-ray"],
)
def test_the_recorded_commands_reproduce_the_thickness_of_paired_files(settings, tmp_path):
    """A file paired with its enamel-dentine junction: its thickness row (on the measured
    copies) is `dnekit thickness`'s, doolkit's oedist as given; the recorded commands make
    both tables byte for byte; a pair whose junction failed is said, not measured."""
    from pathlib import Path

    doolkit = Path(__file__).parent / "data" / "doolkit"
    made, again = tmp_path / "made", tmp_path / "again"
    for folder in (made, again):
        folder.mkdir()
        for name in PONGO:
            shutil.copy(doolkit / name, folder / name)
        shutil.copy(data_mesh("signdne_low.ply"), folder / "signdne_low.ply")
    names = [*PONGO, "signdne_low.ply"]
    outcomes = [app_runs.measure_file(str(made), name, asdict(settings)) for name in names]
    rows = [outcome[1] for outcome in outcomes if outcome[0] == "ok"]
    kind, row, _ = app_runs.measure_pair(str(made), *PONGO, asdict(settings))
    assert kind == "ok", row
    assert row["oes"] == app_runs.measured_name(settings, PONGO[0])
    if (
        settings.prepare == "none"
    ):  # doolkit 1.42.2's oedist (tests/data/networks), Morpho in single precision
        assert row["n_faces"] == 30974 and row["method"] == "closest"
        assert float(row["thickness_mean"]) == pytest.approx(1.1676441885867548, rel=1e-6)
        assert float(row["thickness_max"]) == pytest.approx(1.7699981530507405, rel=1e-6)
    else:
        assert row["n_faces"] == 20_000 and row["method"] == "ray"
        # signdne_low (1,999 faces) cannot be decimated to 20,000: a pair with it fails.
        kind, why, _ = app_runs.measure_pair(
            str(made), PONGO[0], "signdne_low.ply", asdict(settings)
        )
        assert kind == "error" and "signdne_low.ply" in why
    pairs = [PONGO]
    commands = app_runs.commands(settings, names, pairs)
    assert commands[-1].startswith("dnekit metrics") and "dnekit thickness" in commands[-2]
    assert run_commands(again, commands) == batch.csv_bytes(batch.spreadsheet_safe(rows))
    thickness_table = (again / app_runs.THICKNESS_TABLE).read_bytes()
    assert thickness_table == batch.csv_bytes(batch.spreadsheet_safe([row]))
    record = app_runs.run_record(settings, made, names, {}, pairs=pairs)
    assert record["pairs"] == [{"oes": PONGO[0], "edj": PONGO[1]}]
    assert record["commands"] == commands and record["command"] == commands[-1]
