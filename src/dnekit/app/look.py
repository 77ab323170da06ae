"""Looking at a measured file in `dnekit app` (its 3D view and maps) and a metric by group:
jobs of the workers, chosen among what the server offered."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from ..errors import ParameterError
from ..presets import PAIRED_LAYERS
from . import jobs as app_jobs
from . import runs as app_runs
from .files import measured_groups
from .session import Session, fitted_filename, outcome_of


def offered_files(state: Session) -> dict[str, str]:
    """The measured files the Specimen select offers: {measured name: stored name}."""
    current = state.run.get()
    if current is None or current.pending:
        return {}
    by_measured = {app_runs.measured_name(current.settings, n): n for n in current.names}
    return {str(row["file"]): by_measured[str(row["file"])] for row in current.rows()}


def look(state: Session, input, output) -> None:
    from shiny import reactive, render, ui

    from .page import LOOK_OFFERED

    offer_choices(state, "look_file", lambda: list(offered_files(state)))

    @reactive.effect
    @reactive.event(input.look)
    def _look():
        offered = offered_files(state)
        name, layer = input.look_file(), input.map_layer()
        if not offered:
            state.say("Not shown: measure the files first, then choose one.")
            return
        if name not in offered or layer not in LOOK_OFFERED:
            state.say("Not shown: choose a specimen and a map among those offered.")
            return
        if layer in PAIRED_LAYERS and junction_of(state, offered[name]) is None:
            state.say(
                f"Not shown: the {layer} map is of a file measured with its enamel-dentine "
                "junction (its edj cell in the files' table, or the sample sheet's edj_path)."
            )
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
    """The key of a measured file's derived files: its own, with a mark for a prepared copy,
    and the run's number (another run's settings, preparation or pair draw other maps)."""
    return state.keys[stored] + ("p" if measured != stored else "") + f"-r{state.runs}"


def junction_of(state: Session, stored: str) -> str | None:
    """The measured enamel-dentine junction of a file of the current run, or None."""
    current = state.run.get()
    found = dict(current.pairs).get(stored) if current is not None else None
    return None if found is None else app_runs.measured_name(current.settings, found)


def start_look(state: Session, measured: str, stored: str, layer: str) -> None:
    """The view, then the map, of one measured file: jobs of the workers, one after the
    other (the map reads the view's decimated copy of a large mesh rather than make its own)."""
    workers, settings = state.context.workers, asdict(state.run.get().settings)
    workers.cancel(state.look.get("jobs", {}).values())
    key = measured_key(state, measured, stored)
    state.look = {"name": measured, "stored": stored, "layer": layer, "key": key}
    state.look["settings"], state.look["edj"] = settings, junction_of(state, stored)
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
        look["edj"] if look["layer"] in PAIRED_LAYERS else None,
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


def plot_by_group(state: Session, input, output) -> None:
    from shiny import reactive, render

    from .jobs import PLOT_KINDS
    from .tables import numeric_columns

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
        from ..commands.batch import as_number

        values = []
        for row in current.rows():
            number = as_number(row.get(metric))  # an empty cell (not measured) is NaN
            values.append(
                (
                    groups.get(str(row["file"])) or "(no group)",
                    float("nan") if number is None else float(number),
                )
            )
        return values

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
            state.watched.add(drawn["job"])
        except ParameterError as error:
            state.say(f"Not plotted: {error}")
        state.bump()

    @render.image
    def group_plot():
        state.tick.get()
        future = drawn.get("job")
        if future is None:
            return None
        if not future.done():  # drawn again when the poll sees the job end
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
