import csv
import subprocess
import sys

import numpy as np
import pytest

from conftest import data_mesh
from dnekit.cli import main

OFF_TRIANGLE = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"


def read_rows(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def test_ariadne_command_writes_one_row_per_mesh_and_bandwidth(tmp_path):
    mesh = data_mesh("callicebus_ariadne.ply")
    out = tmp_path / "out.csv"
    code = main(
        [
            "ariadne",
            str(mesh),
            "--bandwidth",
            "0.06",
            "0.08",
            "--distance",
            "euclidean",
            "--output",
            str(out),
            "--per-vertex",
            str(tmp_path / "pv"),
        ]
    )
    assert code == 0
    rows = read_rows(out)
    assert [r["bandwidth"] for r in rows] == ["0.06", "0.08"]
    for column in (
        "file",
        "n_vertices",
        "n_faces",
        "distance",
        "bandwidth",
        "ariadne",
        "ariadne_convex",
        "ariadne_concave",
    ):
        assert column in rows[0]
    assert float(rows[1]["ariadne"]) == pytest.approx(0.1054873495696, rel=1e-9)
    assert float(rows[1]["ariadne_convex"]) + float(rows[1]["ariadne_concave"]) == pytest.approx(
        float(rows[1]["ariadne"]), rel=1e-12
    )
    vertex_rows = read_rows(tmp_path / "pv" / "callicebus_ariadne.ply.ariadne.csv")
    assert len(vertex_rows) == int(rows[0]["n_vertices"]) == 5061
    energy = sum(float(r["local_energy_0.08"]) for r in vertex_rows)
    assert energy == pytest.approx(float(rows[1]["ariadne"]), rel=1e-12)


def test_bad_file_stops_with_one_line_and_no_output(tmp_path, capsys):
    good = data_mesh("signdne_low.ply")
    bad = tmp_path / "broken.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    out = tmp_path / "out.csv"
    code = main(["ariadne", str(good), str(bad), "--output", str(out)])
    assert code == 1
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert message.startswith("dnekit: error: ") and "broken.ply" in message
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [bad]


def test_keep_going_keeps_the_good_files(tmp_path, capsys):
    good = data_mesh("signdne_low.ply")
    point_cloud = tmp_path / "cloud.off"
    point_cloud.write_text("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
    out = tmp_path / "out.csv"
    code = main(
        [
            "ariadne",
            str(point_cloud),
            str(good),
            "--keep-going",
            "--output",
            str(out),
            "--distance",
            "euclidean",
        ]
    )
    assert code == 1
    assert "cloud.off: no faces" in capsys.readouterr().err
    assert [r["file"] for r in read_rows(out)] == [str(good)]


@pytest.mark.parametrize("argument", [["--bandwidth", "0"], ["--bandwidth", "-1"]])
def test_bad_bandwidth_exits_nonzero(tmp_path, argument, capsys):
    mesh = tmp_path / "t.off"
    mesh.write_text(OFF_TRIANGLE)
    assert main(["ariadne", str(mesh), *argument]) == 1
    assert "bandwidth must be a positive number" in capsys.readouterr().err


def test_console_script_runs_and_prints_csv(tmp_path):
    mesh = data_mesh("signdne_low.ply")
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "ariadne", str(mesh), "--distance", "euclidean"],
        capture_output=True,
        text=True,
        check=True,
    )
    header, row = done.stdout.strip().splitlines()
    assert header.startswith("file,n_vertices,n_faces,distance,bandwidth,ariadne,")
    assert row.startswith(str(mesh))


def test_command_exits_with_its_status_and_all_its_output(tmp_path):
    # The command leaves by os._exit after flushing (dnekit.cli.run): every row, message and
    # status must still come out, through a pipe as into a file.
    import dnekit
    from dnekit.mesh.shapes import grid

    vertices, faces = grid(40)
    vertices[:, 2] = 0.1 * np.sin(5 * vertices[:, 0])
    good = tmp_path / "good.ply"
    dnekit.save_ply(good, dnekit.Mesh(vertices, faces))
    cloud = tmp_path / "cloud.off"
    cloud.write_text("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
    command = [
        sys.executable,
        "-m",
        "dnekit.cli",
        "ariadne",
        str(good),
        str(cloud),
        "--keep-going",
        "--distance",
        "euclidean",
        "-e",
        "0.04",
        "0.08",
        "0.12",
    ]
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 1
    assert "cloud.off: no faces" in done.stderr
    rows = list(csv.DictReader(done.stdout.splitlines()))
    assert [r["bandwidth"] for r in rows] == ["0.04", "0.08", "0.12"]
    assert all(float(r["ariadne"]) > 0 for r in rows)

    out = tmp_path / "out.csv"
    done = subprocess.run(
        [
            *command[:5],
            "--distance",
            "euclidean",
            "-e",
            "0.04",
            "0.08",
            "0.12",
            "--output",
            str(out),
            "--per-vertex",
            str(tmp_path / "pv"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    table = read_rows(out)
    assert [r["file"] for r in table] == [str(good)] * 3
    assert len(read_rows(tmp_path / "pv" / "good.ply.ariadne.csv")) == int(table[0]["n_vertices"])


def test_dne_rfi_and_metrics_commands(tmp_path):
    tooth = str(data_mesh("molar_Tooth.ply"))
    out = tmp_path / "dne.csv"
    assert main(["dne", tooth, "--preset", "molar", "--output", str(out)]) == 0
    (row,) = read_rows(out)
    for column in (
        "file",
        "dne",
        "dne_convex",
        "dne_concave",
        "n_faces",
        "n_boundary_faces",
        "n_outlier_faces",
    ):
        assert column in row
    assert round(float(row["dne"]), 4) == 183.9593
    assert main(["dne", tooth, "--boundary", "none", "--outliers", "0", "--output", str(out)]) == 0
    assert float(read_rows(out)[0]["dne"]) > 183.9593

    assert main(["rfi", tooth, "--output", str(out)]) == 0
    (row,) = read_rows(out)
    assert list(row) == [
        "file",
        "preset",
        "rfi",
        "rfi_ratio",
        "area_3d",
        "area_2d",
        "rfi_ungar",
        "gamma",
        "orient",
        "rotation",
    ]
    assert round(float(row["area_3d"]), 5) == 69.54166

    assert main(["opcr", tooth, "--output", str(out)]) == 0
    (row,) = read_rows(out)
    assert (row["opcr"], row["opc_runs"].split()[0]) == ("68.75", "68")

    assert (
        main(
            [
                "metrics",
                tooth,
                "--metrics",
                "ariadne,dne,rfi,opcr",
                "-e",
                "0.08",
                "--distance",
                "euclidean",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    (row,) = read_rows(out)
    assert {"ariadne_0.08", "dne", "rfi", "opcr"} <= set(row)
    assert row["opcr"] == "68.75"


def test_unknown_preset_or_metric_is_rejected(tmp_path, capsys):
    mesh = tmp_path / "t.off"
    mesh.write_text(OFF_TRIANGLE)
    with pytest.raises(SystemExit):
        main(["dne", str(mesh), "--preset", "bunn"])
    assert "invalid choice: 'bunn'" in capsys.readouterr().err
    assert main(["metrics", str(mesh), "--metrics", "dne,curvature"]) == 1
    assert "unknown metrics curvature" in capsys.readouterr().err


def test_metric_suite_commands_reproduce_molars_vignette(tmp_path):
    # molaR 6.0's built vignette on Tooth: Slope 75.48422; ARC 1.593289 (2.841305,
    # -2.699952); RFI(alpha = 0.08) 0.5909791; OPC 68 (10 9 7 7 9 6 11 9), 42 with
    # minimum_faces = 20, 19 with minimum_area = 0.01.
    tooth = str(data_mesh("molar_Tooth.ply"))
    out = tmp_path / "out.csv"

    def row(*arguments):
        assert main([*arguments, tooth, "--output", str(out)]) == 0
        (only,) = read_rows(out)
        return only

    slope = row("slope")
    assert list(slope) == ["file", "preset", "slope", "inverted", "orient", "rotation"]
    assert (round(float(slope["slope"]), 5), slope["inverted"]) == (75.48422, "0")
    arc = row("arc")
    assert [round(float(arc[c]), 6) for c in ("arc", "arc_positive", "arc_negative")] == [
        1.593289,
        2.841305,
        -2.699952,
    ]
    assert row("arc", "--preset", "doolkit")["preset"] == "doolkit"
    rfi = row("rfi", "--preset", "molar", "--alpha", "0.08")
    assert round(float(rfi["rfi"]), 7) == 0.5909791 and rfi["alpha_adjustment_needed"] == "0"
    assert rfi["rfi_ungar"] == rfi["rfi_ratio"]
    opc = row("opc")
    assert (opc["opc"], opc["opc_bins"]) == ("68", "10 9 7 7 9 6 11 9")
    assert row("opc", "--min-faces", "20")["opc"] == "42"
    assert row("opc", "--min-area", "0.01")["opc"] == "19"
    for command, column in (
        ("angularity", "angularity"),
        ("inclination", "inclination"),
        ("relief-rate", "relief_rate"),
        ("shape-indices", "form_factor"),
    ):
        assert float(row(command)[column]) > 0, command
    elevation = row("elevation", "--profile")
    assert {"elevation", "hypsometric_auc", "hypsometric_slope", "hypsometry_50"} <= set(elevation)


def test_metrics_all_gives_every_registered_metric_in_one_row(tmp_path):
    from dnekit.metrics.registry import METRICS

    tooth = str(data_mesh("molar_Tooth.ply"))
    out = tmp_path / "all.csv"
    assert (
        main(
            [
                "metrics",
                tooth,
                "--metrics",
                "all",
                "-e",
                "0.08",
                "--distance",
                "euclidean",
                "--orient",
                "cervix",
                "--arc-preset",
                "doolkit",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    (row,) = read_rows(out)
    for column in (
        "ariadne_0.08",
        "dne",
        "rfi",
        "opcr",
        "opc",
        "slope",
        "arc",
        "angularity",
        "inclination",
        "elevation",
        "relief_rate",
        "form_factor",
        "gamma",
    ):
        assert column in row, column
    assert row["orient"] == "cervix"
    # ARC does not depend on the orientation; molaR's preset was replaced by doolkit's.
    alone = tmp_path / "arc.csv"
    assert main(["arc", tooth, "--preset", "doolkit", "--output", str(alone)]) == 0
    assert read_rows(alone)[0]["arc"] == row["arc"]
    assert len(METRICS) >= 13


def test_molars_presets_read_the_file_as_rvcg_does(tmp_path):
    # Rvcg merges vertices at one position and drops the faces that then repeat a vertex,
    # and duplicate faces (Cercocebus_atys_89373.ply: 9,900 -> 9,898 faces, as molaR reads it);
    # MorphoTester keeps every face.
    molar = str(data_mesh("Cercocebus_atys_89373.ply"))
    out = tmp_path / "dne.csv"
    faces = {}
    for preset in ("molar", "morphotester"):
        assert main(["dne", molar, "--preset", preset, "--output", str(out)]) == 0
        faces[preset] = int(read_rows(out)[0]["n_faces"])
    assert faces == {"molar": 9898, "morphotester": 9900}
