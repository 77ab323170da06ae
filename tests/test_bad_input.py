"""Bad and unusual input: never lose a file, never hang, one line per user error (issue 10).

Each test asserts the exit status, the single message line, and which files exist after.
"""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import load_mesh
from dnekit.cli import main, per_vertex_names
from dnekit.errors import MeshError, MeshReadError

PLY_TRIANGLE = (
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
    "property double y\nproperty double z\nelement face 1\n"
    "property list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
)


def write_off(path, vertices, faces):
    path.write_text(
        f"OFF\n{len(vertices)} {len(faces)} 0\n"
        + "".join(" ".join(repr(float(c)) for c in v) + "\n" for v in vertices)
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in faces)
    )


def error_lines(capsys) -> list[str]:
    return [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def one_error(capsys, *fragments) -> str:
    lines = [line for line in error_lines(capsys) if not line.startswith("dnekit: warning: ")]
    assert len(lines) == 1, lines
    assert lines[0].startswith("dnekit: error: ") and "Traceback" not in lines[0]
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def tooth(tmp_path):
    path = tmp_path / "tooth.ply"
    path.write_bytes(data_mesh("signdne_low.ply").read_bytes())
    return path


@pytest.mark.parametrize(
    "command",
    [
        ["ariadne", "--distance", "euclidean"],
        ["dne"],
        ["rfi"],
        ["opcr"],
        ["metrics", "--metrics", "dne"],
    ],
)
def test_output_naming_an_input_is_refused_before_any_work(tooth, tmp_path, capsys, command):
    before = tooth.read_bytes()
    os.link(tooth, tmp_path / "hard.ply")
    os.symlink(tooth, tmp_path / "soft.ply")
    sub = tmp_path / "sub"
    sub.mkdir()
    for output in (tooth, tmp_path / "hard.ply", tmp_path / "soft.ply", sub / ".." / "tooth.ply"):
        assert main([command[0], str(tooth), *command[1:], "--output", str(output)]) == 1
        one_error(capsys, "would overwrite the input")
    assert tooth.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "hard.ply",
        "soft.ply",
        "sub",
        "tooth.ply",
    ]


def test_per_vertex_files_never_collide(tmp_path):
    mesh = data_mesh("signdne_low.ply").read_bytes()
    paths = []
    for folder, name in (("a", "tooth.ply"), ("b", "tooth.ply"), ("a", "tooth.off")):
        (tmp_path / folder).mkdir(exist_ok=True)
        target = tmp_path / folder / name
        if name.endswith(".ply"):
            target.write_bytes(mesh)
        else:
            m = load_mesh(data_mesh("signdne_low.ply"))
            write_off(target, m.vertices, m.faces)
        paths.append(str(target))
    out = tmp_path / "pv"
    assert (
        main(
            [
                "ariadne",
                *paths,
                "--distance",
                "euclidean",
                "--per-vertex",
                str(out),
                "--output",
                str(tmp_path / "a.csv"),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in out.iterdir()) == [
        "a__tooth.ply.ariadne.csv",
        "b__tooth.ply.ariadne.csv",
        "tooth.off.ariadne.csv",
    ]
    assert set(per_vertex_names(paths).values()) == {p.name for p in out.iterdir()}


def test_numbers_are_plain_decimals_and_bandwidth_columns_distinct(tooth, tmp_path):
    out = tmp_path / "m.csv"
    assert (
        main(
            [
                "metrics",
                str(tooth),
                "--metrics",
                "ariadne,rfi",
                "--projection",
                "raster",
                "--distance",
                "euclidean",
                "-e",
                "0.08",
                "0.080000001",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    text = out.read_text()
    assert "np." not in text and "float64" not in text
    header, row = text.strip().splitlines()
    names = header.split(",")
    assert "ariadne_0.08" in names and "ariadne_0.080000001" in names
    assert len(names) == len(set(names)) == len(row.split(","))
    cells = dict(zip(names, row.split(","), strict=True))
    assert cells.pop("orient") == "none" and cells.pop("rotation") == ""
    for name, value in cells.items():
        if name != "file":
            float(value)


def test_a_bandwidth_given_twice_is_an_error(tooth, capsys, tmp_path):
    assert main(["ariadne", str(tooth), "-e", "0.08", "0.08", "-o", str(tmp_path / "x.csv")]) == 1
    one_error(capsys, "--bandwidth 0.08 is given twice")
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--method", "laplacian", "--step", "nan"], "step must be a positive number"),
        (["--method", "laplacian", "--step", "5", "--iterations", "50"], "diverged"),
    ],
)
def test_smoothing_that_would_write_nan_or_huge_coordinates_fails(
    tooth, tmp_path, capsys, arguments, message
):
    out = tmp_path / "out.ply"
    assert main(["prep", "smooth", str(tooth), str(out), *arguments]) == 1
    one_error(capsys, message)
    assert not out.exists()


def test_cotangent_smoothing_of_a_mesh_with_flat_faces_is_a_clear_error(tmp_path, capsys):
    # A real scan with two faces of zero area: their cotangents are undefined, and the
    # sparse solver used to fail with "Factor is exactly singular" and a traceback.
    raw = data_mesh("Cercocebus_atys_89373.ply")
    out = tmp_path / "out.ply"
    assert main(["prep", "smooth", str(raw), str(out), "--method", "implicit_fairing"]) == 1
    one_error(
        capsys,
        "Cercocebus_atys_89373.ply: implicit fairing needs every face to have "
        "an area (its cotangent weights); 2 faces have none",
    )
    assert not out.exists()


def test_ply_body_longer_than_its_header_or_a_float_index_is_an_error(tmp_path):
    extra = tmp_path / "extra.ply"
    extra.write_text(PLY_TRIANGLE + "3 0 2 1\n")
    with pytest.raises(
        MeshReadError, match="extra.ply: the file holds 4 values more than its header declares"
    ):
        load_mesh(extra)
    fractional = tmp_path / "fraction.ply"
    fractional.write_text(PLY_TRIANGLE.replace("3 0 1 2\n", "3 0.5 1 2\n"))
    with pytest.raises(MeshReadError, match="vertex_indices holds 0.5, which is not an integer"):
        load_mesh(fractional)


def test_dne_of_an_unwelded_mesh_warns(tmp_path, capsys):
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    corners = mesh.vertices[mesh.faces].reshape(-1, 3)
    path = tmp_path / "soup.off"
    write_off(path, corners, np.arange(len(corners)).reshape(-1, 3))
    out = tmp_path / "d.csv"
    assert main(["dne", str(path), "--preset", "morphotester", "--output", str(out)]) == 0
    err = capsys.readouterr().err
    assert "dnekit: warning: " in err and "soup.off: every face lies on the boundary" in err
    assert "unwelded" in err
    # molaR's reader (Rvcg) merges vertices at one position: it sees the welded tooth.
    assert main(["dne", str(path), "--preset", "molar", "--output", str(out)]) == 0
    assert "unwelded" not in capsys.readouterr().err
    welded = tmp_path / "welded.csv"
    assert main(["dne", str(data_mesh("signdne_low.ply")), "--output", str(welded)]) == 0
    column = out.read_text().splitlines()[0].split(",").index("dne")
    assert (
        out.read_text().splitlines()[1].split(",")[column]
        == welded.read_text().splitlines()[1].split(",")[column]
    )


@pytest.mark.parametrize("step", ["nan", "inf"])
def test_opcr_with_a_non_finite_step_is_an_error_not_a_hang(tooth, capsys, step):
    assert main(["opcr", str(tooth), "--step-degrees", step]) == 1
    one_error(capsys, "rotation step must be a number of degrees in (0, 360]")


def test_opcr_of_a_mesh_without_usable_normals_is_an_error_not_a_hang(tmp_path, capsys):
    path = tmp_path / "tiny.off"
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    write_off(path, mesh.vertices * 1e-150, mesh.faces)
    assert main(["opcr", str(path)]) == 1
    # Refused when read, before any work (once it was an endless loop in OPCR).
    one_error(capsys, "tiny.off", "below 1e-75, where areas and curvatures underflow: rescale")
    from dnekit import Mesh
    from dnekit.metrics.opc import opcr

    with pytest.raises(MeshError, match="no face has a usable normal"):
        opcr(Mesh(mesh.vertices * 1e-170, mesh.faces))


def test_rfi_far_from_the_origin_and_huge(tmp_path):
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    from dnekit import Mesh
    from dnekit.metrics.rfi import rfi

    reference = rfi(mesh)
    for scale in (1e150, 1e-100):
        scaled = rfi(Mesh(mesh.vertices * scale, mesh.faces))
        assert scaled.rfi == pytest.approx(reference.rfi, rel=1e-9)


@pytest.mark.parametrize("output_kind", ["directory", "under_a_file", "unwritable"])
def test_unusable_outputs_are_one_line_and_nothing_is_written(tooth, tmp_path, capsys, output_kind):
    if output_kind == "directory":
        output = tmp_path / "folder"
        output.mkdir()
        fragment = "is a directory"
    elif output_kind == "under_a_file":
        output = tooth.parent / "tooth.ply" / "out.csv"
        fragment = "which is a file"
    elif os.geteuid() == 0:
        # Root writes through permission bits; sysfs refuses it new files all the same.
        output = Path("/sys/dnekit-test.csv")
        fragment = "/sys/dnekit-test.csv: Permission denied"
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        output = locked / "out.csv"
        fragment = "cannot be written"
    assert main(["dne", str(tooth), "--output", str(output)]) == 1
    one_error(capsys, fragment)


def test_per_vertex_naming_a_file_fails_before_any_output(tooth, tmp_path, capsys):
    (tmp_path / "taken").write_text("x")
    out = tmp_path / "out.csv"
    assert (
        main(["ariadne", str(tooth), "--output", str(out), "--per-vertex", str(tmp_path / "taken")])
        == 1
    )
    one_error(capsys, "--per-vertex must be a directory")
    assert not out.exists()


@pytest.mark.parametrize(
    "command", [["prep", "noise", "IN", "OUT", "--amplitude", "0.001"], ["synth", "sin", "OUT"]]
)
def test_a_negative_seed_is_a_usage_error(tooth, tmp_path, capsys, command):
    words = [
        str(tooth) if w == "IN" else str(tmp_path / "o.ply") if w == "OUT" else w for w in command
    ]
    with pytest.raises(SystemExit) as stop:
        main([*words, "--seed", "-3"])
    assert stop.value.code == 2
    assert "a seed is a whole number of at least 0" in capsys.readouterr().err


def test_tiny_bandwidth_is_a_clear_error(tooth, capsys):
    assert main(["ariadne", str(tooth), "-e", "1e-300"]) == 1
    one_error(capsys, "below any mesh's resolution")


def test_synthetic_sample_that_cannot_be_made_writes_nothing(tmp_path, capsys):
    out = tmp_path / "sample"
    assert (
        main(["synth", "molars", str(out), "--seed", "1", "--individuals", "1", "--faces", "2000"])
        == 1
    )
    one_error(capsys, "synthetic molar synthetic_", "cannot resolve")
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize(
    "variant",
    ["float_list_first", "utf8_comment", "latin1_comment", "bom", "spaces_after_end_header"],
)
def test_valid_ply_layouts_that_meshlab_writes_are_read(tmp_path, variant):
    text = PLY_TRIANGLE.encode()
    if variant == "float_list_first":
        text = text.replace(
            b"element face 1\n", b"element face 1\nproperty list uchar float texcoord\n"
        )
        text = text.replace(b"3 0 1 2\n", b"6 0.1 0.2 0.3 0.4 0.5 0.6 3 0 1 2\n")
    elif variant == "utf8_comment":
        text = text.replace(b"format ascii 1.0\n", "format ascii 1.0\ncomment Zähne µm\n".encode())
    elif variant == "latin1_comment":
        text = text.replace(
            b"format ascii 1.0\n", "format ascii 1.0\ncomment Zähne\n".encode("latin-1")
        )
    elif variant == "bom":
        text = b"\xef\xbb\xbf" + text
    else:
        text = text.replace(b"end_header\n", b"end_header   \n")
    path = tmp_path / f"{variant}.ply"
    path.write_bytes(text)
    mesh = load_mesh(path)
    assert mesh.faces.tolist() == [[0, 1, 2]]
    np.testing.assert_array_equal(mesh.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


def test_messages_name_the_file(tmp_path):
    two = tmp_path / "two.off"
    two.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")
    with pytest.raises(MeshReadError, match="two.off: a face has 2 corners"):
        load_mesh(two)
    zero = tmp_path / "zero.obj"
    zero.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    with pytest.raises(MeshReadError, match="zero.obj: line 4: index 0 .OBJ indices start at 1"):
        load_mesh(zero)
    beyond = tmp_path / "beyond.obj"
    beyond.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with pytest.raises(MeshReadError, match="beyond.obj: line 4: index 4 but only 3"):
        load_mesh(beyond)
    stl = tmp_path / "bad.stl"
    stl.write_bytes(b"solid binary header".ljust(80, b"\0") + np.uint32(2).tobytes() + b"\0" * 50)
    with pytest.raises(
        MeshReadError, match="bad.stl: binary STL of 134 bytes, but its header declares 2 triangles"
    ):
        load_mesh(stl)


def test_prep_refuses_an_output_that_is_not_ply(tooth, tmp_path, capsys):
    assert main(["prep", "decimate", str(tooth), str(tmp_path / "out.stl"), "--faces", "1000"]) == 1
    one_error(capsys, "prep writes binary PLY")
    assert not (tmp_path / "out.stl").exists()


def test_outputs_follow_the_umask(tooth, tmp_path):
    previous = os.umask(0o022)
    try:
        assert main(["dne", str(tooth), "--output", str(tmp_path / "d.csv")]) == 0
    finally:
        os.umask(previous)
    assert (tmp_path / "d.csv").stat().st_mode & 0o777 == 0o644


def test_preset_works_for_opcr_too(tooth, tmp_path):
    assert (
        main(["opcr", str(tooth), "--preset", "morphotester", "-o", str(tmp_path / "a.csv")]) == 0
    )
    assert (
        main(["opcr", str(tooth), "--opc-preset", "morphotester", "-o", str(tmp_path / "b.csv")])
        == 0
    )
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


@pytest.mark.parametrize(
    ("signal_number", "status", "line"),
    [
        (signal.SIGINT, 130, "dnekit: interrupted; nothing was written"),
        (signal.SIGTERM, 143, "dnekit: terminated; nothing was written"),
    ],
)
def test_a_stopped_threaded_run_exits_promptly_with_one_line(tmp_path, signal_number, status, line):
    import psutil

    from dnekit import load_mesh
    from dnekit.metrics.ariadne import ariadne

    # 30 bandwidths reaching most of the tooth: about 8 s of work on two threads.
    bandwidths = [f"{0.12 + 0.02 * k:.2f}" for k in range(30)]
    # Every kernel the run takes compiled (and cached) before, on a small tooth with the same
    # bandwidths (wide ones take the Dijkstra kernels, narrow ones the patches): a
    # compilation under way cannot be interrupted.
    ariadne(
        load_mesh(data_mesh("signdne_low.ply")),
        [float(b) for b in bandwidths],
        "geodesic",
        workers=2,
    )
    big = data_mesh("signdne_high.ply")
    out = tmp_path / "out.csv"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "dnekit.cli",
            "ariadne",
            str(big),
            "--jobs",
            "2",
            "-e",
            *bandwidths,
            "--distance",
            "geodesic",
            "--output",
            str(out),
        ],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_interruptible,
    )
    parent = psutil.Process(process.pid)
    # Past the imports and into the kernels.
    deadline = time.monotonic() + 60
    while sum(parent.cpu_times()[:2]) < 2.5 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert process.poll() is None, "the run ended before it could be stopped"
    process.send_signal(signal_number)
    stopped = time.monotonic()
    _, err = process.communicate(timeout=60)
    # The running batches finish; the others never start. A batch of these 30 wide
    # bandwidths takes a second or more while the suite's other worker keeps the second
    # core busy (3.1-3.5 s seen in fresh clones); the rest of the run is many times that.
    assert time.monotonic() - stopped < 5.0
    assert process.returncode == status
    assert [text for text in err.splitlines() if text.strip()] == [line]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def _interruptible():
    """In the child before it runs: the interrupt and termination signals as a terminal
    gives them (a process started with SIGINT ignored keeps ignoring it, by Unix
    convention, and the suite's worker processes may hand that down)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})


def test_a_stopped_pooled_run_of_the_numpy_engine_leaves_no_workers():
    import psutil

    code = (
        "import dnekit\n"
        f"m = dnekit.load_mesh({str(data_mesh('signdne_high.ply'))!r})\n"
        # Run again and again until interrupted, so that the signal lands in a pooled run.
        "while True:\n"
        "    dnekit.ariadne(m, 0.12, 'euclidean', workers=2, engine='numpy')\n"
    )
    process = subprocess.Popen(
        [sys.executable, "-c", code],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_interruptible,
    )
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + 60
    while len(parent.children(recursive=True)) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    children = parent.children(recursive=True)
    assert children, "the pooled run started no workers"
    process.send_signal(signal.SIGINT)
    try:
        _, err = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()  # the endless run was not stopped: never leave it behind
        process.communicate()
        raise
    assert process.returncode != 0 and "KeyboardInterrupt" in err
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive


PLY_TYPES = {
    "char": "i1",
    "uchar": "u1",
    "short": "i2",
    "ushort": "u2",
    "int": "i4",
    "uint": "u4",
    "float": "f4",
    "double": "f8",
}


def random_ply(rng, vertices, faces) -> bytes:
    """The same mesh in a random valid PLY layout: property order, extra properties,
    coordinate and list types, format and byte order, comments in any encoding."""
    file_format = rng.choice(["ascii", "binary_little_endian", "binary_big_endian"])
    coordinate = rng.choice(["float", "double"])
    vertex_props = [(axis, coordinate) for axis in "xyz"]
    vertex_props += [(f"extra{k}", rng.choice(list(PLY_TYPES))) for k in range(rng.integers(3))]
    vertex_props = [vertex_props[i] for i in rng.permutation(len(vertex_props))]
    count_type = rng.choice(["uchar", "ushort", "int", "uint"])
    index_type = rng.choice(["int", "uint"])
    face_props = [("vertex_indices", "list", count_type, index_type)]
    if rng.random() < 0.5:
        face_props.append(("texcoord", "list", "uchar", rng.choice(["float", "double"])))
    if rng.random() < 0.5:
        face_props.append(("flags", "scalar", rng.choice(["uchar", "int"]), None))
    face_props = [face_props[i] for i in rng.permutation(len(face_props))]
    comment = rng.choice(["plain", "Zähne µm"]).encode(rng.choice(["utf-8", "latin-1"]))
    header = [
        b"ply",
        f"format {file_format} 1.0".encode(),
        b"comment " + comment,
        f"element vertex {len(vertices)}".encode(),
    ]
    header += [f"property {kind} {name}".encode() for name, kind in vertex_props]
    header.append(f"element face {len(faces)}".encode())
    for name, shape, first, second in face_props:
        header.append(
            f"property list {first} {second} {name}".encode()
            if shape == "list"
            else f"property {first} {name}".encode()
        )
    header.append(b"end_header")
    values = {axis: vertices[:, k] for k, axis in enumerate("xyz")}
    order = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}[file_format]
    rows = []
    for i in range(len(vertices)):
        rows.append(
            [(values[name][i] if name in values else 7, kind) for name, kind in vertex_props]
        )
    face_rows = []
    for face in faces:
        row = []
        for name, shape, first, second in face_props:
            if name == "vertex_indices":
                row.append(([3, *face], (first, second)))
            elif shape == "list":
                row.append(([6, 0.25, 0.5, 0.75, 1.0, 0.125, 0.5], (first, second)))
            else:
                row.append(([1], (first, first)))
        face_rows.append(row)
    if order is None:

        def text(value, kind):
            return (
                repr(float(np.array(value, PLY_TYPES[kind])))
                if kind in ("float", "double")
                else str(int(value))
            )

        body = "".join(" ".join(text(v, k) for v, k in row) + "\n" for row in rows)
        for row in face_rows:
            words = []
            for items, (_, second) in row:
                words.append(str(items[0]))
                words += [text(v, second) for v in items[1:]]
            body += " ".join(words) + "\n"
        return b"\n".join(header) + b"\n" + body.encode()
    chunks = []
    for row in rows:
        chunks += [np.array(v, order + PLY_TYPES[k]).tobytes() for v, k in row]
    for row in face_rows:
        for items, (first, second) in row:
            chunks.append(np.array(items[0], order + PLY_TYPES[first]).tobytes())
            chunks.append(np.array(items[1:], order + PLY_TYPES[second]).tobytes())
    return b"\n".join(header) + b"\n" + b"".join(chunks)


def test_every_valid_ply_layout_reads_the_same_mesh(tmp_path):
    rng = np.random.default_rng(11)
    mesh = load_mesh(data_mesh("signdne_low.ply"))
    vertices = mesh.vertices[:60]
    faces = mesh.faces[(mesh.faces < 60).all(axis=1)]
    for trial in range(60):
        path = tmp_path / f"layout{trial}.ply"
        data = random_ply(rng, vertices, faces)
        path.write_bytes(data)
        read = load_mesh(path)
        coordinate = "float" if b"property float x" in data else "double"
        np.testing.assert_array_equal(
            read.vertices, vertices.astype(PLY_TYPES[coordinate]).astype(float)
        )
        np.testing.assert_array_equal(read.faces, faces)


@pytest.mark.parametrize(
    "command",
    [["rfi"], ["rfi", "--preset", "molar"], ["slope"], ["opc"], ["shape-indices"], ["relief-rate"]],
)
def test_metric_suite_bad_input_is_one_line_and_no_output(tmp_path, capsys, command):
    from dnekit.mesh.shapes import grid, icosphere

    out = tmp_path / "out.csv"
    # A closed surface to a footprint metric: refused (RFI), or the orientation by its
    # cervix refused; either way one line, no output.
    ball = tmp_path / "ball.off"
    write_off(ball, *icosphere(2))
    code = main([*command, str(ball), "--orient", "cervix", "--output", str(out)])
    assert code == 1 and not out.exists()
    one_error(capsys, "ball.off: ", "closed surface")
    if command[0] == "rfi":
        # A mesh seen edge-on has no footprint.
        vertices, faces = grid(4)
        wall = tmp_path / "wall.off"
        write_off(wall, vertices[:, [0, 2, 1]], faces)
        assert main([*command, str(wall), "--output", str(out)]) == 1 and not out.exists()
        one_error(capsys, "wall.off: the projection onto the XY plane has no area")


def test_an_upside_down_crown_is_one_warning_and_flagged(tmp_path, capsys):
    from dnekit.mesh.shapes import grid

    vertices, faces = grid(8)
    vertices[:, 2] = 0.4 * np.exp(-8 * ((vertices[:, 0] - 0.5) ** 2 + (vertices[:, 1] - 0.5) ** 2))
    down = tmp_path / "down.off"
    write_off(down, vertices * [1, -1, -1], faces)  # turned over: the crown faces -Z
    out = tmp_path / "slope.csv"
    assert main(["slope", str(down), "--output", str(out)]) == 0
    lines = error_lines(capsys)
    assert len(lines) == 1 and lines[0].startswith("dnekit: warning: ")
    assert "down.off: the crown faces -Z" in lines[0] and "--orient cervix" in lines[0]
    assert out.read_text().splitlines()[1].split(",")[3] == "1"  # inverted
    assert main(["slope", str(down), "--orient", "cervix", "--output", str(out)]) == 0
    assert out.read_text().splitlines()[1].split(",")[3] == "0"


def test_outputs_that_are_devices_fifos_or_links_are_written_to_not_replaced(
    tooth, tmp_path, capsys
):
    import stat
    import threading

    # A character device: written to, still a device (as root this was once a CSV).
    assert main(["dne", str(tooth), "--output", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    # A symbolic link: its target is replaced, the link kept.
    target = tmp_path / "target.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    assert main(["dne", str(tooth), "--output", str(link)]) == 0
    assert link.is_symlink() and target.read_text().startswith("file,preset,dne")
    # A FIFO: what a reader at the other end receives.
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_text()))
    reader.start()
    assert main(["dne", str(tooth), "--output", str(fifo)]) == 0
    reader.join(timeout=30)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and received[0].startswith("file,preset,dne")
    # "-" is standard output, not a file named "-".
    capsys.readouterr()
    assert main(["dne", str(tooth), "--output", "-"]) == 0
    assert capsys.readouterr().out.startswith("file,preset,dne")
    assert not Path("-").exists()
    # A legal name of 250 characters: the temporary name beside it stays legal too.
    long_name = tmp_path / ("t" * 246 + ".csv")
    assert main(["dne", str(tooth), "--output", str(long_name)]) == 0
    assert long_name.read_text().startswith("file,preset,dne")
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []


def test_a_socket_is_never_replaced(tooth, tmp_path, capsys):
    import socket
    import stat

    path = tmp_path / "s.csv"
    server = socket.socket(socket.AF_UNIX)
    try:
        server.bind(str(path))
        assert main(["dne", str(tooth), "--output", str(path)]) == 1
        one_error(capsys, "s.csv: is a socket, not a regular file")
        assert stat.S_ISSOCK(os.stat(path).st_mode)
    finally:
        server.close()


def test_every_planned_per_vertex_table_is_distinct_and_checked_before_work(tmp_path, capsys):
    source = data_mesh("signdne_low.ply").read_bytes()
    meshes = [
        tmp_path / "a" / "tooth.ply",
        tmp_path / "b" / "tooth.ply",
        tmp_path / "c" / "a__tooth.ply",
    ]
    for mesh in meshes:
        mesh.parent.mkdir(exist_ok=True)
        mesh.write_bytes(source)
    per_vertex = tmp_path / "pv"
    assert (
        main(
            [
                "ariadne",
                *map(str, meshes),
                "--distance",
                "euclidean",
                "--output",
                str(tmp_path / "all.csv"),
                "--per-vertex",
                str(per_vertex),
            ]
        )
        == 0
    )
    assert len(list(per_vertex.iterdir())) == 3
    # The main table named as one of the per-vertex tables: refused before any work.
    (per_vertex / "low.ply.ariadne.csv").unlink(missing_ok=True)
    low = tmp_path / "low.ply"
    low.write_bytes(source)
    clash = per_vertex / "low.ply.ariadne.csv"
    assert (
        main(
            [
                "ariadne",
                str(low),
                "--distance",
                "euclidean",
                "--output",
                str(clash),
                "--per-vertex",
                str(per_vertex),
            ]
        )
        == 1
    )
    one_error(capsys, "--output is also the per-vertex table of")
    assert not clash.exists()


def test_digit_separators_are_not_numbers_and_a_repeated_element_is_refused(
    tooth, tmp_path, capsys
):
    with pytest.raises(SystemExit):
        main(["ariadne", str(tooth), "--bandwidth", "1_0"])
    assert "--bandwidth/-e: not a number: '1_0'" in capsys.readouterr().err
    twice = tmp_path / "twice.ply"
    twice.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n3 0 1 2\n"
    )
    assert main(["dne", str(twice), "--output", str(tmp_path / "d.csv")]) == 1
    one_error(capsys, "twice.ply: PLY header declares the element 'vertex' twice")
    assert not (tmp_path / "d.csv").exists()


def test_a_failed_per_vertex_table_leaves_no_main_table(tmp_path, capsys):
    low = tmp_path / "low.ply"
    low.write_bytes(data_mesh("signdne_low.ply").read_bytes())
    per_vertex = tmp_path / "pv"
    (per_vertex / "low.ply.ariadne.csv").mkdir(parents=True)  # in the way of its table
    out = tmp_path / "out.csv"
    assert (
        main(
            [
                "ariadne",
                str(low),
                "--distance",
                "euclidean",
                "--output",
                str(out),
                "--per-vertex",
                str(per_vertex),
            ]
        )
        == 1
    )
    one_error(capsys, "low.ply.ariadne.csv: is a directory")
    assert not out.exists()
    assert [p.name for p in tmp_path.rglob("*.tmp")] == []


def test_a_file_name_that_is_not_utf8_is_kept_as_its_bytes(tmp_path):
    name = os.fsdecode(b"bad\xff.ply")
    mesh = tmp_path / name
    mesh.write_bytes(data_mesh("signdne_low.ply").read_bytes())
    out = tmp_path / "out.csv"
    assert main(["dne", str(mesh), "--output", str(out)]) == 0
    assert b"bad\xff.ply," in out.read_bytes()


def _sparse(path, head: bytes, size: int):
    """A file of `size` bytes that starts with `head` and takes no disk (a hole)."""
    with open(path, "wb") as stream:
        stream.write(head)
        stream.truncate(size)
    return path


@pytest.mark.parametrize(
    "name, head, problem",
    [
        (
            "zeros.ply",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            b"property float y\nproperty float z\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n",
            "more than the 3 vertex, 1 face its header declares can take",
        ),
        (
            "zeros_ascii.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            "more than the 3 vertex, 1 face its header declares can take",
        ),
        ("no_end.ply", b"ply\nformat ascii 1.0\ncomment " + b"x" * 100, "no end_header line"),
        (
            "zeros.off",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            "more than its 3 vertices and 1 faces can take",
        ),
        ("zeros.stl", b"\0" * 80 + (1).to_bytes(4, "little"), "declares 1 triangles"),
    ],
)
def test_a_body_far_longer_than_its_header_is_refused_before_it_is_read(
    tmp_path, name, head, problem
):
    """2 GB behind a 3-vertex header (a hole in the file, so it costs no disk): refused from
    the header and the file's size in well under a second, never read into memory."""
    import resource

    path = _sparse(tmp_path / name, head, 2 * 2**30)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    with pytest.raises(MeshReadError, match=re.escape(problem)) as error:
        load_mesh(path)
    assert time.perf_counter() - start < 1.0
    assert str(path) in str(error.value)
    grown_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kb < 100_000  # far from the 2 GB a read would take


def test_directories_fifos_and_devices_are_refused_by_what_they_are(tmp_path):
    (tmp_path / "folder.ply").mkdir()
    os.mkfifo(tmp_path / "pipe.ply")  # opening it would block: it is never opened
    (tmp_path / "zero.stl").symlink_to("/dev/zero")
    for name, kind in (
        ("folder.ply", "directory"),
        ("pipe.ply", "FIFO"),
        ("zero.stl", "character device"),
    ):
        with pytest.raises(MeshReadError, match=f"{name}: is a {kind}, not a mesh file"):
            load_mesh(tmp_path / name)
    with pytest.raises(MeshReadError, match="gone.ply: no such file"):
        load_mesh(tmp_path / "gone.ply")


SCALE_METRICS = "ariadne,dne,rfi,opcr,slope,arc"


def test_every_metric_is_scale_consistent_or_a_clear_refusal(tmp_path):
    """The tooth at random scales from 1e-300 to 1e300: each command either gives the
    values it gives at scale 1 (every metric here is scale-invariant) or refuses with one
    line that names the file and says to rescale; never a traceback, a hang or a silent
    wrong value."""
    from dnekit import Mesh
    from dnekit.mesh.formats import save_ply

    tooth = load_mesh(data_mesh("signdne_low.ply"))
    rng = np.random.default_rng(7)
    # ... and coordinates of 1.5e308 (which once hung np.linalg.svd beyond Ctrl-C).
    near_the_top = np.log10(1.5e308 / np.abs(tooth.vertices).max())
    exponents = [0, -20, 20, *np.sort(rng.uniform(-300, 300, 7)), -300, 300, near_the_top]

    def measured(scale):
        path = tmp_path / f"tooth_{scale:.3e}.ply"
        save_ply(path, Mesh(tooth.vertices * scale, tooth.faces))
        out = tmp_path / "out.csv"
        out.unlink(missing_ok=True)
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "dnekit.cli",
                "metrics",
                str(path),
                "--metrics",
                SCALE_METRICS,
                "--output",
                str(out),
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
        return path, done, out

    _, done, out = measured(1.0)
    assert done.returncode == 0, done.stderr
    header, reference = out.read_text().splitlines()
    names = header.split(",")
    columns = [
        k
        for k, name in enumerate(names)
        if name in ("ariadne_0.08", "dne", "rfi", "opcr", "slope", "arc")
    ]
    expected = np.array(reference.split(","))[columns].astype(float)
    refused = consistent = 0
    for exponent in exponents[1:]:
        path, done, out = measured(10.0**exponent)
        if done.returncode == 0:
            values = np.array(out.read_text().splitlines()[1].split(","))[columns].astype(float)
            np.testing.assert_allclose(values, expected, rtol=1e-6, err_msg=f"scale 1e{exponent:g}")
            consistent += 1
        else:
            refused += 1
            lines = [line for line in done.stderr.splitlines() if line.startswith("dnekit: error")]
            assert len(lines) == 1 and path.name in lines[0] and "rescale" in lines[0], done.stderr
            assert "Traceback" not in done.stderr and not out.exists()
    assert refused >= 3 and consistent >= 2  # 1e-300, 1e300, 1.5e308; 1e-20, 1e20


def test_flipped_faces_are_refused_by_count_and_prep_repair_repairs_them(tmp_path, capsys):
    """10 % of a real tooth's faces flipped once moved DNE by +76 % with no warning, and a
    grid with every other face flipped crashed rfi and opcr: now every command refuses the
    mesh in one line that counts the conflicts and names the repair, which restores the
    tooth's own values (as `prep orient` does)."""
    from dnekit import Mesh
    from dnekit.mesh.formats import save_ply
    from dnekit.metrics.dne import dne

    tooth = load_mesh(data_mesh("signdne_low.ply"))
    faces = tooth.faces.copy()
    flipped = np.random.default_rng(3).choice(len(faces), len(faces) // 10, replace=False)
    faces[flipped] = faces[flipped][:, ::-1]
    save_ply(tmp_path / "flipped.ply", Mesh(tooth.vertices, faces))
    for command in ("dne", "rfi", "opcr", "ariadne", "metrics"):
        assert main([command, str(tmp_path / "flipped.ply")]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "flipped.ply: inconsistent winding" in err[0], err
        assert f"({len(flipped)} faces are flipped" in err[0] and "dnekit prep repair" in err[0]
    for operation, said in (("repair", "flipped faces turned back"), ("orient", "faces turned")):
        out = tmp_path / f"{operation}.ply"
        assert main(["prep", operation, str(tmp_path / "flipped.ply"), str(out)]) == 0
        assert f"{len(flipped)} {said}" in capsys.readouterr().err
        assert dne(load_mesh(out)).dne == pytest.approx(dne(tooth).dne, rel=1e-12)
    # A grid with every other face flipped: refused, never an IndexError.
    from dnekit.mesh.shapes import grid

    vertices, grid_faces = grid(6)
    grid_faces[::2] = grid_faces[::2, ::-1]
    save_ply(tmp_path / "checker.ply", Mesh(vertices, grid_faces))
    for command in ("rfi", "opcr"):
        assert main([command, str(tmp_path / "checker.ply")]) == 1
        assert "inconsistent winding" in capsys.readouterr().err


def test_synth_molars_refuses_a_file_target_before_any_work(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("not a folder")
    start = time.perf_counter()
    assert main(["synth", "molars", str(target), "--seed", "1", "--individuals", "1"]) == 1
    assert time.perf_counter() - start < 2  # not after making 7 molars of 60,000 faces
    one_error(capsys, "taken", "is a file, not a folder to write the sample in")
    assert target.read_text() == "not a folder"


def test_synth_molars_on_a_full_disk_leaves_nothing(tmp_path, capsys):
    """A real full disk: a 1 MB tmpfs mounted by the test (root), unmounted after."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)],
        capture_output=True,
        text=True,
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {mounted.stderr.strip()}")
    try:
        out = disk / "sample"
        assert (
            main(
                [
                    "synth",
                    "molars",
                    str(out),
                    "--seed",
                    "1",
                    "--individuals",
                    "1",
                    "--faces",
                    "20000",
                ]
            )
            == 1
        )
        one_error(capsys, "sample", "No space left on device")
        assert list(disk.iterdir()) == []  # no molar, no sheet, no folder
    finally:
        subprocess.run(["umount", str(disk)], check=True)
