"""The app answers its own user only (issue 44): the guard in front of Shiny, the uploads'
names and limits, the exports a spreadsheet cannot run, and the real app spoken to by a raw
client of Shiny's protocol (a foreign Origin, a foreign Host, no secret, a forged datapath,
forged selects, names too long or with a NUL byte, a lying size, the same name twice).
"""

from __future__ import annotations

import asyncio
import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import data_mesh
from dnekit.app import runs as app_runs
from dnekit.app.guard import Guard, checked_token, cookie_name
from dnekit.app.uploads import Refused, SessionUploads, clean_name, stored_name
from dnekit.cli import main
from dnekit.commands import batch
from dnekit.errors import ParameterError
from shiny_client import page_inputs, wavy_surface

TOKEN = "t" * 20 + "-secret_0123456789"


def run_async(coroutine):
    """Run a coroutine to its end in a thread of its own (a browser test of the same process
    may hold this thread's event loop)."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(1) as thread:
        return thread.submit(asyncio.run, coroutine).result()


PORT = 8123


def call(guard, scope_type="http", path="/", headers=(), query=b"", method="GET", body=b""):
    """One request through the guard: (status, headers, body, reached the app)."""
    reached = []

    async def app(scope, receive, send):
        reached.append(scope["path"])
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"app"})

    guard.app = app
    sent = []

    async def receive():
        return {"type": "http.request", "body": body, "more_body": False}

    async def send(message):
        sent.append(message)

    scope = {
        "type": scope_type,
        "path": path,
        "query_string": query,
        "method": method,
        "headers": [(k.encode(), v.encode()) for k, v in headers],
    }
    run_async(guard(scope, receive, send))
    if sent and sent[0]["type"] == "websocket.close":
        return 403, {}, b"", bool(reached)
    start = sent[0]
    answer = {k.decode(): v.decode() for k, v in start["headers"]}
    return start["status"], answer, b"".join(m.get("body", b"") for m in sent[1:]), bool(reached)


GOOD = [("host", f"127.0.0.1:{PORT}"), ("authorization", f"token {TOKEN}")]


@pytest.mark.parametrize(
    "headers, reason",
    [
        ([("host", f"127.0.0.1:{PORT}")], "secret"),  # no secret
        (
            [("host", f"127.0.0.1:{PORT}"), ("authorization", "token wrong-one-0123456789")],
            "secret",
        ),
        ([("host", f"evil.example:{PORT}"), ("authorization", f"token {TOKEN}")], "Host"),
        ([("host", "127.0.0.1:9999"), ("authorization", f"token {TOKEN}")], "Host"),  # another port
        ([("authorization", f"token {TOKEN}")], "Host"),  # no Host
        ([*GOOD, ("origin", "http://evil.example")], "Origin"),
        ([*GOOD, ("origin", f"http://127.0.0.1:{PORT + 1}")], "Origin"),
        ([*GOOD, ("origin", "null")], "Origin"),
        ([*GOOD, ("host", f"127.0.0.1:{PORT}")], "Host"),  # two Host headers
        ([("host", f"127.0.0.1:{PORT}"), ("cookie", f"{cookie_name(PORT + 1)}={TOKEN}")], "secret"),
    ],
)
def test_the_guard_refuses_every_request_that_is_not_the_users_own(headers, reason):
    guard = Guard(None, PORT, TOKEN)
    for kind in ("http", "websocket"):
        status, _, body, reached = call(guard, kind, headers=headers)
        assert status == 403 and not reached, (kind, headers)
        if kind == "http":
            assert reason in body.decode()


def test_the_secret_of_the_address_becomes_a_cookie_of_the_port_and_leaves_the_address():
    guard = Guard(None, PORT, TOKEN)
    host = [("host", f"localhost:{PORT}")]
    status, answer, _, reached = call(guard, headers=host, query=f"token={TOKEN}&x=1".encode())
    assert status == 302 and not reached and answer["location"] == "/?x=1"
    cookie = answer["set-cookie"]
    assert cookie.startswith(f"{cookie_name(PORT)}={TOKEN};")
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie and "Path=/" in cookie
    # The cookie, the header and the address each carry the secret; the page's own origin.
    same = ("origin", f"http://localhost:{PORT}")
    for carried in (
        [("cookie", f"other=1; {cookie_name(PORT)}={TOKEN}")],
        [("authorization", f"token {TOKEN}"), same],
    ):
        assert call(guard, "websocket", headers=host + carried)[3]
        assert call(guard, headers=host + carried)[0] == 200
    assert call(guard, "http", headers=host, query=f"token={TOKEN}".encode(), method="POST")[3]
    # The icon, so that a browser's page load logs no 404.
    status, answer, body, reached = call(guard, path="/favicon.ico", headers=GOOD)
    assert status == 200 and answer["content-type"] == "image/svg+xml" and body.startswith(b"<svg")


def test_a_fixed_token_is_checked():
    assert checked_token(TOKEN, "--token") == TOKEN
    for bad in (
        "short",
        "a" * 129,
        "has space in it 0123",
        "quote'd-0123456789abc",
        12345678901234567,
    ):
        with pytest.raises(ParameterError, match="16 to 128"):
            checked_token(bad, "--token")


# --- Names and limits of uploads ---------------------------------------------------------------


@pytest.mark.parametrize(
    "given, kept",
    [
        ("tooth.ply", "tooth.ply"),
        ("../../etc/tooth.ply", "tooth.ply"),
        ("C:\\scans\\tooth.ply", "tooth.ply"),
        ("dent d'Aegyptopithecus ½ 象牙質.ply", "dent d'Aegyptopithecus ½ 象牙質.ply"),
        ("=HYPERLINK(x).ply", "=HYPERLINK(x).ply"),
        ("é" * 125 + ".ply", "é" * 125 + ".ply"),  # 254 bytes
    ],
)
def test_a_given_name_keeps_its_last_part(given, kept):
    assert clean_name(given) == kept


@pytest.mark.parametrize(
    "given, reason",
    [
        ("a\x00b.ply", "control character"),
        ("tab\there.ply", "control character"),
        ("", "not a file name"),
        ("..", "not a file name"),
        ("dir/", "not a file name"),
        ("é" * 127 + ".ply", "longer than 255 bytes"),
        (None, "without a name"),
        ("\udcff.ply", "not Unicode"),
    ],
)
def test_a_name_no_file_system_takes_is_refused(given, reason):
    with pytest.raises(Refused, match=reason):
        clean_name(given)


def test_a_second_file_of_one_name_gets_a_visible_suffix_within_255_bytes():
    assert stored_name("tooth.ply", set()) == "tooth.ply"
    assert stored_name("tooth.ply", {"tooth.ply"}) == "tooth (2).ply"
    assert stored_name("tooth.ply", {"tooth.ply", "tooth (2).ply"}) == "tooth (3).ply"
    assert stored_name("README", {"README"}) == "README (2)"
    long = "é" * 125 + ".ply"
    second = stored_name(long, {long})
    assert second.endswith(" (2).ply") and len(second.encode()) <= 255 and second != long


def upload_through(manager, sizes_and_bodies, limit_mb=1.0):
    job = manager.create_upload_operation(
        [
            {"name": f"m{k}.ply", "size": size, "type": ""}
            for k, (size, _) in enumerate(sizes_and_bodies)
        ]
    )
    answers = []
    for _, body in sizes_and_bodies:
        chunks = [body[i : i + 65536] for i in range(0, len(body), 65536)] or [b""]

        async def receive(chunks=chunks):
            chunk = chunks.pop(0)
            return {"type": "http.request", "body": chunk, "more_body": bool(chunks)}

        answers.append(run_async(manager.receive(job, receive)))
    return job, answers


def test_an_upload_is_stopped_at_the_limit_whatever_it_declared(tmp_path):
    manager = SessionUploads(tmp_path, lambda: 1e6, 5e6)
    # Declared as 10 bytes, 3 MB sent: stopped at 1 MB, nothing kept.
    job, answers = upload_through(manager, [(10, b"x" * 3_000_000)])
    assert answers[0][0] == 413 and "stopped at 1 MB" in answers[0][1]
    assert sum(f.stat().st_size for f in tmp_path.rglob("*") if f.is_file()) == 0
    assert manager.get_upload_operation(job) is None and "m0.ply" in manager.notices[0]
    # Declared too large (the browser's honest size): read and dropped, its neighbour kept.
    job, answers = upload_through(manager, [(2_000_000, b"y" * 2_000_000), (5, b"small")])
    assert [a[0] for a in answers] == [200, 200]
    infos = manager.get_upload_operation(job).finish()
    with pytest.raises(Refused, match="m0.ply: larger than 1 MB"):
        manager.take(infos[0])
    kept = manager.take(infos[1])
    assert kept.path.read_bytes() == b"small" and kept.name == "m1.ply"
    # The session's cap counts what its folder holds.
    (tmp_path / "big").write_bytes(b"z" * 4_500_000)
    job, answers = upload_through(manager, [(800_000, b"w" * 800_000)])
    with pytest.raises(Refused, match="the session holds 5 MB at most"):
        manager.take(manager.get_upload_operation(job).finish()[0])


def test_only_a_file_the_session_received_is_taken(tmp_path):
    manager = SessionUploads(tmp_path / "s", lambda: 1e6, 5e6)
    (tmp_path / "s").mkdir()
    secret = tmp_path / "secret.ply"
    secret.write_bytes(b"private")
    for forged in (
        {"name": "x.ply", "datapath": str(secret)},
        {"name": "x.ply", "datapath": "/etc/passwd"},
        {"name": "x.ply", "datapath": str(tmp_path / "s" / "incoming")},
        {"name": "x.ply"},
        "not even a dict",
    ):
        with pytest.raises(Refused, match="not a file"):
            manager.take(forged)
    job, _ = upload_through(manager, [(3, b"abc")])
    info = manager.get_upload_operation(job).finish()[0]
    assert manager.take(dict(info)).path.read_bytes() == b"abc"
    with pytest.raises(Refused, match="not a file this app received"):
        manager.take(info)  # taken once only


# --- Exports ----------------------------------------------------------------------------------

ROWS = [
    {"file": '=HYPERLINK("http://x","y").ply', "dne": 123.456789012345, "n": 7, "note": "-1+2"},
    {"file": "+a.ply", "dne": -0.5, "n": -3, "note": "@SUM(A1)"},
    {"file": "\tb.ply", "dne": float("nan"), "n": 0, "note": "-0.25"},
    {"file": "plain.ply", "dne": 1e-300, "n": 1, "note": "\rc"},
]


def test_the_exports_hold_no_text_a_spreadsheet_would_run():
    from openpyxl import load_workbook

    from dnekit.app.tables import xlsx_bytes

    safe = batch.spreadsheet_safe(ROWS)
    assert [r["file"] for r in safe] == ["'" + ROWS[0]["file"], "'+a.ply", "'\tb.ply", "plain.ply"]
    assert [r["note"] for r in safe] == ["'-1+2", "'@SUM(A1)", "-0.25", "'\rc"]  # a number stays
    assert [r["dne"] for r in safe] == [r["dne"] for r in ROWS[:1]] + [-0.5, safe[2]["dne"], 1e-300]
    book = load_workbook(io.BytesIO(xlsx_bytes(ROWS)))
    sheet = book.active
    cells = [[c for c in row] for row in sheet.iter_rows()]
    assert [c.value for c in cells[0]] == ["file", "dne", "n", "note"]
    assert all(c.data_type != "f" for row in cells for c in row)
    assert [c.value for c in cells[1]] == ["'" + ROWS[0]["file"], 123.456789012345, 7, "'-1+2"]
    assert cells[1][1].data_type == "n" and cells[2][2].value == -3 and cells[2][2].data_type == "n"
    assert cells[3][1].value is None  # NaN: an empty cell
    assert cells[4][1].value == 1e-300


def test_metrics_writes_the_same_safe_text_on_request(tmp_path):
    mesh = tmp_path / "=cmd().ply"
    shutil.copy(data_mesh("signdne_low.ply"), mesh)
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "dne", "--spreadsheet-safe", "--", mesh.name],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[1].startswith("'=cmd().ply,")


def test_the_settings_file_keeps_a_fixed_token_out_of_the_record(tmp_path):
    path = tmp_path / "settings.json"
    path.write_text(json.dumps({"token": TOKEN, "bandwidths": [0.05]}))
    assert app_runs.load_token(path) == TOKEN
    settings = app_runs.load_settings(path)
    assert settings.bandwidths == (0.05,)
    app_runs.save_settings(settings, path)  # the token is kept, the file private
    assert json.loads(path.read_text())["token"] == TOKEN and path.stat().st_mode & 0o077 == 0
    record = app_runs.run_record(settings, tmp_path, [], {}, digests={})
    assert TOKEN not in json.dumps(record)
    path.write_text(json.dumps({"token": "short"}))
    with pytest.raises(ParameterError, match="settings.json: token"):
        app_runs.load_token(path)


# --- The real app, spoken to by a raw client ---------------------------------------------------


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    from app_process import App

    app = App(tmp_path_factory.mktemp("app") / "settings.json", "--max-file-mb", "1")
    yield app
    log = app.stop()
    assert "Traceback" not in log, log[-3000:]


def folder_tree(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): p.stat().st_size for p in folder.rglob("*") if p.is_file()}


@pytest.mark.slow
def test_the_app_refuses_other_hosts_origins_and_requests_without_its_secret(live):
    import http.client

    from websockets.exceptions import InvalidStatus

    from shiny_client import ShinyClient

    def status(path, headers):
        connection = http.client.HTTPConnection("127.0.0.1", live.port, timeout=10)
        connection.request("GET", path, headers=headers)
        answer = connection.getresponse()
        answer.read()
        connection.close()
        return answer.status

    token = {"Authorization": f"token {live.token}"}
    for path in ("/", "/lib/bootstrap/bootstrap.min.css", "/sessions/", "/favicon.ico"):
        assert status(path, {}) == 403, path
        assert status(path, {**token, "Host": f"rebound.example:{live.port}"}) == 403, path
        assert status(path, {**token, "Origin": "http://evil.example"}) == 403, path
    assert status("/", token) == 200
    sessions = live.root() / "sessions"
    for kwargs in (
        {"token": live.token, "origin": "http://evil.example"},
        {"token": live.token, "origin": "null"},
        {"token": None},
        {"token": live.token, "host": f"rebound.example:{live.port}"},
    ):
        with pytest.raises(InvalidStatus) as refused:
            ShinyClient(live.port, **kwargs)
        assert refused.value.response.status_code == 403, kwargs
    # No session, and so no folder, was made for any of them.
    assert list(sessions.iterdir()) == []


@pytest.mark.slow
def test_no_value_the_page_sends_is_a_path_and_no_file_replaces_another(live, tmp_path):
    from shiny_client import ShinyClient

    client = ShinyClient(live.port, live.token)
    try:
        client.wait_for(lambda c: "files" in c.values, 20, "the session")
        (folder,) = (live.root() / "sessions").iterdir()
        # A forged datapath: another file of the machine is not taken.
        client.update(
            meshes=[{"name": "passwd.ply", "size": 9, "type": "", "datapath": "/etc/passwd"}]
        )
        client.wait_for(
            lambda c: any(r["file"] == "passwd.ply" for r in c.table("files")), 20, "passwd"
        )
        row = next(r for r in client.table("files") if r["file"] == "passwd.ply")
        assert "not a file this app received" in row["problem"] and row["status"] == "left out"
        # Names no file system takes, a lying size, an honest one beyond the limit.
        low, tooth = (
            data_mesh("signdne_low.ply").read_bytes(),
            data_mesh("molar_Tooth.ply").read_bytes(),
        )
        assert client.upload("meshes", [("a\x00b.ply", b"ply", 3), ("é" * 127 + ".ply", b"ply", 3)])
        client.wait_for(lambda c: len(c.table("files")) == 3, 20, "the names refused")
        before = folder_tree(folder)
        assert before == {}
        answers = client.upload("meshes", [("big.ply", b"x" * 1_500_000, 10)])
        assert answers[0][0] == 413 and "stopped at 1 MB" in answers[0][1]
        assert folder_tree(folder) == before  # nothing of it kept
        # The same sent chunked (no length at all), and under a Content-Length that lies:
        # the server reads what the header says, and no more is taken.
        chunked = client.upload("meshes", [("big2.ply", b"x" * 1_500_000, 10)], chunked=True)
        assert chunked[0][0] == 413 and folder_tree(folder) == before
        infos = [{"name": "lying.ply", "size": 10, "type": ""}]
        job = client.call("uploadInit", infos)["value"]
        status, _ = client.post("/" + job["uploadUrl"], b"y" * 2_000_000, length=10)
        assert status == 200 and sum(folder_tree(folder).values()) == 10
        client.call("uploadEnd", job["jobId"], "meshes")
        client.upload(
            "meshes", [("huge.ply", b"x" * 1_200_000, 1_200_000), ("tooth.ply", low, len(low))]
        )
        # A second, different tooth.ply (another folder's), then the first one again.
        client.upload("mesh_folder", [("tooth.ply", tooth, len(tooth))])
        client.upload("meshes", [("tooth.ply", low, len(low))])

        def settled(c):
            files = {r["file"]: r for r in c.table("files")}
            return (
                "tooth (2).ply" in files
                and all(r["measurable"] != "checking" for r in files.values())
                and "kept once" in c.text("message")
            )

        client.wait_for(settled, 60, "the checks")
        files = {r["file"]: r for r in client.table("files")}
        assert files["lying.ply"]["measurable"] == 0  # its ten bytes: no mesh
        assert files["a?b.ply"]["problem"] == "a file name with a control character"
        assert files["é" * 40 + "..."]["problem"] == "a file name longer than 255 bytes"
        assert files["big.ply"]["problem"].startswith("stopped at 1 MB, beyond the limit")
        assert files["huge.ply"]["problem"] == "larger than 1 MB"
        assert {files[n]["status"] for n in ("a?b.ply", "big.ply", "huge.ply")} == {"left out"}
        kept = sorted(n for n, r in files.items() if r["status"] != "left out")
        assert kept == ["lying.ply", "tooth (2).ply", "tooth.ply"]
        assert (folder / "tooth.ply").read_bytes() == low
        assert (folder / "tooth (2).ply").read_bytes() == tooth
        message = client.text("message")
        assert "kept as tooth (2).ply" in message and "was added again (the same file)" in message
        assert not (folder / "passwd.ply").exists() and not list(folder.rglob("passwd*"))
        # Measured; then selects the server never offered are refused, and nothing is made.
        client.update(**page_inputs())
        client.click("run")
        client.wait_for(lambda c: str(c.values.get("progress", "")).startswith("Done"), 120, "done")
        assert client.values["progress"] == "Done: 2 of 3 files measured."
        before = folder_tree(folder)
        for look_file, layer in (
            ("../../../etc/passwd", "dne"),
            ("tooth.ply", "../../x"),
            ("/etc/passwd", "opc"),
        ):
            client.update(look_file=look_file, map_layer=layer)
            client.click("look")
            client.wait_for(lambda c: "among those offered" in c.text("message"), 20, "refusal")
            client.update(look_file="", map_layer="dne")
            client.pump(0.3)
        assert folder_tree(folder) == before and not (folder / "views").exists()
        client.update(convention="../../etc", bandwidths="0.08")
        client.click("run")
        client.wait_for(lambda c: "unknown convention" in c.text("message"), 20, "convention")
    finally:
        client.close()
    deadline = time.monotonic() + 10
    while folder.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not folder.exists()  # a closed session's files go


def measured_and_shown(client, name: str, timeout: float = 300) -> None:
    client.update(**page_inputs())
    client.click("run")
    client.wait_for(lambda c: str(c.values.get("progress", "")).startswith("Done"), timeout, "done")
    client.update(look_file=name, map_layer="dne")
    client.pump(0.3)
    client.click("look")


@pytest.mark.slow
def test_another_tab_is_answered_at_once_while_a_large_surface_is_shown(tmp_path):
    """A 200,000-vertex surface measured and shown in one session; another session's page
    load and clicks are timed meanwhile."""
    import http.client

    from app_process import App
    from shiny_client import ShinyClient

    mesh = wavy_surface(tmp_path / "scan.ply", 447)  # 200,704 vertices
    app = App(tmp_path / "settings.json")
    try:
        busy = ShinyClient(app.port, app.token)
        data = mesh.read_bytes()
        busy.upload("meshes", [("scan.ply", data, len(data))])
        measured_and_shown(busy, "scan.ply")
        other = ShinyClient(app.port, app.token)
        other.update(**page_inputs())
        other.pump(0.5)
        busy.pump(0.5)
        assert "being drawn" in str(busy.values.get("look_progress")), busy.values
        loads, clicks = [], []
        for _ in range(8):
            started = time.perf_counter()
            connection = http.client.HTTPConnection("127.0.0.1", app.port, timeout=10)
            connection.request("GET", "/", headers={"Authorization": f"token {app.token}"})
            assert connection.getresponse().read().startswith(b"<!DOCTYPE html>")
            connection.close()
            loads.append(time.perf_counter() - started)
            other.last_input_messages = []
            started = time.perf_counter()
            other.click("all_metrics")  # answered by updating the checkbox groups
            other.wait_for(lambda c: c.last_input_messages, 5, "the click's answer")
            clicks.append(time.perf_counter() - started)
            other.last_input_messages = []
        busy.pump(0.2)
        assert "being drawn" in str(busy.values.get("look_progress")) or busy.values.get("view")
        assert max(loads) <= 0.2 and max(clicks) <= 0.2, (loads, clicks)
        busy.wait_for(lambda c: "views/" in c.text("view"), 120, "the view")
        said = str(busy.values.get("look_progress"))
        assert "shown on a copy decimated to" in said and "of its 399,618 faces" in said
    finally:
        log = app.stop()
    assert "Traceback" not in log, log[-3000:]


@pytest.mark.slow
def test_sigterm_during_a_show_stops_the_app_at_once_and_leaves_nothing(tmp_path):
    import signal

    import psutil

    from app_process import App
    from shiny_client import ShinyClient

    mesh = wavy_surface(tmp_path / "scan.ply", 447)
    app = App(tmp_path / "settings.json")
    root = app.root()
    client = ShinyClient(app.port, app.token)
    data = mesh.read_bytes()
    client.upload("meshes", [("scan.ply", data, len(data))])
    measured_and_shown(client, "scan.ply")
    client.wait_for(lambda c: "being drawn" in str(c.values.get("look_progress")), 20, "the Show")
    children = psutil.Process(app.process.pid).children(recursive=True)
    assert children  # the workers, drawing
    started = time.perf_counter()
    app.process.send_signal(signal.SIGTERM)
    app.process.wait(timeout=10)
    took = time.perf_counter() - started
    log = app.process.stdout.read().decode(errors="replace")
    assert took <= 2.0, took
    assert "Traceback" not in log, log[-3000:]
    assert not root.exists()

    def running(child) -> bool:
        try:
            return child.status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:  # reaped while looked at
            return False

    def alive():
        return [c for c in children if running(c)]

    deadline = time.monotonic() + 2.0  # the workers, killed by the app, are gone too
    while alive() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not alive(), [c.cmdline() for c in alive()]

    # Killed outright, an app leaves its folder: the next start removes it, and only it
    # (not a live app's, nor a folder it cannot tell is an app's).
    import tempfile

    killed = App(tmp_path / "settings.json")
    left, workers = killed.root(), psutil.Process(killed.process.pid).children(recursive=True)
    killed.process.kill()
    killed.process.wait()
    for worker in workers:  # its orphans, by pid
        if worker.is_running():
            worker.kill()
    alive = Path(tempfile.mkdtemp(prefix="dnekit-app-"))
    (alive / "owner").write_text(f"{os.getpid()}\n")
    unknown = Path(tempfile.mkdtemp(prefix="dnekit-app-"))
    again = App(tmp_path / "settings.json")
    try:
        assert not left.exists() and alive.exists() and unknown.exists() and again.root().exists()
    finally:
        again.stop()
        shutil.rmtree(alive)
        shutil.rmtree(unknown)


@pytest.mark.slow
def test_a_name_of_255_bytes_is_measured_shown_and_downloaded(live):
    from urllib.parse import unquote

    from shiny_client import ShinyClient

    name = "dent d'" + "é" * 121 + ".ply"  # 253 bytes
    assert len(name.encode()) == 253
    client = ShinyClient(live.port, live.token)
    try:
        low = data_mesh("signdne_low.ply").read_bytes()
        client.upload("meshes", [(name, low, len(low)), ("=HYPERLINK(1).ply", low, len(low))])
        client.wait_for(lambda c: any(r["file"] == name for r in c.table("files")), 30, "added")
        measured_and_shown(client, name, timeout=120)
        client.wait_for(lambda c: c.values.get("map_image"), 120, "the map")
        assert "views/f1-r1.html" in client.text("view")  # the server's key and run, not the name
        status, headers, png = client.download("download_map_png")
        assert status == 200 and png[:8] == b"\x89PNG\r\n\x1a\n"
        given = unquote(headers["content-disposition"].split("''", 1)[1])
        assert given.endswith(".dne.png") and len(given.encode()) <= 255 and given[:7] == "dent d'"
        status, _, table = client.download("download_csv")
        lines = table.decode().splitlines()
        assert status == 200 and lines[1].startswith(name + ",")
        assert lines[2].startswith("'=HYPERLINK(1).ply,")  # written so that it never runs
    finally:
        client.close()


@pytest.mark.slow
def test_look_draws_molars_figures_of_a_measured_specimen_as_dnekit_plot_does(live, tmp_path):
    from shiny_client import ShinyClient

    client = ShinyClient(live.port, live.token)
    try:
        low = data_mesh("signdne_low.ply").read_bytes()
        client.upload("meshes", [("low.ply", low, len(low))])
        client.wait_for(
            lambda c: any(r["file"] == "low.ply" for r in c.table("files")), 30, "added"
        )
        client.update(**page_inputs())
        client.click("run")
        client.wait_for(lambda c: str(c.values.get("progress", "")).startswith("Done"), 120, "done")
        client.update(look_file="low.ply", map_layer="opc-bins")
        client.pump(0.3)
        client.click("look")
        client.wait_for(lambda c: c.values.get("map_image"), 120, "the figure")
        status, headers, png = client.download("download_map_png")
        assert status == 200 and headers["content-disposition"].endswith('.opc-bins.png"')
        (tmp_path / "low.ply").write_bytes(low)
        assert (
            main(["plot", "opc-bins", str(tmp_path / "low.ply"), "-o", str(tmp_path / "f.png")])
            == 0
        )
        assert png == (tmp_path / "f.png").read_bytes()
    finally:
        client.close()


def test_an_option_out_of_range_is_one_line():
    for words in (
        ["--port", "65536"],
        ["--port", "0"],
        ["--max-file-mb", "-1"],
        ["--workers", "0"],
    ):
        done = subprocess.run(
            [sys.executable, "-m", "dnekit.cli", "app", "--no-browser", *words],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert done.returncode == 2 and done.stdout == "", words
        assert len(done.stderr.splitlines()) == 1 and "Traceback" not in done.stderr, done.stderr
        assert done.stderr.startswith(f"dnekit app: error: argument {words[0]}"), done.stderr
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "app", "--no-browser", "--token", "short"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 1 and done.stderr.count("\n") == 1 and "16 to 128" in done.stderr


@pytest.mark.slow
def test_the_workers_are_capped_for_every_session_together_and_stop_by_owner():
    from dnekit.app.workers import Workers

    workers = Workers(1)
    try:
        first = [workers.submit("a", os.getpid) for _ in range(3)]
        second = [workers.submit("b", os.getpid) for _ in range(3)]
        pids = {job.result(timeout=60) for job in first + second}
        assert len(pids) == 1 and os.getpid() not in pids  # one process for both owners
        slow = workers.submit("a", time.sleep, 30)
        kept = workers.submit("b", os.getpid)
        time.sleep(1.0)
        workers.cancel_owner("a")  # a's running job loses its worker, b's goes on
        assert slow.cancelled() or slow.done()
        assert kept.result(timeout=60) > 0
    finally:
        workers.stop()


@pytest.mark.slow
def test_a_second_app_on_a_port_in_use_says_so_in_one_line(live):
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "app", "--no-browser", "--port", str(live.port)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 1 and done.stdout == "", done.stdout
    assert done.stderr.startswith(f"dnekit: error: port {live.port} of 127.0.0.1 is in use")
    assert "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_an_upload_that_cannot_be_stored_is_said_and_leaves_nothing(tmp_path, monkeypatch):
    import builtins

    manager = SessionUploads(tmp_path, lambda: 1e6, 5e6)
    real_open = builtins.open

    class Full:
        def __init__(self, stream):
            self.stream = stream

        def write(self, chunk):
            raise OSError(28, "No space left on device")

        def close(self):
            self.stream.close()

    monkeypatch.setattr(
        builtins,
        "open",
        lambda p, mode="r", *a, **k: (
            Full(real_open(p, mode, *a, **k)) if mode == "xb" else real_open(p, mode, *a, **k)
        ),
    )
    _, answers = upload_through(manager, [(5, b"bytes")])
    monkeypatch.undo()
    assert answers == [(507, "m0.ply: could not be stored (No space left on device)")]
    assert [f for f in tmp_path.rglob("*") if f.is_file()] == []
    assert manager.notices == ["m0.ply: could not be stored (No space left on device)"]
