"""`dnekit.measure`: the table of `dnekit metrics` as a pandas DataFrame, for notebooks.

The options are `dnekit metrics`'s own, by their names in Python (``opc_preset="doolkit"``
for ``--opc-preset doolkit``): they are parsed by the command's parser, so that the defaults,
the checks and the values are the command's, and the frame's CSV
(``frame.to_csv(index=False)``) is, byte for byte, the table the command writes with the
same options (tested), but for one thing: a cell the command writes as ``nan`` is NaN in the
frame, which pandas writes as an empty cell.
"""

from __future__ import annotations

import contextlib
import io
import math
import tempfile
import warnings
from collections.abc import Iterable
from pathlib import Path

from .errors import DnekitError, ParameterError


def _arguments(paths: list[str], chosen: dict) -> list[str]:
    """`dnekit metrics`'s words for these files and options."""
    from .commands.parser import build_parser as _parser

    parser = _parser()
    command = next(
        action.choices["metrics"]
        for action in parser._actions
        if getattr(action, "choices", None) and "metrics" in action.choices
    )
    flags = {
        action.dest: action
        for action in command._actions
        if action.option_strings and action.dest != "help"
    }
    words = ["metrics"]
    for name, value in chosen.items():
        if value is None:
            continue
        if name not in flags:
            known = ", ".join(sorted(flags))
            raise ParameterError(f"dnekit.measure has no option {name!r} (its options: {known})")
        action, flag = flags[name], flags[name].option_strings[-1]
        if action.nargs == 0:  # a switch
            words += [flag] if value else []
        elif isinstance(value, list | tuple):
            words += [flag, *(_word(v) for v in value)]
        else:
            words += [flag, _word(value)]
    return [*words, "--", *paths]


def _word(value) -> str:
    if isinstance(value, float):
        return repr(value)
    return ",".join(value) if isinstance(value, list | tuple) else str(value)


def _parsed(words: list[str]):
    """The command's parsed arguments, or ParameterError with argparse's reason."""
    from .commands.arguments import check_arguments
    from .commands.parser import build_parser as _parser

    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said):
            parsed = _parser().parse_args(words)
    except SystemExit:
        reason = said.getvalue().strip().removeprefix("dnekit metrics: error: ")
        raise ParameterError(f"dnekit.measure: {reason.split(' (see dnekit')[0]}") from None
    parsed.command_words = words
    check_arguments(parsed)
    return parsed


def _column(cells: list):
    """A column of the command's text as pandas holds it: integers (nullable), floats
    (NaN for an empty cell), or text."""
    import pandas as pd

    from .commands.batch import as_number

    filled = [c for c in cells if c not in ("", None)]
    numbers = [as_number(c) for c in filled]
    if not filled or any(n is None for n in numbers):
        return pd.Series(cells, dtype=object)
    if all(isinstance(n, int) for n in numbers):
        return pd.Series(
            [as_number(c) if c not in ("", None) else pd.NA for c in cells], dtype="Int64"
        )
    return pd.Series(
        [as_number(c) if c not in ("", None) else math.nan for c in cells], dtype=float
    )


def measure(
    meshes: Iterable,
    metrics: str | Iterable[str] = "all",
    *,
    keep_going: bool = False,
    **options,
):
    """Measure meshes as `dnekit metrics` does: one row a mesh, a pandas DataFrame.

    Parameters
    ----------
    meshes : paths of PLY, OBJ, STL or OFF files, or `dnekit.Mesh` objects (written to a
        temporary binary PLY, in double precision, and measured as files are, so that the
        conventions that read a file as Rvcg does apply to them too; their ``file`` is the
        mesh's name with ``.ply``, or ``mesh_K.ply``)
    metrics : "all", a registry name, or several (``["dne", "rfi"]``)
    keep_going : a bad file is reported in ``frame.attrs["failures"]`` ({file: reason})
        and the others measured; without it, its `DnekitError` is raised
    **options : `dnekit metrics`'s options by their Python names: ``preset``, ``orient``,
        ``bandwidth`` (a number or several), ``distance``, ``opc_preset``, ``rfi_preset``,
        ``workers``, ... (`dnekit metrics --help`)

    Examples
    --------
    >>> import dnekit
    >>> from dnekit.mesh.shapes import hemisphere
    >>> frame = dnekit.measure([dnekit.Mesh(*hemisphere(6, 24))], ["dne", "rfi"])
    >>> list(frame.columns[:3]), len(frame)
    (['file', 'dne', 'dne_convex'], 1)
    """
    from .commands import batch
    from .mesh.core import Mesh
    from .mesh.formats import save_ply
    from .metrics.registry import METRICS

    names = [metrics] if isinstance(metrics, str) else list(metrics)
    chosen = {"metrics": ",".join(names), "keep_going": keep_going, **options}
    with tempfile.TemporaryDirectory(prefix="dnekit-measure-") as folder:
        paths = []
        for k, mesh in enumerate(meshes):
            if isinstance(mesh, Mesh):
                stem = Path(mesh.path).stem if mesh.path else f"mesh_{k}"
                target = Path(folder) / f"{k}" / f"{stem}.ply"
                target.parent.mkdir()
                save_ply(target, mesh)
                paths.append(str(target))
            else:
                paths.append(str(mesh))
        if not paths:
            raise ParameterError("dnekit.measure: no mesh given")
        parsed = _parsed(_arguments(paths, chosen))
        picked = [METRICS[name] for name in batch.chosen_metrics(parsed.metrics)]
        # What is said of a mesh object names the mesh, not its temporary file.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                measured = batch.measure_each(
                    parsed.meshes,
                    lambda path: [batch.metrics_row(picked, parsed, path)],
                    keep_going,
                )
            except DnekitError as error:
                error.args = (_named(str(error), folder),)
                raise
        for warning in caught:
            warnings.warn(_named(str(warning.message), folder), warning.category, stacklevel=2)
    return _frame(measured, folder)


def _named(text: str, folder: str) -> str:
    """`text` with the temporary files of mesh objects named by their own names."""
    import re

    return re.sub(re.escape(folder) + r"/\d+/", "", text)


def _frame(measured, folder: str):
    import pandas as pd

    rows = measured.rows
    if not rows:
        frame = pd.DataFrame(columns=["file"])
    else:
        columns = list(rows[0])
        frame = pd.DataFrame({c: _column([row.get(c, "") for row in rows]) for c in columns})
        # A mesh object's row names the mesh, not its temporary file.
        frame["file"] = [_shown(str(f), folder) for f in frame["file"]]
    frame.attrs["failures"] = {
        _shown(p, folder): _named(reason, folder) for p, reason in measured.failures
    }
    return frame


def _shown(path: str, folder: str) -> str:
    return Path(path).name if path.startswith(folder) else path
