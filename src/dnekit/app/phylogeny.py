"""The diet comparison with a tree in `dnekit app` (`dnekit compare`'s, `dnekit.study.compare`):
a tree file added like any other (through the session's uploads, kept under a server name),
the taxa read from the sample sheet's taxon column, the groups from the files' grid; the
comparison runs in the workers and its table is shown and downloaded, CSV and run record."""

from __future__ import annotations

from ..errors import ParameterError
from ..study.compare import MODELS
from .page import TAXON_COLUMNS, TREE_SUFFIXES
from .session import Session, finished, outcome_of
from .uploads import Refused, clean_name

TREE_BYTES = 5_000_000
MAX_PERMUTATIONS = 100_000
SEED = 0


def compare_job(rows, taxa, groups, tree, permutations: int, seed: int) -> dict:
    """`dnekit compare` of measured rows ({file: taxon}, {file: group}) with the stored
    tree: the table's rows and what was matched (a job of the workers)."""
    import pandas as pd

    from ..commands.batch import as_number
    from ..study.compare import compare, numeric_traits

    records = []
    for row in rows:
        name = str(row["file"])
        numbers = {k: as_number(v) for k, v in row.items() if k != "file"}
        values = {k: float("nan") if v is None else float(v) for k, v in numbers.items()}
        records.append({"taxon": taxa.get(name), "group": groups.get(name), **values})
    table = pd.DataFrame(records)
    table = table[table.taxon.notna()]
    # Every column the table measured on every file (a metric left empty on some is not
    # compared), but those of one value: as `dnekit compare` takes them by default.
    empty = [t for t in numeric_traits(table, {"taxon", "group"}) if table[t].isna().any()]
    table = table.drop(columns=empty)
    result, _, matched = compare(table, tree, "taxon", "group", None, permutations, seed)
    kept = {k: v for k, v in matched.items() if k not in ("means", "phylogeny")}
    kept["not_measured_on_every_file"] = empty
    return {"rows": result.to_dict("records"), "matched": kept}


def _tree_added(state: Session, info) -> None:
    try:
        received = state.uploads.take(info)
    except Refused as error:
        state.say(f"Not added: {error}")
        return
    try:
        name = clean_name(received.name)
        suffix = next((s for s in TREE_SUFFIXES if name.lower().endswith(s)), ".tree")
        if received.size > TREE_BYTES:
            raise Refused(f"{name}: a tree file above 5 MB")
        target = state.path(f"tree{suffix}")
        for old in state.folder.glob("tree.*"):
            old.unlink()
        received.path.replace(target)
    except (Refused, OSError, ParameterError) as error:
        received.path.unlink(missing_ok=True)
        state.say(f"Not added: {error}")
        return
    state.phylogeny.update(tree=target, tree_name=name, job=None, outcome=None)
    state.say(f"Tree {name} added; compare once the files are measured.")
    state.bump()


def phylogeny(state: Session, input, output) -> None:
    """The tree's input, the Compare button, the table and its downloads."""
    from shiny import reactive, render

    @reactive.effect
    @reactive.event(input.tree)
    def _tree():
        info = (input.tree() or [None])[0]
        if info is not None:
            _tree_added(state, info)

    @reactive.effect
    @reactive.event(input.compare)
    def _compare():
        try:
            state.phylogeny["job"] = _start(state, input)
            state.phylogeny["outcome"] = None
            state.watched.add(state.phylogeny["job"])
        except ParameterError as error:
            state.say(f"Not compared: {error}")
        state.bump()

    @render.text
    def compare_progress():
        state.tick.get()
        job, outcome = state.phylogeny.get("job"), _outcome(state)
        if job is None:
            return "Add a tree, a sample sheet (its taxa) and groups, then Compare."
        if outcome is None:  # drawn again when the poll sees the job end
            return "Comparing with the tree..."
        kind, value = outcome
        if kind != "ok":
            return f"Not compared: {value}"
        matched = value["matched"]
        said = f"Compared over {len(matched['taxa'])} taxa of the tree."
        if matched["missing"]:
            said += f" Not in the tree (left out): {', '.join(map(str, matched['missing']))}."
        return said

    @render.data_frame
    def phylo_results():
        import pandas as pd

        state.tick.get()
        outcome = _outcome(state)
        if outcome is None or outcome[0] != "ok":
            return render.DataGrid(pd.DataFrame())
        shown = [
            {k: f"{v:.6g}" if isinstance(v, float) else str(v) for k, v in row.items()}
            for row in outcome[1]["rows"]
        ]
        return render.DataGrid(pd.DataFrame(shown), filters=True)

    _downloads(state)


def _start(state: Session, input):
    from .files import measured_groups

    tree = state.phylogeny.get("tree")
    if tree is None:
        raise ParameterError("add a tree first")
    column = input.taxon_column()
    if column not in TAXON_COLUMNS:
        raise ParameterError("choose a taxon column among those offered")
    try:
        permutations = int(input.permutations())
    except (TypeError, ValueError):
        raise ParameterError("the permutations must be a whole number") from None
    if not 0 <= permutations <= MAX_PERMUTATIONS:
        raise ParameterError(f"permutations from 0 to {MAX_PERMUTATIONS:,}")
    current = finished(state)
    taxa = {n: row.get(column) for n, row in state.sheet_rows.get().items() if row.get(column)}
    if not taxa:
        raise ParameterError(f"no file has a {column}: add a sample sheet with that column")
    groups = measured_groups(state, current)
    # The record is the measurement's the comparison was made of, should another follow.
    state.phylogeny.update(column=column, permutations=permutations, run=current)
    return state.context.workers.submit(
        state.id, compare_job, current.rows(), taxa, groups, str(tree), permutations, SEED
    )


def _outcome(state: Session):
    job = state.phylogeny.get("job")
    if job is None or not job.done():
        return None
    if state.phylogeny.get("outcome") is None:
        kind, value = outcome_of(job)
        if kind == "error" and value.startswith(("CompareError: ", "TreeError: ")):
            value = value.split(": ", 1)[1].replace(str(state.folder) + "/", "")
        state.phylogeny["outcome"] = (kind, value)
    return state.phylogeny["outcome"]


def _compared(state: Session) -> dict:
    outcome = _outcome(state)
    if outcome is None or outcome[0] != "ok":
        raise ParameterError("nothing compared yet")
    return outcome[1]


def _downloads(state: Session) -> None:
    from shiny import render

    from ..commands import batch
    from . import runs as app_runs

    @render.download(filename="dnekit-phylogeny.csv")
    def download_phylo_csv():
        yield batch.csv_bytes(batch.spreadsheet_safe(_compared(state)["rows"]))

    @render.download(filename="dnekit-phylogeny-record.json")
    def download_phylo_record():
        compared, current = _compared(state), state.phylogeny["run"]
        record = app_runs.run_record(
            current.settings, state.folder, current.names, current.failures(),
            digests=state.digests, groups=state.groups.get(), given_names=state.given,
        )  # fmt: skip
        column = state.phylogeny["column"]
        record["models"] = MODELS
        record["phylogeny"] = {
            "tree": state.phylogeny["tree_name"],
            "tree_sha256": batch.sha256_of(state.phylogeny["tree"]),
            "taxon_column": column,
            "taxon_of_file": {
                state.given.get(n, n): row[column]
                for n, row in state.sheet_rows.get().items()
                if row.get(column)
            },
            "permutations": state.phylogeny["permutations"],
            "seed": SEED,
            **{("pruned_tree" if k == "tree" else k): v for k, v in compared["matched"].items()},
        }
        yield batch.record_bytes(record)
