"""Every specimen of a study checked before the study starts.

The workflow reads every mesh of the sample sheet as `dnekit check` does, at once, before
any job, and asks for each specimen what the study would stumble on: a file that cannot be
read or measured (with `prepare.repair`, flipped faces are not a problem: they are turned
back), and what each registered experiment `requires` of it (two triangle-count levels at
or below its faces; one open piece for correspondence re-meshing). Then, by
`specimens.on_problem`, the study stops with every problem of every specimen in one
message (``stop``), or goes on without those specimens and lists them with their reasons
(``exclude``).

A check is kept in a cache (the file's path, size and modification time, and dnekit's
version): the workflow's every start, and each of its cluster jobs, re-reads only the
meshes that changed.
"""

from __future__ import annotations

import csv
import io
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pandas as pd

from ..errors import DnekitError
from ..inspection.check import CHECK_COLUMNS, check_file, metric_columns
from ..provenance import __version__
from ..writing import write_atomically

ON_PROBLEM = ("stop", "exclude")
# Specimens checked at once (the checks release the GIL in their sorts).
CHECK_THREADS = 2
KEY_COLUMNS = ("key_path", "key_size", "key_mtime_ns", "key_version")


class SpecimenProblems(DnekitError, ValueError):
    """Specimens the study cannot use, every one with its reasons."""


def _key(path: str) -> dict[str, str]:
    try:
        status = os.stat(path)
    except OSError:
        return {"key_path": path, "key_size": "", "key_mtime_ns": "", "key_version": __version__}
    return {
        "key_path": path,
        "key_size": str(status.st_size),
        "key_mtime_ns": str(status.st_mtime_ns),
        "key_version": __version__,
    }


def _read_cache(cache: Path | None) -> dict[tuple, dict]:
    if cache is None or not cache.is_file():
        return {}
    with open(cache, newline="", encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream, delimiter="\t"))
    return {
        tuple(row[k] for k in KEY_COLUMNS): row
        for row in rows
        if all(k in row for k in KEY_COLUMNS)
    }


def _write_cache(cache: Path, rows: list[dict]) -> None:
    buffer = io.StringIO()
    columns = list(KEY_COLUMNS) + list(CHECK_COLUMNS) + metric_columns()
    writer = csv.DictWriter(buffer, fieldnames=columns, delimiter="\t", lineterminator="\n")
    writer.writeheader()
    writer.writerows({column: row.get(column, "") for column in columns} for row in rows)
    payload = buffer.getvalue().encode("utf-8")
    if cache.is_file() and cache.read_bytes() == payload:
        return  # unchanged: keep its time
    cache.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(cache, payload)


def checked_files(paths: list[str], cache: Path | None = None) -> dict[str, dict]:
    """{path: check row} of every file, from the cache where the file has not changed."""
    known = _read_cache(cache)
    keys = {path: _key(path) for path in paths}
    rows = {path: known.get(tuple(keys[path][k] for k in KEY_COLUMNS)) for path in paths}
    missing = [path for path, row in rows.items() if row is None]
    with ThreadPoolExecutor(CHECK_THREADS) as pool:
        for path, row in zip(missing, pool.map(check_file, missing), strict=True):
            rows[path] = {**keys[path], **{k: str(v) for k, v in row.items()}}
    if cache is not None and missing:
        # Other files' checks stay (the study's own sample, checked by another step).
        others = [row for row in known.values() if row["key_path"] not in rows]
        _write_cache(cache, others + [rows[path] for path in sorted(rows)])
    return rows


def specimen_problems(check: dict, experiments: dict, repair: bool = False) -> list[str]:
    """What the study would stumble on in one specimen (see the module's text).

    `experiments` is {experiment name: its settings} for the experiments that run on it.
    """
    from .experiments import EXPERIMENTS

    if str(check.get("measurable")) != "1":
        problem = check.get("problem", "")
        repairable = str(check.get("orientable")) == "1" and check.get("vertices") not in ("", None)
        if not repairable:
            return [problem]
        if not repair:
            return [f"{problem} (or set prepare.repair: true to repair it within the study)"]
    problems = []
    for name, settings in experiments.items():
        requires = EXPERIMENTS[name].requires
        reason = requires(check, settings) if requires is not None else None
        if reason is not None:
            problems.append(f"{EXPERIMENTS[name].label}: {reason}")
    return problems


def check_specimens(
    specimens: pd.DataFrame,
    experiments_of,
    repair: bool = False,
    cache: Path | None = None,
) -> pd.DataFrame:
    """One row per specimen: specimen_id, path, every check column, and ``problems`` (its
    problems joined by " | ", empty where the study can use it).

    Parameters
    ----------
    specimens : the study's specimens (specimen_id, path, ...)
    experiments_of : specimen_id -> {experiment name: settings} of the experiments run on it
    repair : whether the study repairs each mesh first (`prepare.repair`)
    cache : the cache file, or None
    """
    rows = checked_files(sorted(set(specimens.path)), cache)
    out = []
    for specimen in specimens.itertuples(index=False):
        check = rows[specimen.path]
        problems = specimen_problems(check, experiments_of(specimen.specimen_id), repair)
        out.append(
            {
                "specimen_id": specimen.specimen_id,
                **{column: check.get(column, "") for column in CHECK_COLUMNS},
                **{column: check.get(column, "") for column in metric_columns()},
                "problems": " | ".join(problems),
            }
        )
    columns = ["specimen_id", *CHECK_COLUMNS, *metric_columns(), "problems"]
    table = pd.DataFrame(out, columns=columns)
    table["path"] = list(specimens.path)
    return table


def problems_message(checks: pd.DataFrame, where: str) -> str:
    """Every problem of every specimen, by specimen id, in one message."""
    bad = checks[checks.problems != ""]
    lines = [
        f"{where}: {len(bad)} of {len(checks)} specimens cannot be used (set "
        "specimens.on_problem: exclude to run the study without them):"
    ]
    for row in bad.itertuples(index=False):
        for problem in row.problems.split(" | "):
            lines.append(f"  {row.specimen_id} ({row.path}): {problem}")
    return "\n".join(lines)


def study_checks_table(
    checks: pd.DataFrame, excluded: pd.DataFrame, repairs: dict[str, str]
) -> pd.DataFrame:
    """results/specimen_checks.csv: every specimen of the study, those it uses first, then
    those it left out, with ``status`` (used, excluded), ``problems`` and ``repairs`` (what
    `prepare.repair` changed) before the check columns."""
    used = checks.assign(status="used")
    left = excluded.assign(status="excluded") if len(excluded) else excluded
    table = pd.concat([used, left], ignore_index=True)
    table["repairs"] = table.specimen_id.map(repairs).fillna("")
    first = ["specimen_id", "status", "problems", "repairs"]
    columns = first + [c for c in (*CHECK_COLUMNS, *metric_columns()) if c in table.columns]
    return table.reindex(columns=columns).fillna("")


def excluded_table(excluded: pd.DataFrame) -> pd.DataFrame:
    """results/excluded_specimens.csv: the specimens left out, their files and reasons."""
    columns = ["specimen_id", "path", "problems"]
    if len(excluded) == 0:
        return pd.DataFrame(columns=columns)
    return excluded.reindex(columns=columns).fillna("")
