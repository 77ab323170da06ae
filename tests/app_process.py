"""`dnekit app` started in a process of its own as a user starts it, for the tests that speak
to it (tests/test_app_guard.py, tests/browser/): its address with its secret read from the
first line it prints, its own temporary folder found by its pid, stopped by its pid."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _ahead_of_the_suite(pid: int) -> None:
    """The app's process a little ahead of the suite's other workers, which run beside it
    on the same cores (three on two): its answers are timed against its own work (its
    workers, started later, give way to it, `nice` 10 below it), as on a machine that
    serves the app, not against the unrelated tests. Root may raise a priority; others
    leave it as it is. Set from outside once it runs (a preexec_fn is unsafe in a process
    with threads)."""
    if os.geteuid() == 0:
        os.setpriority(os.PRIO_PROCESS, pid, -5)


class App:
    """`dnekit app` started as a user starts it (the address with its secret read from the
    first line it prints), stopped by its pid."""

    def __init__(self, settings: Path, *options: str):
        self.port = free_port()
        started = time.perf_counter()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "dnekit.cli", "app", "--port", str(self.port), "--no-browser"]
            + ["--settings", str(settings), *options],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )
        _ahead_of_the_suite(self.process.pid)
        line = self.process.stdout.readline().decode()
        assert line.startswith(f"http://127.0.0.1:{self.port}/?token="), line
        self.url = line.strip()
        self.token = self.url.split("token=", 1)[1]
        self.base = f"http://127.0.0.1:{self.port}/"
        request = urllib.request.Request(
            self.base, headers={"Authorization": f"token {self.token}"}
        )
        with urllib.request.urlopen(request, timeout=5) as answer:
            assert answer.status == 200
        self.answered_after = time.perf_counter() - started

    def root(self) -> Path:
        """The app's own temporary folder (its owner file names the app's pid)."""
        import tempfile

        for folder in Path(tempfile.gettempdir()).glob("dnekit-app-*"):
            owner = folder / "owner"
            if owner.is_file() and owner.read_text().strip() == str(self.process.pid):
                return folder
        raise AssertionError("the app's folder was not found")

    def stop(self) -> str:
        stop(self.process)
        return self.process.stdout.read().decode(errors="replace")


def stop(process: subprocess.Popen) -> None:
    """An app's process ended by its pid: SIGTERM, then SIGKILL after ten seconds."""
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
