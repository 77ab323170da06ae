"""`dnekit app`: every metric of the registry in the browser, for those who do not program.

A local Shiny application (docs/app.md says why Shiny): it listens on 127.0.0.1 only, serves
every asset from the installed packages and asks nothing of the internet. Meshes are added
from the page (each checked as it arrives: `dnekit.check`), measured in worker processes by
the batch layer (`dnekit.app_runs.measure_file`; a bad file is listed with its reason and the
others carry on), and the table, the run record and the settings are downloaded from it. The
settings are kept in a file (`app_runs.default_settings_file`) for the next run.
"""

from __future__ import annotations

import io
import json
import multiprocessing
import shutil
import tempfile
from dataclasses import asdict
from pathlib import Path
from urllib.parse import quote

from . import app_runs
from .distances import DISTANCES
from .metrics import METRICS
from .presets import MAP_LAYERS, ORIENTATIONS, SMOOTHING_METHODS

MESH_SUFFIXES = (".ply", ".obj", ".stl", ".off")
POLL_SECONDS = 0.2
CHECK_SHOWN = ("file", "measurable", "problem", "warnings", "vertices", "faces", "unit_guess")


def _families() -> dict[str, list[str]]:
    """{family: its metrics}, in the registry's order."""
    families: dict[str, list[str]] = {}
    for metric in METRICS.values():
        families.setdefault(metric.family, []).append(metric.name)
    return families


def _family_id(family: str) -> str:
    return "metrics_" + "".join(c if c.isalnum() else "_" for c in family)


def page(settings: app_runs.AppSettings):
    """The page: the choices in the sidebar (from the registry and presets), the files, the
    progress, the results and their downloads in the main part."""
    from shiny import ui

    choices = [
        ui.input_checkbox_group(
            _family_id(family),
            family,
            {name: f"{name}: {METRICS[name].summary}" for name in names},
            selected=[name for name in names if name in settings.metrics],
        )
        for family, names in _families().items()
    ]
    sidebar = ui.sidebar(
        ui.input_file("meshes", "Add meshes", multiple=True, accept=list(MESH_SUFFIXES)),
        ui.input_file("mesh_folder", "Add a folder of meshes", multiple=True),
        # The browser picks a whole folder for this input (its meshes are kept, the rest
        # named and left out).
        ui.tags.script(
            "document.getElementById('mesh_folder').setAttribute('webkitdirectory', '');"
        ),
        ui.input_action_button("all_metrics", "Every metric"),
        *choices,
        ui.input_select(
            "convention", "Convention", app_runs.CONVENTIONS, selected=settings.convention
        ),
        ui.input_text(
            "bandwidths", "ariaDNE bandwidths", " ".join(f"{b:g}" for b in settings.bandwidths)
        ),
        ui.input_select("distance", "ariaDNE distance", DISTANCES, selected=settings.distance),
        ui.input_select("orient", "Orientation", ORIENTATIONS, selected=settings.orient),
        ui.input_select(
            "prepare",
            "Before measuring",
            {"none": "nothing", "decimate": "decimate (MeshLab's quadric)", "smooth": "smooth"},
            selected=settings.prepare,
        ),
        ui.input_numeric("prepare_faces", "decimate to faces", settings.prepare_faces, min=4),
        ui.input_select(
            "smooth_method", "smoothing", SMOOTHING_METHODS, selected=settings.smooth_method
        ),
        ui.input_numeric(
            "smooth_iterations", "smoothing iterations", settings.smooth_iterations, min=1
        ),
        ui.input_action_button("run", "Measure", class_="btn-primary"),
        ui.input_action_button("cancel", "Cancel"),
        ui.input_action_button("save_settings", "Save settings"),
        ui.input_action_button("load_settings", "Load saved settings"),
        ui.input_file("record", "Settings from a run record", accept=[".json"]),
        width=380,
    )
    return ui.page_sidebar(
        sidebar,
        ui.output_ui("message"),
        ui.h4("Files"),
        ui.output_data_frame("files"),
        ui.h4("Results"),
        ui.output_text("progress"),
        ui.output_ui("failures"),
        ui.output_data_frame("results"),
        ui.div(
            ui.download_button("download_csv", "Table (CSV)"),
            ui.download_button("download_xlsx", "Table (XLSX)"),
            ui.download_button("download_record", "Run record (JSON)"),
            class_="d-flex gap-2",
        ),
        ui.h4("Look: what each metric counted"),
        ui.div(
            ui.input_select("look_file", "Specimen", []),
            ui.input_select("map_layer", "Map", MAP_LAYERS),
            ui.input_action_button("look", "Show"),
            class_="d-flex gap-3 align-items-end",
        ),
        ui.output_ui("view"),
        ui.output_image("map_image", height="auto"),
        ui.div(
            ui.download_button("download_map_png", "Map (PNG)"),
            ui.download_button("download_map_svg", "Map (SVG)"),
            ui.download_button("download_map_pdf", "Map (PDF)"),
            class_="d-flex gap-2",
        ),
        title="dnekit",
    )


def _background() -> None:
    """A worker gives way to the page's own process: a click during a run is answered at
    once even when the workers hold every core."""
    import os

    os.nice(10)


class _Run:
    """One measurement of the added files in a pool of worker processes."""

    def __init__(self, folder: Path, names: list[str], settings: app_runs.AppSettings):
        self.names, self.settings = list(names), settings
        workers = max(1, min(len(names), multiprocessing.cpu_count()))
        self.pool = multiprocessing.get_context("spawn").Pool(workers, _background)
        self.pending = {
            name: self.pool.apply_async(
                app_runs.measure_file, (str(folder), name, asdict(settings))
            )
            for name in names
        }
        self.outcomes: dict[str, tuple] = {}
        self.cancelled = False

    def collect(self) -> bool:
        """Take the finished files' outcomes; True when every file is done."""
        for name, result in list(self.pending.items()):
            if result.ready():
                try:
                    self.outcomes[name] = result.get()
                except Exception as error:  # a worker that died: its file's reason
                    self.outcomes[name] = ("error", f"{name}: {error}", [])
                del self.pending[name]
        if not self.pending:
            self.pool.close()
        return not self.pending

    def cancel(self) -> None:
        self.pool.terminate()
        for name in self.pending:
            self.outcomes[name] = ("error", f"{name}: cancelled", [])
        self.pending, self.cancelled = {}, True

    def rows(self) -> list[dict]:
        return [self.outcomes[n][1] for n in self.names if self.outcomes.get(n, ("",))[0] == "ok"]

    def failures(self) -> dict[str, str]:
        return {n: o[1] for n in self.names if (o := self.outcomes.get(n)) and o[0] == "error"}


def status(current: _Run | None, name: str) -> str:
    """A file's state in the current run: measuring, measured, or its reason."""
    if current is None or name not in current.names:
        return "not measured yet" if current is None else "added after the run"
    outcome = current.outcomes.get(name)
    if outcome is None:
        return "measuring"
    return "measured" if outcome[0] == "ok" else outcome[1]


def server_for(settings_file: Path, max_file_mb: float | None, root: Path):
    """The app's server function, keeping its settings in `settings_file` and each
    session's files in a folder of its own under `root` (served at /sessions, for the
    3D views)."""
    from shiny import reactive, render, ui

    from . import batch
    from .check import check_file

    def server(input, output, session):
        folder = Path(tempfile.mkdtemp(dir=root))
        added = reactive.value([])  # file names, in the order they were added
        checks = reactive.value({})
        run = reactive.value(None)
        tick = reactive.value(0)
        note = reactive.value("")
        saves = reactive.value(0)

        def _ended():
            # A page closed during a run: its workers stop, and its files go.
            current = ended_run.get("run")
            if current is not None and current.pending:
                current.cancel()
            shutil.rmtree(folder, ignore_errors=True)

        ended_run = {}  # the session's run, for _ended (reactive values are not read there)
        session.on_ended(_ended)

        def limit_mb() -> float:
            return (
                max_file_mb
                if max_file_mb is not None
                else app_runs.load_settings(settings_file).max_file_mb
            )

        @reactive.effect
        @reactive.event(input.meshes)
        def _add_files():
            _add(input.meshes() or [])

        @reactive.effect
        @reactive.event(input.mesh_folder)
        def _add_folder():
            _add(input.mesh_folder() or [])

        def _add(infos):
            names, found = list(added.get()), dict(checks.get())
            for info in infos:
                name = Path(info["name"]).name
                if Path(name).suffix.lower() not in MESH_SUFFIXES:
                    found[name] = {
                        "file": name,
                        "measurable": "no",
                        "problem": "not a PLY, OBJ, STL or OFF file",
                    }
                    continue
                if info["size"] > limit_mb() * 1e6:
                    found[name] = {
                        "file": name,
                        "measurable": "no",
                        "problem": f"larger than {limit_mb():g} MB",
                    }
                    continue
                shutil.copyfile(info["datapath"], folder / name)
                row = check_file(folder / name)
                row["file"] = name
                found[name] = row
                if name not in names:
                    names.append(name)
            added.set(names)
            checks.set(found)

        def chosen_settings() -> app_runs.AppSettings:
            metrics = [m for family in _families() for m in (input[_family_id(family)]() or ())]
            try:
                bandwidths = tuple(
                    float(word) for word in input.bandwidths().replace(",", " ").split()
                )
            except ValueError:
                raise app_runs.ParameterError("bandwidths must be numbers") from None
            return app_runs.AppSettings(
                metrics=tuple(m for m in METRICS if m in metrics),
                convention=input.convention(),
                bandwidths=bandwidths,
                distance=input.distance(),
                orient=input.orient(),
                prepare=input.prepare(),
                prepare_faces=int(input.prepare_faces() or 0),
                smooth_method=input.smooth_method(),
                smooth_iterations=int(input.smooth_iterations() or 0),
                max_file_mb=limit_mb(),
            ).checked()

        @reactive.effect
        @reactive.event(input.all_metrics)
        def _every_metric():
            for family, names in _families().items():
                ui.update_checkbox_group(_family_id(family), selected=names)

        @reactive.effect
        @reactive.event(input.run)
        def _start():
            current = run.get()
            if current is not None and current.pending:
                return
            try:
                settings = chosen_settings()
            except app_runs.ParameterError as error:
                note.set(f"Not measured: {error}")
                return
            if not added.get():
                note.set("Add meshes first.")
                return
            note.set("")
            run.set(started := _Run(folder, added.get(), settings))
            ended_run["run"] = started

        @reactive.effect
        @reactive.event(input.cancel)
        def _cancel():
            current = run.get()
            if current is not None and current.pending:
                current.cancel()
                tick.set(tick.get() + 1)

        @reactive.effect
        def _poll():
            current = run.get()
            if current is None or not current.pending:
                return
            reactive.invalidate_later(POLL_SECONDS)
            before = len(current.outcomes)
            current.collect()
            if len(current.outcomes) != before:
                tick.set(tick.get() + 1)

        def _apply(settings: app_runs.AppSettings) -> None:
            for family, names in _families().items():
                ui.update_checkbox_group(
                    _family_id(family), selected=[n for n in names if n in settings.metrics]
                )
            ui.update_select("convention", selected=settings.convention)
            ui.update_text("bandwidths", value=" ".join(f"{b:g}" for b in settings.bandwidths))
            ui.update_select("distance", selected=settings.distance)
            ui.update_select("orient", selected=settings.orient)
            ui.update_select("prepare", selected=settings.prepare)
            ui.update_numeric("prepare_faces", value=settings.prepare_faces)
            ui.update_select("smooth_method", selected=settings.smooth_method)
            ui.update_numeric("smooth_iterations", value=settings.smooth_iterations)

        @reactive.effect
        @reactive.event(input.save_settings)
        def _save():
            try:
                app_runs.save_settings(chosen_settings(), settings_file)
                saves.set(saves.get() + 1)
                note.set(f"Settings saved to {settings_file} (save {saves.get()} of this visit).")
            except (app_runs.ParameterError, OSError) as error:
                note.set(f"Settings not saved: {error}")

        @reactive.effect
        @reactive.event(input.load_settings)
        def _load():
            try:
                _apply(app_runs.load_settings(settings_file))
                note.set(f"Settings loaded from {settings_file}.")
            except app_runs.ParameterError as error:
                note.set(f"Settings not loaded: {error}")

        @reactive.effect
        @reactive.event(input.record)
        def _from_record():
            info = (input.record() or [None])[0]
            if info is None:
                return
            try:
                _apply(app_runs.settings_from(json.loads(Path(info["datapath"]).read_text())))
                note.set(f"Settings taken from the run record {info['name']}.")
            except (ValueError, TypeError, app_runs.ParameterError) as error:
                note.set(f"Not a run record of dnekit: {error}")

        @render.ui
        def message():
            said = note.get()
            return ui.div(
                said, id="app-message", class_="text-danger" if said.startswith("Not") else ""
            )

        @render.data_frame
        def files():
            import pandas as pd

            found = checks.get()
            tick.get()
            current = run.get()
            kept = added.get()
            table = pd.DataFrame(
                [
                    {
                        **{c: found[n].get(c, "") for c in CHECK_SHOWN},
                        "status": status(current, n) if n in kept else "left out",
                    }
                    for n in found
                ]
            )
            columns = [*CHECK_SHOWN, "status"]
            return render.DataGrid(table if len(table) else pd.DataFrame(columns=columns))

        @render.text
        def progress():
            tick.get()
            current = run.get()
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
            tick.get()
            current = run.get()
            if current is None or not current.failures():
                return ui.div()
            items = [ui.tags.li(reason, class_="failure") for reason in current.failures().values()]
            return ui.div(ui.tags.strong("Not measured:"), ui.tags.ul(*items), id="failures")

        @render.data_frame
        def results():
            import pandas as pd

            tick.get()
            current = run.get()
            rows = current.rows() if current is not None and not current.pending else []
            if not rows:
                return render.DataGrid(pd.DataFrame(columns=["file"]))
            table = pd.read_csv(io.BytesIO(batch.csv_bytes(rows)), dtype=str, keep_default_na=False)
            return render.DataGrid(table, filters=True)

        @reactive.effect
        def _measured_choices():
            tick.get()
            current = run.get()
            names = [row["file"] for row in current.rows()] if current is not None else []
            ui.update_select("look_file", choices=names)

        shown = reactive.value(None)  # (file, layer) of the view and map on the page

        def looked_settings() -> app_runs.AppSettings:
            current = run.get()
            return current.settings if current is not None else chosen_settings()

        def drawn_map(name: str, layer: str, suffix: str, dpi: int) -> Path:
            from .formats import load_mesh
            from .maps import map_of

            settings = looked_settings()
            target = folder / "maps" / f"{name}.{layer}.{dpi}{suffix}"
            if not target.is_file():
                target.parent.mkdir(parents=True, exist_ok=True)
                map_of(
                    load_mesh(folder / name),
                    layer,
                    target,
                    settings.orient,
                    settings.bandwidths[0],
                    settings.distance,
                    batch.available_cores(),
                    dpi=dpi,
                )
            return target

        @reactive.effect
        @reactive.event(input.look)
        def _look():
            from .formats import load_mesh
            from .view import energy_figure, write_page

            name, layer = input.look_file(), input.map_layer()
            if not name:
                note.set("Not shown: measure the files first, then choose one.")
                return
            settings = looked_settings()
            page_path = folder / "views" / f"{name}.html"
            figure, _ = energy_figure(
                load_mesh(folder / name),
                settings.bandwidths[0],
                settings.distance,
                workers=batch.available_cores(),
            )
            page_path.parent.mkdir(parents=True, exist_ok=True)
            write_page(figure, page_path, "shared")
            drawn_map(name, layer, ".png", 100)
            shown.set((name, layer))

        @render.ui
        def view():
            if shown.get() is None:
                return ui.div()
            name, _ = shown.get()
            source = f"sessions/{folder.name}/views/{quote(name)}.html"
            return ui.tags.iframe(src=source, id="view-frame", width="100%", height="640")

        @render.image
        def map_image():
            if shown.get() is None:
                return None
            name, layer = shown.get()
            return {"src": str(drawn_map(name, layer, ".png", 100)), "width": "720px"}

        def map_download(suffix: str):
            def bytes_of():
                if shown.get() is None:
                    raise app_runs.ParameterError("choose a specimen and a map first")
                name, layer = shown.get()
                yield drawn_map(name, layer, suffix, 300).read_bytes()

            return bytes_of

        for suffix in (".png", ".svg", ".pdf"):
            output(
                render.download(
                    map_download(suffix),
                    filename=lambda suffix=suffix: (
                        f"{Path(shown.get()[0]).name}.{shown.get()[1]}{suffix}"
                    ),
                ),
                id=f"download_map_{suffix[1:]}",
            )

        def finished() -> _Run:
            current = run.get()
            if current is None or current.pending or not current.rows():
                raise app_runs.ParameterError("nothing measured yet")
            return current

        @render.download(filename="dnekit-metrics.csv")
        def download_csv():
            yield batch.csv_bytes(finished().rows())

        @render.download(filename="dnekit-metrics.xlsx")
        def download_xlsx():
            import pandas as pd

            text = batch.csv_bytes(finished().rows())
            table = pd.read_csv(io.BytesIO(text), dtype=str, keep_default_na=False)
            buffer = io.BytesIO()
            table.to_excel(buffer, index=False, sheet_name="dnekit metrics")
            yield buffer.getvalue()

        @render.download(filename="dnekit-run-record.json")
        def download_record():
            current = finished()
            record = app_runs.run_record(
                current.settings, folder, current.names, current.failures()
            )
            yield batch.record_bytes(record)

    return server


def make_app(settings_file: Path | None = None, max_file_mb: float | None = None):
    """The Shiny application, its settings kept in `settings_file`; the sessions' files in a
    temporary folder removed when the app ends."""
    import atexit

    from shiny import App

    settings_file = Path(settings_file or app_runs.default_settings_file())
    root = Path(tempfile.mkdtemp(prefix="dnekit-app-"))
    atexit.register(shutil.rmtree, root, ignore_errors=True)
    return App(
        page(app_runs.load_settings(settings_file)),
        server_for(settings_file, max_file_mb, root),
        static_assets={"/sessions": root},
    )


def serve(port: int, open_browser: bool, settings_file=None, max_file_mb=None) -> None:
    """Run the app on 127.0.0.1 only, until interrupted."""
    import shiny

    shiny.run_app(
        make_app(settings_file, max_file_mb),
        host="127.0.0.1",
        port=port,
        launch_browser=open_browser,
        dev_mode=False,
        log_level="warning",
    )
