"""What one session of `dnekit app` does: the files added, measured, shown, plotted and
downloaded. Each part registers its own reactive handlers on the session; none of them
reads a mesh (the workers do, `dnekit.app_jobs`), and none takes a value of the page as a
path: files are those the session's upload manager received (`dnekit.app_uploads`), the
selects' values must be among the choices the server offered, and every file the session
writes is named by the server under its own folder (`Session.path`).
"""

from __future__ import annotations

import json
import shutil
import tempfile
from concurrent.futures import CancelledError
from dataclasses import asdict
from pathlib import Path

from . import app_jobs, app_runs
from .app_page import GROUP_COLUMNS, MESH_SUFFIXES, families, family_id
from .app_uploads import (
    NAME_MAX_BYTES,
    Refused,
    SessionUploads,
    clean_name,
    clean_or_given,
    stored_name,
)
from .errors import DnekitError, ParameterError
from .metrics import METRICS

POLL_SECONDS = 0.25
CHECK_SHOWN = ("file", "group", "measurable", "problem", "warnings", "vertices", "faces")
SMALL_FILE_BYTES = 1_000_000  # a run record or a sample sheet is read by the server itself
MAX_GROUP_TEXT = 100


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
    """One measurement of the added files, a job per file in the app's workers."""

    def __init__(self, workers, owner: str, folder: Path, names: list[str], settings):
        self.names, self.settings, self.workers = list(names), settings, workers
        self.pending = {
            name: workers.submit(owner, app_runs.measure_file, str(folder), name, asdict(settings))
            for name in names
        }
        self.outcomes: dict[str, tuple] = {}
        self.cancelled = False

    def collect(self) -> bool:
        """Take the finished files' outcomes; True when one came in."""
        came = False
        for name, future in list(self.pending.items()):
            if future.done():
                kind, value = outcome_of(future)
                self.outcomes[name] = value if kind == "ok" else ("error", f"{name}: {value}", [])
                del self.pending[name]
                came = True
        return came

    def cancel(self) -> None:
        self.workers.cancel(self.pending.values())
        for name in self.pending:
            self.outcomes[name] = ("error", f"{name}: cancelled", [])
        self.pending, self.cancelled = {}, True

    def rows(self) -> list[dict]:
        return [self.outcomes[n][1] for n in self.names if self.outcomes.get(n, ("",))[0] == "ok"]

    def failures(self) -> dict[str, str]:
        return {n: o[1] for n in self.names if (o := self.outcomes.get(n)) and o[0] == "error"}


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
        self.run = reactive.value(None)
        self.tick = reactive.value(0)
        self.notes = reactive.value([])
        self.given: dict[str, str] = {}  # stored name: the name the browser gave
        self.keys: dict[str, str] = {}  # stored name: the key of its derived files
        self.digests: dict[str, str] = {}
        self.checking: dict[str, object] = {}  # stored name: its check job
        self.look: dict = {}  # the Show's jobs and what they gave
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

    def say(self, line: str) -> None:
        self.notes.set([*self.notes.get(), line][-6:])

    def bump(self) -> None:
        self.tick.set(self.tick.get() + 1)


def server_for(context):
    """The app's server function: every session's state and handlers."""

    def server(input, output, session):
        state = Session(context, session)
        add_files(state, input)
        measure(state, input, output)
        keep_settings(state, input)
        look(state, input, output)
        export(state, input, output)
        plot_by_group(state, input, output)
        poll(state)

    return server


def poll(state: Session) -> None:
    """The jobs' outcomes taken as they finish, and the uploads refused on the way."""
    from shiny import reactive

    @reactive.effect
    def _poll():
        state.tick.get()  # anything started (a check, a run, a Show, an upload) wakes it
        with reactive.isolate():
            changed = take_checks(state)
            current = state.run.get()
            if current is not None and current.pending and current.collect():
                changed = True
            changed = take_look(state) or changed
            while state.uploads.notices:
                reason = state.uploads.notices.pop(0)
                state.refusals.set([*state.refusals.get(), refusal_row(reason)])
                state.say(f"Not added: {reason}")
                changed = True
            running = current is not None and bool(current.pending)
            busy = state.checking or running or state.look.get("jobs") or state.uploads.busy()
            if changed:
                state.bump()
        # Nothing is sent to an idle page: it is polled only while something is under way.
        if busy:
            reactive.invalidate_later(POLL_SECONDS)


def refusal_row(reason: str) -> dict:
    name, _, why = reason.partition(": ")
    return {"file": name, "measurable": 0, "problem": why or reason}


# --- Adding files -------------------------------------------------------------------------------


def add_files(state: Session, input) -> None:
    from shiny import reactive

    @reactive.effect
    @reactive.event(input.meshes)
    def _add_files():
        add(state, input.meshes() or [])

    @reactive.effect
    @reactive.event(input.mesh_folder)
    def _add_folder():
        add(state, input.mesh_folder() or [])

    @reactive.effect
    @reactive.event(input.sheet)
    def _sheet():
        groups_from_sheet(state, (input.sheet() or [None])[0], input.sheet_column())


def add(state: Session, infos) -> None:
    """Files the session received: each moved to its stored name and checked in a worker;
    every other value refused with its reason."""
    names, refused = list(state.added.get()), list(state.refusals.get())
    checks = dict(state.checks.get())
    for info in infos if isinstance(infos, list | tuple) else [infos]:
        try:
            received = state.uploads.take(info)
        except Refused as reason:
            refused.append(refusal_row(str(reason)))
            continue
        try:
            name = clean_name(received.name)
            if Path(name).suffix.lower() not in MESH_SUFFIXES:
                raise Refused(f"{name}: not a PLY, OBJ, STL or OFF file")
        except Refused as reason:
            received.path.unlink(missing_ok=True)
            refused.append(refusal_row(str(reason)))
            continue
        stored = stored_name(name, set(names))
        received.path.replace(state.path(stored))
        names.append(stored)
        state.given[stored] = name
        state.keys[stored] = f"f{len(state.keys) + 1}"
        checks[stored] = {"file": stored, "measurable": "checking"}
        state.checking[stored] = state.context.workers.submit(
            state.id, app_jobs.check_added, str(state.folder), stored
        )
    state.added.set(names)
    state.checks.set(checks)
    state.refusals.set(refused)
    state.bump()


def take_checks(state: Session) -> bool:
    """The finished checks: a second copy of the same file under the same name is dropped
    (kept once), anything else is a file of its own."""
    done = [name for name, job in state.checking.items() if job.done()]
    if not done:
        return False
    checks, names = dict(state.checks.get()), list(state.added.get())
    for name in done:
        kind, row = outcome_of(state.checking.pop(name))
        if kind != "ok":
            checks[name] = {"file": name, "measurable": 0, "problem": f"not checked: {row}"}
            continue
        twin = next(
            (
                other
                for other in names
                if other != name
                and state.given.get(other) == state.given[name]
                and state.digests.get(other) == row["sha256"]
            ),
            None,
        )
        if twin is not None:
            state.path(name).unlink(missing_ok=True)
            names.remove(name)
            checks.pop(name, None)
            state.say(f"{state.given[name]} was added again (the same file): it is kept once.")
            continue
        state.digests[name] = row.pop("sha256")
        checks[name] = row
        if name != state.given[name]:
            state.say(f"A second file named {state.given[name]} was added: it is kept as {name}.")
    state.checks.set(checks)
    state.added.set(names)
    return True


def groups_from_sheet(state: Session, info, column: str) -> None:
    """Each added file's group from a sample sheet (specimen_id, path, genus, diet): the
    row whose path ends in the file's name (or whose specimen_id is its stem)."""
    from .sheet import read_sample_sheet

    if info is None:
        return
    if column not in GROUP_COLUMNS:
        state.say("Not read: choose the sheet's group column among those offered.")
        return
    try:
        received = state.uploads.take(info)
    except Refused as error:
        state.say(f"Not read: {error}")
        return
    given = clean_or_given(received.name)
    try:
        if received.size > SMALL_FILE_BYTES:
            raise Refused(f"{given}: a sample sheet above 1 MB")
        sheet = read_sample_sheet(received.path, files_must_exist=False)
    except (Refused, DnekitError, OSError, ValueError) as error:
        # The sheet's problems, named by the file the user gave (not the server's copy).
        state.say(f"Not read: {str(error).replace(str(received.path), given)}")
        return
    finally:
        received.path.unlink(missing_ok=True)
    by_name = {
        Path(str(p).replace("\\", "/")).name: g
        for p, g in zip(sheet.path, sheet[column], strict=True)
    }
    by_id = dict(zip(sheet.specimen_id, sheet[column], strict=True))
    groups, matched = dict(state.groups.get()), 0
    for name in state.added.get():
        given = state.given.get(name, name)
        found = by_name.get(given, by_id.get(Path(given).stem))
        if found is not None:
            groups[name], matched = str(found), matched + 1
    state.groups.set(groups)
    total = len(state.added.get())
    state.say(
        f"Groups ({column}) from the sample sheet {given}: {matched} of {total} files matched."
    )
    state.bump()


# --- Measuring ----------------------------------------------------------------------------------


def chosen_settings(state: Session, input) -> app_runs.AppSettings:
    chosen = [m for family in families() for m in (input[family_id(family)]() or ())]
    try:
        bandwidths = tuple(
            float(word) for word in str(input.bandwidths()).replace(",", " ").split()
        )
    except ValueError:
        raise ParameterError("bandwidths must be numbers") from None
    saved = state.context.settings()
    try:
        return app_runs.AppSettings(
            metrics=tuple(m for m in METRICS if m in chosen),
            convention=input.convention(),
            bandwidths=bandwidths,
            distance=input.distance(),
            orient=input.orient(),
            prepare=input.prepare(),
            prepare_faces=int(input.prepare_faces() or 0),
            smooth_method=input.smooth_method(),
            smooth_iterations=int(input.smooth_iterations() or 0),
            max_file_mb=state.context.file_limit_mb(),
            max_session_mb=max(saved.max_session_mb, state.context.file_limit_mb()),
        ).checked()
    except (TypeError, ValueError, OverflowError) as error:
        raise ParameterError(f"a choice the page sent is not one offered ({error})") from None


def measure(state: Session, input, output) -> None:
    from shiny import reactive, render, ui

    @reactive.effect
    @reactive.event(input.all_metrics)
    def _every_metric():
        for family, names in families().items():
            ui.update_checkbox_group(family_id(family), selected=names)

    @reactive.effect
    @reactive.event(input.run)
    def _start():
        current = state.run.get()
        if current is not None and current.pending:
            return
        try:
            settings = chosen_settings(state, input)
        except ParameterError as error:
            state.say(f"Not measured: {error}")
            return
        if not state.added.get():
            state.say("Not measured: add meshes first.")
            return
        state.run.set(
            Run(state.context.workers, state.id, state.folder, state.added.get(), settings)
        )
        state.bump()

    @reactive.effect
    @reactive.event(input.cancel)
    def _cancel():
        current = state.run.get()
        if current is not None and current.pending:
            current.cancel()
        state.context.workers.cancel(state.look.pop("jobs", {}).values())
        state.bump()

    @render.ui
    def message():
        said = state.notes.get()
        return ui.div(
            *[ui.div(line) for line in said],
            id="app-message",
            class_="text-danger" if said and said[-1].startswith("Not") else "",
        )

    @render.data_frame
    def files():
        return render.DataGrid(files_table(state), editable=True)

    @files.set_patch_fn
    def _typed_group(*, patch):
        return typed_group(state, patch)

    @render.text
    def progress():
        state.tick.get()
        current = state.run.get()
        if current is None:
            return "Nothing measured yet."
        done, total = len(current.outcomes), len(current.names)
        if current.cancelled:
            return f"Cancelled: {done - len(current.failures())} of {total} files measured."
        if current.pending:
            return f"Measuring: {done} of {total} files done."
        return f"Done: {len(current.rows())} of {total} files measured."

    @render.ui
    def failures():
        state.tick.get()
        current = state.run.get()
        if current is None or not current.failures():
            return ui.div()
        items = [ui.tags.li(reason, class_="failure") for reason in current.failures().values()]
        return ui.div(ui.tags.strong("Not measured:"), ui.tags.ul(*items), id="failures")

    @render.data_frame
    def results():
        from .app_tables import shown_table

        state.tick.get()
        current = state.run.get()
        rows = current.rows() if current is not None and not current.pending else []
        try:
            digits = min(17, max(1, int(input.digits() or 6)))
        except (TypeError, ValueError):
            digits = 6
        groups = measured_groups(state, current) if rows else {}
        table = shown_table(rows, digits, bool(input.long_columns()), groups)
        return render.DataGrid(table, filters=True)


def files_table(state: Session):
    import pandas as pd

    state.tick.get()
    found, current, groups = state.checks.get(), state.run.get(), state.groups.get()
    rows = [
        {
            **{c: found[n].get(c, "") for c in CHECK_SHOWN},
            "file": n,
            "group": groups.get(n, ""),
            "status": status(current, n),
        }
        for n in state.added.get()
        if n in found
    ]
    rows += [
        {**{c: r.get(c, "") for c in CHECK_SHOWN}, "status": "left out"}
        for r in state.refusals.get()
    ]
    return pd.DataFrame(rows, columns=[*CHECK_SHOWN, "status"])


def typed_group(state: Session, patch) -> str:
    """A group typed in the files' table: the group cell of an added file only."""
    from shiny.types import SafeException

    names = [n for n in state.added.get() if n in state.checks.get()]
    row, column, value = patch.get("row_index"), patch.get("column_index"), patch.get("value")
    if (
        column != CHECK_SHOWN.index("group")
        or not isinstance(row, int)
        or not 0 <= row < len(names)
    ):
        raise SafeException("only an added file's group can be typed")
    text = str(value).strip()
    if len(text) > MAX_GROUP_TEXT or any(ord(c) < 32 for c in text):
        raise SafeException(f"a group is at most {MAX_GROUP_TEXT} characters of text")
    state.groups.set({**state.groups.get(), names[row]: text})
    return text


def measured_groups(state: Session, current: Run) -> dict[str, str]:
    """The group of each row of the results, by its `file` (the measured name)."""
    groups = state.groups.get()
    return {
        app_runs.measured_name(current.settings, name): groups[name]
        for name in current.names
        if groups.get(name)
    }


# --- Settings -----------------------------------------------------------------------------------


def apply_settings(settings: app_runs.AppSettings) -> None:
    from shiny import ui

    for family, names in families().items():
        ui.update_checkbox_group(
            family_id(family), selected=[n for n in names if n in settings.metrics]
        )
    ui.update_select("convention", selected=settings.convention)
    ui.update_text("bandwidths", value=" ".join(f"{b:g}" for b in settings.bandwidths))
    ui.update_select("distance", selected=settings.distance)
    ui.update_select("orient", selected=settings.orient)
    ui.update_select("prepare", selected=settings.prepare)
    ui.update_numeric("prepare_faces", value=settings.prepare_faces)
    ui.update_select("smooth_method", selected=settings.smooth_method)
    ui.update_numeric("smooth_iterations", value=settings.smooth_iterations)


def keep_settings(state: Session, input) -> None:
    from shiny import reactive

    settings_file = state.context.settings_file
    saves = {"count": 0}

    @reactive.effect
    @reactive.event(input.save_settings)
    def _save():
        try:
            app_runs.save_settings(chosen_settings(state, input), settings_file)
            saves["count"] += 1
            state.say(f"Settings saved to {settings_file} (save {saves['count']} of this visit).")
        except (ParameterError, OSError) as error:
            state.say(f"Not saved: {error}")

    @reactive.effect
    @reactive.event(input.load_settings)
    def _load():
        try:
            apply_settings(app_runs.load_settings(settings_file))
            state.say(f"Settings loaded from {settings_file}.")
        except ParameterError as error:
            state.say(f"Not loaded: {error}")

    @reactive.effect
    @reactive.event(input.record)
    def _from_record():
        info = (input.record() or [None])[0]
        if info is None:
            return
        try:
            received = state.uploads.take(info)
            try:
                if received.size > SMALL_FILE_BYTES:
                    raise Refused("a run record above 1 MB")
                apply_settings(app_runs.settings_from(json.loads(received.path.read_text())))
            finally:
                received.path.unlink(missing_ok=True)
            state.say(f"Settings taken from the run record {clean_name(received.name)}.")
        except (ValueError, TypeError, ParameterError, Refused, OSError) as error:
            state.say(f"Not a run record of dnekit: {error}")


# --- Looking ------------------------------------------------------------------------------------


def offered_files(state: Session) -> dict[str, str]:
    """The measured files the Specimen select offers: {measured name: stored name}."""
    current = state.run.get()
    if current is None or current.pending:
        return {}
    by_measured = {app_runs.measured_name(current.settings, n): n for n in current.names}
    return {str(row["file"]): by_measured[str(row["file"])] for row in current.rows()}


def look(state: Session, input, output) -> None:
    from shiny import reactive, render, ui

    from .presets import MAP_LAYERS

    offer_choices(state, "look_file", lambda: list(offered_files(state)))

    @reactive.effect
    @reactive.event(input.look)
    def _look():
        offered = offered_files(state)
        name, layer = input.look_file(), input.map_layer()
        if not offered:
            state.say("Not shown: measure the files first, then choose one.")
            return
        if name not in offered or layer not in MAP_LAYERS:
            state.say("Not shown: choose a specimen and a map among those offered.")
            return
        start_look(state, name, offered[name], layer)

    @render.text
    def look_progress():
        state.tick.get()
        said = state.look.get("said", "")
        if state.look.get("jobs"):
            drawn = ", ".join(f"the {part} is being drawn" for part in state.look["jobs"])
            return f"Showing {state.look['name']}: {drawn}." + (f" {said}" if said else "")
        return said

    @render.ui
    def view():
        state.tick.get()
        shown = state.look.get("view")
        if shown is None:
            return ui.div()
        source = f"sessions/{state.folder.name}/{shown}"
        return ui.tags.iframe(src=source, id="view-frame", width="100%", height="640")

    @render.image
    def map_image():
        state.tick.get()
        shown = state.look.get("map")
        if shown is None:
            return None
        return {"src": str(state.path(shown)), "width": "720px"}

    for suffix in (".png", ".svg", ".pdf"):
        output(
            render.download(
                map_download(state, suffix),
                filename=lambda suffix=suffix: map_filename(state, suffix),
            ),
            id=f"download_map_{suffix[1:]}",
        )


def offer_choices(state: Session, select: str, choices) -> None:
    """Keep a select's choices those the server offers now (`choices()`), sent only when
    they change, so that the user's own choice stays."""
    from shiny import reactive, ui

    sent: dict = {}

    @reactive.effect
    def _offer():
        state.tick.get()
        offered = choices()
        if offered != sent.get("choices"):
            sent["choices"] = offered
            ui.update_select(select, choices=offered)


def measured_key(state: Session, measured: str, stored: str) -> str:
    """The key of a measured file's derived files: its own, with a mark for a prepared copy."""
    return state.keys[stored] + ("p" if measured != stored else "")


def start_look(state: Session, measured: str, stored: str, layer: str) -> None:
    """The view, then the map, of one measured file: jobs of the workers, one after the
    other (the map reads the view's decimated copy of a large mesh rather than make its own)."""
    workers, settings = state.context.workers, asdict(state.run.get().settings)
    workers.cancel(state.look.get("jobs", {}).values())
    key = measured_key(state, measured, stored)
    state.look = {"name": measured, "stored": stored, "layer": layer, "key": key}
    state.look["settings"] = settings
    view_job = workers.submit(state.id, app_jobs.view, str(state.folder), measured, key, settings)
    state.look["jobs"] = {"3D view": view_job}
    state.bump()


def submit_map(state: Session, suffix: str, dpi: int):
    look = state.look
    return state.context.workers.submit(
        state.id,
        app_jobs.draw_map,
        str(state.folder),
        look["name"],
        look["key"],
        look["layer"],
        look["settings"],
        suffix,
        dpi,
    )


def take_look(state: Session) -> bool:
    jobs = state.look.get("jobs", {})
    done = [part for part, job in jobs.items() if job.done()]
    for part in done:
        kind, value = outcome_of(jobs.pop(part))
        if kind != "ok":
            state.say(f"Not shown ({part}): {state.look['name']}: {value}")
        elif part == "map":
            state.look["map"] = value
        else:
            state.look["view"] = value["view"]
            state.look["said"] = f"{state.look['name']}: {value['note']}" if value["note"] else ""
            jobs["map"] = submit_map(state, ".png", 100)
    if done and not jobs:
        state.look.pop("jobs", None)
    return bool(done)


def map_download(state: Session, suffix: str):
    async def bytes_of():
        import asyncio

        if "map" not in state.look:
            raise ParameterError("choose a specimen and a map first, and Show")
        job = submit_map(state, suffix, 300)
        made = await asyncio.wrap_future(job)
        yield state.path(made).read_bytes()

    return bytes_of


def map_filename(state: Session, suffix: str) -> str:
    name = state.look.get("name", "map")
    return fitted_filename(Path(name).name, f".{state.look.get('layer', '')}{suffix}")


# --- Exports ------------------------------------------------------------------------------------


def finished(state: Session) -> Run:
    current = state.run.get()
    if current is None or current.pending or not current.rows():
        raise ParameterError("nothing measured yet")
    return current


def export(state: Session, input, output) -> None:
    from shiny import render

    from . import batch
    from .app_tables import xlsx_bytes

    @render.download(filename="dnekit-metrics.csv")
    def download_csv():
        yield batch.csv_bytes(batch.spreadsheet_safe(finished(state).rows()))

    @render.download(filename="dnekit-metrics.xlsx")
    def download_xlsx():
        yield xlsx_bytes(finished(state).rows())

    @render.download(filename="dnekit-run-record.json")
    def download_record():
        current = finished(state)
        record = app_runs.run_record(
            current.settings,
            state.folder,
            current.names,
            current.failures(),
            digests=state.digests,
            groups=state.groups.get(),
            given_names=state.given,
        )
        yield batch.record_bytes(record)


# --- A metric by group --------------------------------------------------------------------------


def plot_by_group(state: Session, input, output) -> None:
    from shiny import reactive, render, ui

    from .app_jobs import PLOT_KINDS
    from .app_tables import numeric_columns

    drawn: dict = {}

    def plotted() -> list[str]:
        current = state.run.get()
        if current is None or current.pending:
            return []
        return [c for c in numeric_columns(current.rows()) if c != "file"]

    offer_choices(state, "plot_metric", plotted)

    def values_of(metric: str) -> list[tuple[str, float]]:
        current = state.run.get()
        groups = measured_groups(state, current)
        return [
            (groups.get(str(row["file"])) or "(no group)", float(row[metric]))
            for row in current.rows()
        ]

    def job(suffix: str):
        metric, kind = input.plot_metric(), input.plot_kind()
        if metric not in plotted() or kind not in PLOT_KINDS:
            raise ParameterError("choose a metric and a plot among those offered")
        return state.context.workers.submit(
            state.id, app_jobs.group_plot, values_of(metric), metric, kind, suffix
        )

    @reactive.effect
    @reactive.event(input.plot)
    def _plot():
        try:
            drawn["job"] = job(".png")
        except ParameterError as error:
            state.say(f"Not plotted: {error}")
        state.bump()

    @render.image
    def group_plot():
        state.tick.get()
        future = drawn.get("job")
        if future is None:
            return None
        if not future.done():
            reactive.invalidate_later(POLL_SECONDS)
            return None
        kind, value = outcome_of(future)
        if kind != "ok":
            return None
        target = state.path("plot.png")
        target.write_bytes(value)
        return {"src": str(target), "width": "560px"}

    for suffix in (".png", ".svg"):

        def plot_bytes(suffix=suffix):
            async def made():
                import asyncio

                yield await asyncio.wrap_future(job(suffix))

            return made

        output(
            render.download(plot_bytes(), filename=f"dnekit-plot{suffix}"),
            id=f"download_plot_{suffix[1:]}",
        )
