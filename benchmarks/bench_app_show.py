"""`dnekit app` showing a mesh (its 3D view and a map) while another session is timed, this
checkout beside a baseline commit, through a raw client of Shiny's protocol (no browser: the
server's own answers are timed).

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_app_show.py [--baseline 3ce9b3d] [--scan-faces 2000000]

Printed, for each checkout: the first answer after a fresh start; for a 10,000-face tooth
(molar_Tooth.ply) and for a wavy sheet of `--scan-faces` faces: the seconds from the Show
click to the 3D view on the page, and the slowest of another session's clicks answered
meanwhile (its "Every metric" button, answered by the server updating its checkboxes). The
baseline is given at most `--baseline-limit` seconds a Show (it built the view in the
server's own process, so that another tab waited for all of it).
"""

from __future__ import annotations

import argparse
import http.client
import json
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from side_by_side import machine, sources  # noqa: E402


class Started:
    """`dnekit app` of a checkout, on a free port; the secret read where it prints one."""

    def __init__(self, checkout: Path, settings: Path):
        from app_process import free_port

        self.port = free_port()
        environment = {"PYTHONPATH": str(checkout / "src"), "PATH": "/usr/bin:/bin"}
        started = time.perf_counter()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "dnekit.cli", "app", "--port", str(self.port)]
            + ["--no-browser", "--settings", str(settings)],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=environment,
            cwd=checkout,
        )
        self.token = None
        reader = threading.Thread(target=self._read_address, daemon=True)
        reader.start()
        while True:
            try:
                connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=2)
                headers = {"Authorization": f"token {self.token}"} if self.token else {}
                connection.request("GET", "/", headers=headers)
                if connection.getresponse().status == 200:
                    break
            except OSError:
                pass
            assert time.perf_counter() - started < 60, "the app did not answer"
            time.sleep(0.02)
        self.first_answer = time.perf_counter() - started

    def _read_address(self) -> None:
        line = self.process.stdout.readline().decode()
        if "token=" in line:
            self.token = line.strip().split("token=", 1)[1]

    def stop(self) -> None:
        from app_process import stop

        stop(self.process)


def show_timed(app: Started, mesh: Path, limit: float) -> tuple[float, float]:
    """(seconds from the Show click to the view, the slowest click of another session
    answered meanwhile), after the mesh is added and measured (DNE alone)."""
    from shiny_client import ShinyClient, page_inputs

    client = ShinyClient(app.port, app.token)
    data = mesh.read_bytes()
    client.upload("meshes", [(mesh.name, data, len(data))])
    client.wait_for(lambda c: any(r["file"] == mesh.name for r in c.table("files")), 120, "added")
    client.update(**page_inputs())
    client.click("run")
    client.wait_for(lambda c: str(c.values.get("progress", "")).startswith("Done"), 600, "done")
    other = ShinyClient(app.port, app.token)
    other.update(**page_inputs())
    other.pump(0.5)
    client.update(look_file=mesh.name, map_layer="dne")
    client.pump(0.3)
    started = time.perf_counter()
    client.click("look")
    slowest, shown = 0.0, None
    from websockets.exceptions import ConnectionClosed

    while time.perf_counter() - started < limit:
        other.last_input_messages = []
        asked = time.perf_counter()
        try:
            other.click("all_metrics")
            other.pump(limit, until=lambda c: c.last_input_messages)
            slowest = max(slowest, time.perf_counter() - asked)
            client.pump(0.05)
        except ConnectionClosed:  # the server dropped the sessions
            return float("inf"), float("inf")
        if "views/" in client.text("view"):
            shown = time.perf_counter() - started
            break
    else:
        slowest = max(slowest, time.perf_counter() - asked)  # still unanswered
    client.close()
    other.close()
    return (shown if shown is not None else float("inf")), slowest


def wavy_sheet(path: Path, faces: int) -> Path:
    from shiny_client import wavy_surface

    return wavy_surface(path, int(round((faces / 2) ** 0.5)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=None, help="a commit to time beside this one")
    parser.add_argument("--scan-faces", type=int, default=2_000_000)
    parser.add_argument("--baseline-limit", type=float, default=120.0)
    arguments = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench-app-show-"))
    meshes = {
        "tooth": ROOT / "tests" / "data" / "meshes" / "molar_Tooth.ply",
        "scan": wavy_sheet(work / "scan.ply", arguments.scan_faces),
    }
    print(machine(), f"; the scan: {meshes['scan'].stat().st_size / 1e6:.0f} MB")
    results = {}
    with sources(arguments.baseline, work) as checkouts:
        for label, checkout in checkouts.items():
            limit = arguments.baseline_limit if label == "baseline" else 600.0
            found = results[label] = {}
            for name, mesh in meshes.items():
                app = Started(checkout, work / f"{label}.json")
                found.setdefault("first answer (s)", app.first_answer)
                try:
                    shown, slowest = show_timed(app, mesh, limit)
                finally:
                    app.stop()
                found[f"{name}: Show to the 3D view (s)"] = shown
                found[f"{name}: another session's slowest click meanwhile (s)"] = slowest
                print(label, name, f"view after {shown:.2f} s, slowest click {slowest:.3f} s")
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
