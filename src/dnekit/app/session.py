"""The state of one session (one tab) of `dnekit app`: its folder, its upload manager, its
files, its measurement and its jobs, and what a finished job gave."""

from __future__ import annotations

import shutil
import tempfile
from concurrent.futures import CancelledError
from dataclasses import asdict
from pathlib import Path

from ..errors import ParameterError
from . import runs as app_runs
from .uploads import NAME_MAX_BYTES, SessionUploads

POLL_SECONDS = 0.25
# What a session's jobs draw from its measured files (`dnekit.app.jobs`), a run's own.
DERIVED_FOLDERS = ("views", "maps", "shown")


def outcome_of(future) -> tuple:
    """A finished job's outcome: its value, or ("error", the reason)."""
    from pebble import ProcessExpired

    try:
        return ("ok", future.result())
    except CancelledError:
        return ("error", "cancelled")
    except ProcessExpired as error:
        return ("error", f"its worker stopped ({error}; out of memory?)")
    except Exception as error:  # the job's own failure, one line
        return ("error", f"{type(error).__name__}: {error}")


class Run:
    """One measurement of the added files, a job per file in the app's workers, and the
    enamel thickness of each pair of them (an outer enamel surface and its enamel-dentine
    junction), a job started once both files are measured (it reads their measured copies).
    A file's job is pending under its name, a pair's under ("thickness", its OES)."""

    def __init__(self, workers, owner: str, folder: Path, names: list[str], settings, pairs=None):
        self.names, self.settings, self.workers = list(names), settings, workers
        self.owner, self.folder = owner, folder
        self.pairs = [(o, e) for o, e in (pairs or {}).items() if o in names and e in names]
        self.pending = {
            name: workers.submit(owner, app_runs.measure_file, str(folder), name, asdict(settings))
            for name in names
        }
        self.waiting = list(self.pairs)  # pairs whose files are still being measured
        self.outcomes: dict = {}
        self.cancelled = False

    def collect(self) -> bool:
        """Take the finished jobs' outcomes, and start the pairs whose files are measured;
        True when one came in."""
        came = False
        for key, future in list(self.pending.items()):
            if future.done():
                kind, value = outcome_of(future)
                name = key if isinstance(key, str) else f"{key[1]} and its EDJ"
                self.outcomes[key] = value if kind == "ok" else ("error", f"{name}: {value}", [])
                del self.pending[key]
                came = True
        for oes, edj in list(self.waiting):
            if oes in self.outcomes and edj in self.outcomes:
                self.waiting.remove((oes, edj))
                self._start_pair(oes, edj)
                came = True
        return came

    def _start_pair(self, oes: str, edj: str) -> None:
        failed = [n for n in (oes, edj) if self.outcomes[n][0] != "ok"]
        if failed:
            why = f"{oes} and its EDJ {edj}: no thickness, {failed[0]} was not measured"
            self.outcomes[("thickness", oes)] = ("error", why, [])
            return
        self.pending[("thickness", oes)] = self.workers.submit(
            self.owner, app_runs.measure_pair, str(self.folder), oes, edj, asdict(self.settings)
        )

    def cancel(self) -> None:
        self.workers.cancel(self.pending.values())
        for key in [*self.pending, *(("thickness", oes) for oes, _ in self.waiting)]:
            name = key if isinstance(key, str) else f"{key[1]} and its EDJ"
            self.outcomes[key] = ("error", f"{name}: cancelled", [])
        self.pending, self.waiting, self.cancelled = {}, [], True

    def measured(self) -> int:
        return sum(name in self.outcomes for name in self.names)

    def rows(self) -> list[dict]:
        return [self.outcomes[n][1] for n in self.names if self.outcomes.get(n, ("",))[0] == "ok"]

    def failures(self) -> dict[str, str]:
        return {n: o[1] for n in self.names if (o := self.outcomes.get(n)) and o[0] == "error"}

    def thickness_rows(self) -> list[dict]:
        """`dnekit thickness`'s rows of the pairs measured, in the order of the pairs."""
        found = [self.outcomes.get(("thickness", oes), ("",)) for oes, _ in self.pairs]
        return [outcome[1] for outcome in found if outcome[0] == "ok"]

    def thickness_failures(self) -> dict[str, str]:
        """{OES: why its pair has no thickness}."""
        found = {oes: self.outcomes.get(("thickness", oes)) for oes, _ in self.pairs}
        return {oes: o[1] for oes, o in found.items() if o and o[0] == "error"}


def status(current: Run | None, name: str) -> str:
    """A file's state in the current run: measuring, measured, or its reason."""
    if current is None or name not in current.names:
        return "not measured yet" if current is None else "added after the run"
    outcome = current.outcomes.get(name)
    if outcome is None:
        return "measuring"
    return "measured" if outcome[0] == "ok" else outcome[1]


def fitted_filename(stem: str, tail: str) -> str:
    """A download's name: `stem + tail` within what a file system allows."""
    while len((stem + tail).encode("utf-8")) > NAME_MAX_BYTES:
        stem = stem[:-1]
    return stem + tail


class Session:
    """One tab's state: its folder, its upload manager, its files and its jobs."""

    def __init__(self, context, session):
        from shiny import reactive

        self.context, self.id = context, session.id
        self.folder = Path(tempfile.mkdtemp(dir=context.root / "sessions"))
        self.uploads = SessionUploads(
            self.folder,
            lambda: context.file_limit_mb() * 1e6,
            context.session_limit_mb() * 1e6,
        )
        if not hasattr(session, "_file_upload_manager"):
            raise RuntimeError("this version of Shiny keeps its uploads elsewhere: refused")
        session._file_upload_manager = self.uploads  # every byte through ours
        self.uploads.on_start = self.bump  # an upload begun: the poll watches it
        context.uploads[self.id] = self.uploads
        context.workers.attach(self.id)
        self.added = reactive.value([])  # stored names, in the order added
        self.checks = reactive.value({})  # stored name: its check row
        self.refusals = reactive.value([])  # rows of files not taken
        self.groups = reactive.value({})  # stored name: its group
        self.sheet_rows = reactive.value({})  # stored name: its sample sheet's row
        self.pairs = reactive.value({})  # stored name: its enamel-dentine junction's
        self.phylogeny: dict = {}  # the tree added, the comparison's job and outcome
        self.run = reactive.value(None)
        self.tick = reactive.value(0)
        self.polling = reactive.value(False)  # whether `server.poll`'s timer runs
        self.watched: set = set()  # other jobs whose end the poll bumps `tick` for
        self.notes = reactive.value([])
        self.given: dict[str, str] = {}  # stored name: the name the browser gave
        self.keys: dict[str, str] = {}  # stored name: the key of its derived files
        self.digests: dict[str, str] = {}
        self.checking: dict[str, object] = {}  # stored name: its check job
        self.look: dict = {}  # the Show's jobs and what they gave
        self.runs = 0  # the measurements started (each one's views and maps are its own)
        session.on_ended(self.ended)

    def ended(self) -> None:
        # A closed tab: its jobs stop (measuring, views, checks) and its files go.
        self.context.workers.detach(self.id)
        self.context.uploads.pop(self.id, None)
        shutil.rmtree(self.folder, ignore_errors=True)

    def path(self, *parts: str) -> Path:
        """A path under the session's folder from server-side names, or ParameterError."""
        target = self.folder.joinpath(*parts).resolve()
        if not target.is_relative_to(self.folder.resolve()) or target == self.folder.resolve():
            raise ParameterError("a path outside the session's folder: refused")
        return target

    def new_run(self, settings) -> Run:
        """A measurement of the added files (and their pairs): the last one's views and
        maps, drawn with other settings, go."""
        self.context.workers.cancel(self.look.pop("jobs", {}).values())
        self.look = {}
        for derived in DERIVED_FOLDERS:
            shutil.rmtree(self.folder / derived, ignore_errors=True)
        self.runs += 1
        return Run(
            self.context.workers, self.id, self.folder, self.added.get(), settings,
            self.pairs.get(),
        )  # fmt: skip

    def say(self, line: str) -> None:
        self.notes.set([*self.notes.get(), line][-6:])

    def bump(self) -> None:
        self.tick.set(self.tick.get() + 1)


def finished(state: Session) -> Run:
    """The session's measurement, done and with rows, or ParameterError."""
    current = state.run.get()
    if current is None or current.pending or not current.rows():
        raise ParameterError("nothing measured yet")
    return current
