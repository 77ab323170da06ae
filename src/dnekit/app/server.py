"""What one session of `dnekit app` does: the files added, measured, shown, plotted and
downloaded. Each part registers its own reactive handlers on the session (`dnekit.app.files`,
`dnekit.app.look`, and here the measurement, the settings and the exports); none of them
reads a mesh (the workers do, `dnekit.app.jobs`), and none takes a value of the page as a
path: files are those the session's upload manager received (`dnekit.app.uploads`), the
selects' values must be among the choices the server offered, and every file the session
writes is named by the server under its own folder (`dnekit.app.session.Session.path`).
"""

from __future__ import annotations

import json

from ..errors import ParameterError
from ..metrics.registry import METRICS
from . import runs as app_runs
from .files import (
    SMALL_FILE_BYTES,
    add_files,
    files_table,
    measured_groups,
    refusal_row,
    take_checks,
    typed_group,
)
from .look import look, plot_by_group, take_look
from .page import families, family_id
from .paired import paired_section
from .phylogeny import phylogeny
from .session import POLL_SECONDS, Session, finished
from .uploads import Refused, clean_name


def server_for(context):
    """The app's server function: every session's state and handlers."""

    def server(input, output, session):
        state = Session(context, session)
        add_files(state, input)
        measure(state, input, output)
        show(state, input, output)
        keep_settings(state, input)
        look(state, input, output)
        export(state, input, output)
        plot_by_group(state, input, output)
        phylogeny(state, input, output)
        paired_section(state, input, output)
        poll(state)

    return server


def poll(state: Session) -> None:
    """The jobs' outcomes taken as they finish, and the uploads refused on the way.

    One timer polls the session while something is under way, and nothing else invalidates
    the effect that holds it: anything started bumps `tick`, which only wakes the poller
    (`polling`). (Shiny prints a CancelledError's traceback when a context whose timer has
    fired is invalidated by something else while the timer waits for the reactive lock.)"""
    from shiny import reactive

    @reactive.effect
    def _wake():
        state.tick.get()  # anything started (a check, a run, a Show, an upload, a job)
        with reactive.isolate():
            state.polling.set(True)  # no change, and so no invalidation, while polling

    @reactive.effect
    def _poll():
        if not state.polling.get():
            return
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
            finished_jobs = {job for job in state.watched if job.done()}
            state.watched -= finished_jobs  # the phylogeny's and the plot's, drawn on a bump
            changed = changed or bool(finished_jobs)
            running = current is not None and bool(current.pending)
            busy = state.checking or running or state.look.get("jobs") or state.uploads.busy()
            busy = bool(busy or state.watched)
            if changed:
                state.bump()
            if not busy:
                state.polling.set(False)  # reruns this effect once, which returns at once
        # Nothing is sent to an idle page: it is polled only while something is under way.
        if busy:
            reactive.invalidate_later(POLL_SECONDS)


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
            cut_plane=str(input.cut_plane()),
            cut_keep=input.cut_keep(),
            crop_by=input.crop_by(),
            crop_keep=input.crop_keep(),
            crop_threshold=crop_threshold(input),
            thickness_method=input.thickness_method(),
            max_file_mb=state.context.file_limit_mb(),
            max_session_mb=max(saved.max_session_mb, state.context.file_limit_mb()),
        ).checked()
    except (TypeError, ValueError, OverflowError) as error:
        raise ParameterError(f"a choice the page sent is not one offered ({error})") from None


def crop_threshold(input) -> float:
    """The crop's threshold; an empty field is a crop's error only (otherwise unused)."""
    value = input.crop_threshold()
    if value is None or value == "":
        if input.prepare() == "crop":
            raise ParameterError("a crop needs its threshold (a number)")
        return app_runs.AppSettings.crop_threshold
    return float(value)


def measure(state: Session, input, output) -> None:
    from shiny import reactive, ui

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
        state.run.set(state.new_run(settings))
        state.bump()

    @reactive.effect
    @reactive.event(input.cancel)
    def _cancel():
        current = state.run.get()
        if current is not None and current.pending:
            current.cancel()
        state.context.workers.cancel(state.look.pop("jobs", {}).values())
        state.bump()


def show(state: Session, input, output) -> None:
    """What the page shows of the session: its messages, its files, the progress, the
    files that failed and the results."""
    from shiny import render, ui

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
        done, total = current.measured(), len(current.names)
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
        from .tables import shown_table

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
    ui.update_text("cut_plane", value=settings.cut_plane)
    ui.update_select("cut_keep", selected=settings.cut_keep)
    ui.update_select("crop_by", selected=settings.crop_by)
    ui.update_select("crop_keep", selected=settings.crop_keep)
    ui.update_numeric("crop_threshold", value=settings.crop_threshold)
    ui.update_select("thickness_method", selected=settings.thickness_method)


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


def export(state: Session, input, output) -> None:
    from shiny import render

    from ..commands import batch
    from .tables import xlsx_bytes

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
            pairs=current.pairs,
            thickness_failures=current.thickness_failures(),
        )
        yield batch.record_bytes(record)
