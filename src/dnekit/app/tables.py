"""The app's tables as the page shows them and as they are downloaded: the results to a
chosen number of significant digits with the long columns hidden on request (the exports
keep every digit), and the XLSX workbook with numbers as numbers and no text a spreadsheet
would run (`dnekit.commands.batch.safe_text`)."""

from __future__ import annotations

import io
import math

from ..commands.batch import Rows, as_number, safe_text

LONG_TEXT = 40  # a column with a longer cell is hidden unless the long columns are shown
ALWAYS_LONG = ("rotation", "warnings")


def shown_value(value, digits: int) -> str:
    """A cell as the page shows it: a number to `digits` significant digits."""
    number = as_number(value)
    if number is None or isinstance(number, int):
        return "" if value is None else str(value)
    return f"{number:.{digits}g}" if math.isfinite(number) else str(value)


def long_columns(rows: Rows) -> list[str]:
    columns = list(rows[0]) if rows else []
    return [
        c
        for c in columns
        if c in ALWAYS_LONG or any(len(str(row.get(c, ""))) > LONG_TEXT for row in rows)
    ]


def shown_table(rows: Rows, digits: int, show_long: bool, groups: dict[str, str] | None = None):
    """The results as the page's grid shows them (a DataFrame of text)."""
    import pandas as pd

    if not rows:
        return pd.DataFrame(columns=["file"])
    hidden = set() if show_long else set(long_columns(rows))
    columns = [c for c in rows[0] if c not in hidden and c != "file"]
    records = []
    for row in rows:
        shown = {"file": str(row["file"])}
        if groups:
            shown["group"] = groups.get(str(row["file"]), "")
        shown.update({c: shown_value(row.get(c), digits) for c in columns})
        records.append(shown)
    return pd.DataFrame(records)


def numeric_columns(rows: Rows) -> list[str]:
    """The columns whose every filled cell is a number: what can be plotted by group."""
    if not rows:
        return []
    found = []
    for column in rows[0]:
        filled = [row.get(column) for row in rows if row.get(column) not in ("", None)]
        if filled and all(as_number(cell) is not None for cell in filled):
            found.append(column)
    return found


def xlsx_bytes(rows: Rows, sheet: str = "dnekit metrics") -> bytes:
    """The rows as a workbook: numbers as numeric cells (to 16 significant digits, as
    openpyxl writes them and spreadsheets keep them; an empty cell for NaN, which a
    spreadsheet has no number for), text as text cells, never a formula."""
    from openpyxl import Workbook

    book = Workbook(write_only=True)
    table = book.create_sheet(sheet)
    columns = list(rows[0])
    table.append([safe_text(c) for c in columns])
    for row in rows:
        table.append([_xlsx_cell(row.get(c)) for c in columns])
    buffer = io.BytesIO()
    book.save(buffer)
    return buffer.getvalue()


def _xlsx_cell(value):
    number = as_number(value)
    if number is not None:
        return number if math.isfinite(number) else None
    if value is None:
        return None
    text = safe_text(str(value))
    # openpyxl reads a text that begins with "=" as a formula; safe_text never leaves one.
    assert not text.startswith("="), text
    return text
