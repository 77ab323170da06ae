"""The enamel thickness of paired files in `dnekit app`: an outer enamel surface and its
enamel-dentine junction, paired in the files' table (the junction's name typed in the OES's
edj cell) or by a sample sheet's `edj_path`; measured as `dnekit thickness` measures them
(doolkit's oedist) once both files are (`dnekit.app.session.Run`), shown as a table and
downloaded as the recorded `dnekit thickness` command writes it."""

from __future__ import annotations

from . import runs as app_runs
from .session import Session, finished


def progress_of(state: Session) -> str:
    current = state.run.get()
    pairs = state.pairs.get() if current is None else dict(current.pairs)
    if not pairs:
        return (
            "No pairs: type the name of a file's enamel-dentine junction in its edj cell, "
            "or add a sample sheet with an edj_path column."
        )
    if current is None:
        return f"{len(pairs)} pairs, measured with the files."
    done = len(current.thickness_rows()) + len(current.thickness_failures())
    if current.pending or current.waiting:
        return f"Measuring the enamel thickness: {done} of {len(pairs)} pairs done."
    failed = "".join(f" {why}" for why in current.thickness_failures().values())
    return f"Enamel thickness of {len(current.thickness_rows())} of {len(pairs)} pairs.{failed}"


def table_of(state: Session, digits: int):
    """The measured pairs' rows, numbers to `digits` significant digits."""
    import pandas as pd

    current = state.run.get()
    if current is None or current.pending or not current.thickness_rows():
        return pd.DataFrame()
    table = pd.DataFrame(current.thickness_rows())
    for column in table.columns[table.columns.str.startswith("thickness_")]:
        table[column] = [f"{float(v):.{digits}g}" if v != "" else "" for v in table[column]]
    return table


def csv_of(state: Session) -> bytes:
    """What the recorded `dnekit thickness` command writes (`app_runs.THICKNESS_TABLE`)."""
    from ..commands import batch
    from ..errors import ParameterError

    rows = finished(state).thickness_rows()
    if not rows:
        raise ParameterError("no pair measured")
    return batch.csv_bytes(batch.spreadsheet_safe(rows))


def paired_section(state: Session, input, output) -> None:
    from shiny import render

    @render.text
    def thickness_progress():
        state.tick.get()
        return progress_of(state)

    @render.data_frame
    def thickness():
        state.tick.get()
        try:
            digits = min(17, max(1, int(input.digits() or 6)))
        except (TypeError, ValueError):
            digits = 6
        return render.DataGrid(table_of(state, digits))

    @render.download(filename=app_runs.THICKNESS_TABLE)
    def download_thickness_csv():
        yield csv_of(state)
