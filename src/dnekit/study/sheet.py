"""Reading the study's sample sheet (config/specimens.tsv), every problem reported at once.

A sheet is tab-separated UTF-8 text with a header row. Its text reaches file names (the
specimen ids), Markdown tables, figure labels and the HTML report, so it is checked before
any job runs: ids are safe file names, distinct even where a file system ignores case;
text columns hold no control characters, no markup and nothing that Markdown tables or
matplotlib's mathematics would read (`< > | $ \\` and the backtick), and are of bounded
length; every row has as many fields as the header.
"""

from __future__ import annotations

import csv
import io
import os
import re
import stat
from pathlib import Path

import pandas as pd

from ..errors import DnekitError

DIETS = ("folivore", "frugivore", "hard-object", "insectivore")
UNKNOWN_DIET = "unknown"
REQUIRED = ("specimen_id", "path", "genus", "diet")
OPTIONAL = ("source", "notes")
# A second surface of the specimen: its enamel-dentine junction under the path's outer enamel
# surface (the enamel thickness, results/paired_surfaces.csv). Kept only where the sheet has it.
PAIRED = "edj_path"
TEXT_COLUMNS = ("genus", "diet", "source", "notes")
MAX_TEXT = 200
MAX_SHEET_BYTES = 16 * 2**20
ID_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
FORBIDDEN = re.compile(r"[\x00-\x1f\x7f<>|$\\`]")


class SampleSheetError(DnekitError, ValueError):
    """A sample sheet that cannot be used; the message lists every problem, line by line."""


def read_sample_sheet(path, files_must_exist: bool = True) -> pd.DataFrame:
    """The specimens of a sample sheet: specimen_id, path, genus, diet ('unknown' for an
    empty one), source ('real' for an empty one), notes. With `files_must_exist` False
    (the app, whose meshes come as uploads) the paths are names only, never looked up.

    Raises
    ------
    SampleSheetError
        Naming the sheet and every problem found, each with its line.

    Examples
    --------
    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> mesh = os.path.join(folder, "m.ply"); _ = open(mesh, "w").write("ply")
    >>> sheet = os.path.join(folder, "s.tsv")
    >>> row = f"m1\\t{mesh}\\tAteles\\t\\n"
    >>> _ = open(sheet, "w").write("specimen_id\\tpath\\tgenus\\tdiet\\n" + row)
    >>> read_sample_sheet(sheet)[["specimen_id", "diet", "source"]].values.tolist()
    [['m1', 'unknown', 'real']]
    """
    path = Path(path)
    rows, header = _rows(path)
    problems = [f"missing column {c}" for c in REQUIRED if c not in header]
    problems += [f"column {c} given twice" for c in sorted(set(header)) if header.count(c) > 1]
    if problems:
        raise SampleSheetError(f"{path}: invalid sample sheet: " + "; ".join(problems))
    records, seen = [], {}
    for line, fields in rows:
        where = f"line {line}"
        if len(fields) != len(header):
            problems.append(
                f"{where}: {len(fields)} fields where the header has "
                f"{len(header)} (a tab too many or too few?)"
            )
            continue
        record = dict(zip(header, fields, strict=True))
        specimen = record["specimen_id"]
        where = f"line {line} ({specimen or 'no id'})"
        problems += [f"{where}: {problem}" for problem in _problems(record, files_must_exist)]
        folded = specimen.casefold()
        if specimen and folded in seen:
            problems.append(
                f"{where}: duplicate specimen_id {specimen}"
                + ("" if seen[folded] == specimen else f" (as {seen[folded]}, but for case)")
            )
        seen.setdefault(folded, specimen)
        records.append(record)
    if problems:
        raise SampleSheetError(f"{path}: invalid sample sheet:\n" + "\n".join(problems))
    table = pd.DataFrame(records, columns=header)
    for column in OPTIONAL:
        if column not in table.columns:
            table[column] = ""
    table["diet"] = table["diet"].replace("", UNKNOWN_DIET)
    table["source"] = table["source"].replace("", "real")
    columns = ["specimen_id", "path", "genus", "diet", "source", "notes"]
    return table[columns + ([PAIRED] if PAIRED in header else [])]


def _rows(path: Path) -> tuple[list[tuple[int, list[str]]], list[str]]:
    """(line number, fields) of every non-blank row, and the header's fields."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise SampleSheetError(f"{path}: no such sample sheet") from None
    if not stat.S_ISREG(mode):
        raise SampleSheetError(f"{path}: the sample sheet is not a regular file")
    if os.path.getsize(path) > MAX_SHEET_BYTES:
        raise SampleSheetError(
            f"{path}: the sample sheet is larger than {MAX_SHEET_BYTES // 2**20} MB"
        )
    data = path.read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise SampleSheetError(
            f"{path}: the sample sheet is not UTF-8 (byte 0x{data[error.start]:02x} at offset "
            f"{error.start}); save it as UTF-8"
        ) from None
    lines = list(csv.reader(io.StringIO(text, newline=""), delimiter="\t", quoting=csv.QUOTE_NONE))
    numbered = [
        (number, [field.removesuffix("\r") for field in fields])
        for number, fields in enumerate(lines, start=1)
        if any(field.strip() for field in fields)
    ]
    if not numbered:
        raise SampleSheetError(f"{path}: the sample sheet is empty")
    (_, header), rows = numbered[0], numbered[1:]
    return rows, [name.strip() for name in header]


def _problems(record: dict, files_must_exist: bool = True) -> list[str]:
    problems = []
    specimen = record["specimen_id"]
    if not specimen:
        problems.append("empty specimen_id")
    elif not ID_PATTERN.fullmatch(specimen) or specimen in (".", ".."):
        problems.append(
            f"specimen_id {specimen!r} is not a safe file name (letters, digits, "
            "'_', '.', '-'; starting with a letter or digit; at most 100)"
        )
    if not record["path"]:
        problems.append("empty path")
    elif files_must_exist and not Path(record["path"]).is_file():
        problems.append(f"no such file {record['path']}")
    paired = record.get(PAIRED, "")
    if paired and files_must_exist and not Path(paired).is_file():
        problems.append(f"no such file {paired} ({PAIRED})")
    if paired and paired == record["path"]:
        problems.append(f"{PAIRED} is the path itself: a second surface is another file")
    if not record["genus"]:
        problems.append("empty genus")
    for column in TEXT_COLUMNS:
        value = record.get(column, "")
        if len(value) > MAX_TEXT:
            problems.append(f"{column} is longer than {MAX_TEXT} characters")
        if FORBIDDEN.search(value):
            problems.append(
                f"{column} {value[:40]!r} holds a control character or one of "
                "< > | $ \\ ` (markup the report, tables or figures would read)"
            )
    if record["diet"] not in (*DIETS, "", UNKNOWN_DIET):
        problems.append(
            f"unknown diet {record['diet']!r} (one of {', '.join(DIETS)}; "
            "empty or 'unknown' for a specimen to classify)"
        )
    return problems


def read_specimen_table(path) -> pd.DataFrame:
    """The workflow's own table of the study's specimens (results/specimens.tsv, written
    from checked sheets): every column as text, empty cells empty."""
    return pd.read_csv(path, sep="\t", dtype=str, keep_default_na=False)
