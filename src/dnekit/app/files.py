"""The files of a session of `dnekit app`: added from the uploads the session received
(each moved to a name of the server's and checked in a worker), refused with their reasons,
and given groups (typed, or from a sample sheet)."""

from __future__ import annotations

from pathlib import Path

from ..errors import DnekitError, ParameterError
from . import jobs as app_jobs
from . import runs as app_runs
from .page import GROUP_COLUMNS, MESH_SUFFIXES
from .session import Run, Session, outcome_of, status
from .uploads import Refused, clean_name, clean_or_given, stored_name

CHECK_SHOWN = ("file", "group", "edj", "measurable", "problem", "warnings", "vertices", "faces")
SMALL_FILE_BYTES = 1_000_000  # a run record or a sample sheet is read by the server itself
MAX_GROUP_TEXT = 100


def refusal_row(reason: str) -> dict:
    name, _, why = reason.partition(": ")
    return {"file": name, "measurable": 0, "problem": why or reason}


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
    row whose path ends in the file's name (or whose specimen_id is its stem); and its
    enamel-dentine junction, the added file its row's `edj_path` names."""
    from ..study.sheet import PAIRED, read_sample_sheet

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
    rows_by_name = {Path(str(p).replace("\\", "/")).name: k for k, p in enumerate(sheet.path)}
    rows_by_id = {s: k for k, s in enumerate(sheet.specimen_id)}
    groups, matched = dict(state.groups.get()), 0
    rows = dict(state.sheet_rows.get())
    pairs = dict(state.pairs.get())
    stored_by_given = {state.given.get(n, n): n for n in state.added.get()}
    for name in state.added.get():
        as_given = state.given.get(name, name)
        found = by_name.get(as_given, by_id.get(Path(as_given).stem))
        if found is not None:
            groups[name], matched = str(found), matched + 1
        k = rows_by_name.get(as_given, rows_by_id.get(Path(as_given).stem))
        if k is not None:  # the sheet's other columns (the taxa of a comparison with a tree)
            rows[name] = {c: str(sheet[c].iloc[k]) for c in ("genus", "diet")}
        junction = stored_by_given.get(sheet_junction(sheet, k))
        if junction is not None:
            try:
                pairs = paired(pairs, state.added.get(), name, junction)
            except ParameterError as error:
                state.say(f"Not paired: {name} with {junction} ({error}).")
    state.groups.set(groups)
    state.sheet_rows.set(rows)
    state.pairs.set(pairs)
    total = len(state.added.get())
    state.say(
        f"Groups ({column}) from the sample sheet {given}: {matched} of {total} files matched."
        + (f" {len(pairs)} paired with their EDJ ({PAIRED})." if pairs else "")
    )
    state.bump()


def sheet_junction(sheet, k: int | None) -> str | None:
    """The file name that row `k` of a sample sheet gives its specimen's enamel-dentine
    junction (the last part of its `edj_path`), or None."""
    from ..study.sheet import PAIRED

    if k is None or PAIRED not in sheet.columns or not sheet[PAIRED].iloc[k]:
        return None
    return Path(str(sheet[PAIRED].iloc[k]).replace("\\", "/")).name


def files_table(state: Session):
    import pandas as pd

    state.tick.get()
    found, current, groups = state.checks.get(), state.run.get(), state.groups.get()
    junctions = junction_cells(state.pairs.get())
    rows = [
        {
            **{c: found[n].get(c, "") for c in CHECK_SHOWN},
            "file": n,
            "group": groups.get(n, ""),
            "edj": junctions.get(n, ""),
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


def junction_cells(pairs: dict[str, str]) -> dict[str, str]:
    """The files' grid's `edj` cells: each outer surface's junction, and each junction's
    outer surface."""
    return {**{e: f"(the EDJ of {o})" for o, e in pairs.items()}, **pairs}


def typed_group(state: Session, patch) -> str:
    """A value typed in the files' table: an added file's group, or the name of the added
    file that is its enamel-dentine junction (empty: none)."""
    from shiny.types import SafeException

    names = [n for n in state.added.get() if n in state.checks.get()]
    row, column, value = patch.get("row_index"), patch.get("column_index"), patch.get("value")
    editable = (CHECK_SHOWN.index("group"), CHECK_SHOWN.index("edj"))
    if column not in editable or not isinstance(row, int) or not 0 <= row < len(names):
        raise SafeException("only an added file's group or EDJ can be typed")
    text = str(value).strip()
    if len(text) > MAX_GROUP_TEXT or any(ord(c) < 32 for c in text):
        raise SafeException(f"a group is at most {MAX_GROUP_TEXT} characters of text")
    if column == CHECK_SHOWN.index("edj"):
        try:
            state.pairs.set(paired(state.pairs.get(), names, names[row], text))
        except ParameterError as error:
            raise SafeException(str(error)) from None
        state.bump()
        return junction_cells(state.pairs.get()).get(names[row], "")
    state.groups.set({**state.groups.get(), names[row]: text})
    return text


def paired(pairs: dict[str, str], names: list[str], oes: str, edj: str) -> dict[str, str]:
    """The pairs with `oes`'s enamel-dentine junction set to the added file `edj` (none for
    ""), or ParameterError: a file is one pair's outer surface or one's junction, not both."""
    pairs = dict(pairs)
    if not edj:
        pairs.pop(oes, None)
        return pairs
    if edj not in names:
        raise ParameterError(f"no added file is named {edj!r}: type an added file's name")
    holder = next((o for o, e in pairs.items() if e == oes), None)
    if holder is not None:
        raise ParameterError(f"{oes} is the EDJ of {holder}: a junction has no EDJ of its own")
    if edj == oes:
        raise ParameterError("a file is not its own EDJ")
    if edj in pairs or any(e == edj and o != oes for o, e in pairs.items()):
        raise ParameterError(f"{edj} is already another file's EDJ or has an EDJ of its own")
    pairs[oes] = edj
    return pairs


def measured_groups(state: Session, current: Run) -> dict[str, str]:
    """The group of each row of the results, by its `file` (the measured name)."""
    groups = state.groups.get()
    return {
        app_runs.measured_name(current.settings, name): groups[name]
        for name in current.names
        if groups.get(name)
    }
