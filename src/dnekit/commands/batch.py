"""Measuring many mesh files as one batch: the rows of every command that measures files
(`ariadne`, `dne`, `rfi`, `opcr`, `metrics` and each registered metric's command), the
keep-going loop, per-vertex outputs and the all-or-nothing writing of the tables.

The command line (`dnekit.cli`, `dnekit.commands.actions`), the app and the workflow's scripts share
it. Options are read as attributes of one object (the command line's parsed arguments, or
any namespace with the same names: `options_for`), so every choice and default comes from
the parser built from the registries (`dnekit.metrics`) and presets (`dnekit.presets`).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import numbers
import os
import re
import sys
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import DnekitError, MeshError, ParameterError
from ..metrics.registry import METRICS, Metric
from ..metrics.registry import number as _number
from ..writing import write_all_atomically, write_atomically

Rows = list[dict]


@dataclass
class Batch:
    """What measuring a batch of files gave: every good file's rows, in the files' order,
    and each bad file with its one-line reason."""

    rows: Rows = field(default_factory=list)
    failures: list[tuple[str, str]] = field(default_factory=list)


def measure_each(
    paths: Iterable,
    rows_for: Callable[[object], Rows],
    keep_going: bool,
    report: Callable[[str, str], None] | None = None,
    progress: bool = False,
) -> Batch:
    """`rows_for(path)` of every file. A file that raises a DnekitError stops the batch
    (the error goes up, nothing is kept), or with `keep_going` is recorded in `failures`,
    given to `report(path, message)` and the others still measured."""
    from tqdm import tqdm

    paths = list(paths)
    batch = Batch()
    # A progress bar only where someone watches it (a terminal), never in a log file.
    bar = tqdm(paths, unit="mesh", file=sys.stderr, disable=not progress or len(paths) < 2)
    for path in bar:
        try:
            batch.rows.extend(rows_for(path))
        except DnekitError as error:
            if not keep_going:
                raise
            bar.clear()
            batch.failures.append((str(path), str(error)))
            if report is not None:
                report(str(path), str(error))
    return batch


def write_table(rows: Rows, output, extra: list[tuple[Path, bytes]] = ()) -> None:
    """The rows as CSV to `output` (standard output for None or "-") together with the
    (path, bytes) of `extra`, all written or none."""
    if output is None or str(output) == "-":
        write_all_atomically(list(extra))
        write_csv(None, rows)
    else:
        write_all_atomically([(Path(output), csv_bytes(rows)), *extra])


def options_for(command: str, **chosen):
    """The options of a measuring command (``metrics``, ``dne``, ...) with every default the
    command line gives it, then the `chosen` ones: what a caller other than the command line
    (the app, a script) passes to the row functions below, so that its defaults are the
    commands'. An option the command does not have is an error."""
    from .parser import build_parser as _parser

    options = _parser().parse_args([command, "<mesh>"])
    for name, value in chosen.items():
        if not hasattr(options, name):
            raise ParameterError(f"dnekit {command} has no option {name!r}")
        setattr(options, name, value)
    return options


# --- Reading a file as a metric's program reads it ------------------------------------------


def read_mesh(path, as_rvcg: bool, loaded=None):
    """The mesh of a file (or the file's mesh `loaded` already), read as Rvcg reads it for
    molaR's and doolkit's presets: Rvcg's single precision also rounds what the file
    declares in single precision, so one reading serves both."""
    from ..mesh.formats import load_mesh
    from ..mesh.rvcg import rvcg_read

    mesh = load_mesh(path) if loaded is None else loaded
    return rvcg_read(mesh) if as_rvcg else mesh


def is_closed(mesh) -> bool:
    from ..mesh.geometry import boundary_edges

    return len(boundary_edges(mesh.faces)) == 0


def oriented(options, mesh):
    """The mesh as RFI and OPCR see it, and the orientation columns: turned by its cervix
    (`orient` cervix), or as it lies, with a warning when its crown faces -Z."""
    from ..mesh.orient import cervix_orientation, faces_down

    if options.orient == "cervix":
        orientation = cervix_orientation(mesh)
        return orientation.apply(mesh), {"orient": "cervix", "rotation": orientation.text()}
    if faces_down(mesh):
        warnings.warn(
            f"{mesh.name}: the crown faces -Z (its cervical margin lies above it); "
            "RFI, OPC and the other orientation-dependent metrics assume it faces "
            "+Z: use --orient cervix",
            stacklevel=2,
        )
    return mesh, {"orient": "none", "rotation": ""}


# --- The rows of each command ---------------------------------------------------------------


def ariadne_results(options, path):
    from ..mesh.formats import load_mesh
    from ..metrics.ariadne import DEFAULT_TOLERANCE, ariadne

    tolerance = DEFAULT_TOLERANCE if options.tolerance is None else options.tolerance
    return ariadne(
        load_mesh(path),
        options.bandwidth,
        options.distance,
        cut_thresh=options.cut_thresh,
        tolerance=tolerance,
        workers=options.workers,
        engine=options.engine,
        max_seconds=options.max_seconds,
    )


def ariadne_rows(path, results) -> Rows:
    """`dnekit ariadne`'s rows of one file: one per bandwidth, with the cleaning's counts."""
    clean = results[0].mesh
    report = clean.report
    return [
        {
            "file": path,
            "n_vertices": clean.n_vertices,
            "n_faces": clean.n_faces,
            "distance": result.distance,
            "bandwidth": result.bandwidth,
            "ariadne": _number(result.total),
            "ariadne_convex": _number(result.convex),
            "ariadne_concave": _number(result.concave),
            "n_zero_area_faces": report.n_zero_area_faces,
            "n_duplicate_faces": report.n_duplicate_faces,
            "n_unreferenced_vertices": report.n_unreferenced_vertices,
            "n_isolated_vertices": report.n_isolated_vertices,
            "n_components": report.n_components,
        }
        for result in results
    ]


def vertex_rows(results) -> Rows:
    """A file's per-vertex table: curvature, local energy and convexity per bandwidth."""
    clean = results[0].mesh
    rows = []
    for i in range(clean.n_vertices):
        row = {"vertex": int(clean.vertex_index[i])}
        for result in results:
            suffix = f"_{_number(result.bandwidth)}"
            row["curvature" + suffix] = _number(result.curvature[i])
            row["local_energy" + suffix] = _number(result.local_energy[i])
            row["convex" + suffix] = int(result.is_convex[i])
        rows.append(row)
    return rows


def preset_column(metric: Metric, options) -> dict:
    """The preset a metric's row was computed with, for metrics that have presets."""
    for option in metric.options:
        if option.dest.endswith("preset"):
            return {"preset": getattr(options, option.dest) or "molar"}
    return {}


def metric_columns(metric: Metric, options, path) -> dict:
    """One metric's columns of one file, read as its program reads files, turned upright
    where it needs the crown so; a surface it does not apply to is a MeshError."""
    mesh = read_mesh(path, metric.reads_as_rvcg(options))
    reason = metric.not_applicable(is_closed(mesh), getattr(options, "orient", "none"))
    if reason is not None:
        raise MeshError(reason, mesh.path)
    if not metric.needs_orientation:
        return metric.columns(mesh, options)
    upright, orientation = oriented(options, mesh)
    return {**metric.columns(upright, options), **orientation}


def metric_row(metric: Metric, options, path) -> dict:
    """The row of a registered metric's own command."""
    return {"file": path, **preset_column(metric, options), **metric_columns(metric, options, path)}


def rfi_row(options, path) -> dict:
    """`dnekit rfi`'s row: the footprint's columns, and Guy's gamma as doolkit reads the
    file whatever the footprint (so that it equals `metrics --metrics gamma`)."""
    row = {
        "file": path,
        "preset": options.rfi_preset,
        **metric_columns(METRICS["rfi"], options, path),
    }
    gamma = metric_columns(METRICS["gamma"], options, path)["gamma"]
    columns = list(row)
    columns.insert(columns.index("rfi_ungar") + 1, "gamma")
    row["gamma"] = gamma
    return {name: row[name] for name in columns}


def patch_rows(options, path) -> Rows:
    """`dnekit patches`'s rows of one file: one a bin (or, with `each_patch`, one a patch),
    on the mesh as doolkit reads it (Rvcg), turned upright first with `orient` cervix."""
    from ..metrics.networks import patches_by_bins

    mesh = read_mesh(path, True)
    mesh, orientation = oriented(options, mesh)
    bins = patches_by_bins(mesh, options.by, options.bins, options.range, options.min_faces)
    rows = []
    for number, patches in enumerate(bins, start=1):
        where = {
            "file": path,
            "by": options.by,
            "bin": number,
            "lower": _number(patches.lower),
            "upper": _number(patches.upper),
        }
        if options.each_patch:
            rows.extend(
                {**where, "patch": k, "n_faces": int(size), "area": _number(area), **orientation}
                for k, (size, area) in enumerate(
                    zip(patches.sizes, patches.areas, strict=True), start=1
                )
            )
        else:
            rows.append(
                {
                    **where,
                    "n_patches": patches.n_patches,
                    "n_faces": int(patches.sizes.sum()),
                    "area": _number(float(patches.areas.sum())),
                    **orientation,
                }
            )
    if not rows:  # --each-patch and no patch in any bin: the file still has its row
        rows.append({"file": path, "by": options.by, "bin": "", "lower": "", "upper": "",
                     "patch": "", "n_faces": 0, "area": "", **orientation})  # fmt: skip
    return rows


def thickness_result(oes_path, edj_path, ray: bool):
    """doolkit's `oedist` of one pair of files (`dnekit.metrics.thickness`), both read as
    doolkit reads them (Rvcg): a pair whose surfaces do not overlap is refused."""
    from ..metrics.thickness import thickness

    return thickness(read_mesh(oes_path, True), read_mesh(edj_path, True), ray)


def thickness_row(oes_path, edj_path, ray: bool, result=None) -> dict:
    """`dnekit thickness`'s row of one pair: the faces' mean, median and maximum, the
    area-weighted mean and the thickness times area summed."""
    if result is None:
        result = thickness_result(oes_path, edj_path, ray)
    return {
        "oes": str(oes_path),
        "edj": str(edj_path),
        "method": "ray" if ray else "closest",
        "n_faces": len(result.face),
        "thickness_mean": _number(result.mean),
        "thickness_median": _number(result.median),
        "thickness_max": _number(result.maximum),
        "thickness_area_weighted_mean": _number(result.area_weighted_mean),
        "thickness_times_area": _number(result.weighted_area),
    }


def chosen_metrics(text: str) -> list[str]:
    """The registered metrics named in a comma-separated list (or all of them)."""
    chosen = [name.strip() for name in text.split(",") if name.strip()]
    if chosen == ["all"]:
        return list(METRICS)
    unknown = sorted(set(chosen) - set(METRICS))
    if unknown or not chosen:
        raise ParameterError(
            f"unknown metrics {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(METRICS)}, or all"
        )
    return list(dict.fromkeys(chosen))


def empty_columns(metric: Metric, options) -> dict:
    """A metric's columns with no values, for a mesh it does not apply to: the columns it
    gives on a small dome (an open hemisphere) with the same options."""
    from ..mesh.core import Mesh
    from ..mesh.shapes import hemisphere

    columns = list(metric.columns(Mesh(*hemisphere(8, 24), path="<dome>"), options))
    if metric.needs_orientation:
        columns += ["orient", "rotation"]
    return dict.fromkeys(columns, "")


def metrics_row(chosen: list[Metric], options, path) -> dict:
    """`dnekit metrics`'s wide row of one file: every chosen metric, each file read once per
    reading (as given, or as Rvcg reads it) and turned upright once per reading; a metric
    that does not apply to the surface left empty, with one warning."""
    row = {"file": path}
    meshes, upright, skipped, closed = {}, {}, {}, {}
    loaded = None
    for metric in chosen:
        rounded = metric.reads_as_rvcg(options)
        if rounded not in meshes:
            loaded = loaded or read_mesh(path, False)
            meshes[rounded] = read_mesh(path, rounded, loaded)
            closed[rounded] = is_closed(meshes[rounded])
        mesh = meshes[rounded]
        reason = metric.not_applicable(closed[rounded], options.orient)
        if reason is not None:
            skipped.setdefault(reason, []).append(metric.name)
            row.update({k: v for k, v in empty_columns(metric, options).items() if k not in row})
        elif metric.needs_orientation:
            if rounded not in upright:
                upright[rounded] = oriented(options, mesh)
            mesh, orientation = upright[rounded]
            row.update(metric.columns(mesh, options))
            row.update(orientation)
        else:
            row.update(metric.columns(mesh, options))
    if skipped:
        warnings.warn(
            f"{path}: not measured (left empty): "
            + "; ".join(f"{', '.join(names)}: {reason}" for reason, names in skipped.items()),
            stacklevel=2,
        )
    return row


# --- Output files -----------------------------------------------------------------------------


def per_vertex_names(paths) -> dict[str, str]:
    """A file name for each mesh's per-vertex table that no other mesh of the run shares:
    the mesh's file name (extension kept) plus ``.ariadne.csv``, prefixed by as many of its
    parent folders (joined with ``__``) as it takes to tell apart meshes of the same name.

    Examples
    --------
    >>> per_vertex_names(["a/tooth.ply", "b/tooth.ply", "a/tooth.obj"])["b/tooth.ply"]
    'b__tooth.ply.ariadne.csv'
    """
    # Without the root ("/"), which no file name may hold.
    resolved = {path: Path(os.path.abspath(path)).parts[1:] for path in paths}

    def name_at(path, depth):
        return "__".join(resolved[path][-depth:])

    depths = {}
    for path, parts in resolved.items():
        depth = 1
        while depth < len(parts) and any(
            other != path and name_at(other, depth) == name_at(path, depth) for other in resolved
        ):
            depth += 1
        depths[path] = depth
    # Folders joined by "__" can still meet another mesh's name (a/tooth.ply and
    # c/a__tooth.ply): whoever shares a name takes one more folder, until none does.
    while True:
        holders = {}
        for path, depth in depths.items():
            holders.setdefault(name_at(path, depth), []).append(path)
        shared = [group for group in holders.values() if len(group) > 1]
        growing = [p for group in shared for p in group if depths[p] < len(resolved[p])]
        if not growing:
            break
        for path in growing:
            depths[path] += 1
    names = {path: name_at(path, depth) + ".ariadne.csv" for path, depth in depths.items()}
    for group in shared:  # the same file named twice: number them
        for number, path in enumerate(group[1:], start=2):
            names[path] = f"{number}__{names[path]}"
    return names


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def run_record(
    files: list[str],
    failures: dict,
    settings: dict,
    commands: list[str],
    folder=None,
    digests: dict | None = None,
) -> dict:
    """What produced a table: dnekit's and the libraries' versions, the lock file's hash,
    each mesh's SHA-256 and size (`files` as the commands name them, in `folder` or the
    working directory), every setting, the files that failed and why, and the commands that
    reproduce the table byte for byte, run one after the other there (``command``: the
    last, the one that measures). `digests` gives SHA-256s already known, by file."""
    from ..provenance import lock_digest, versions

    where = Path(folder) if folder is not None else Path()
    return {
        "dnekit_run_record": 1,
        "versions": versions((*versions().keys(), "shapely", "libigl")),
        "lock_sha256": lock_digest(),
        "meshes": [
            {
                "file": str(name),
                "sha256": (digests or {}).get(name) or sha256_of(where / name),
                "bytes": (where / name).stat().st_size,
            }
            for name in files
        ],
        "failed": dict(failures),
        "settings": settings,
        "commands": list(commands),
        "command": commands[-1],
    }


def record_bytes(record: dict) -> bytes:
    return (json.dumps(record, indent=1) + "\n").encode()


NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
SPECIAL = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def as_number(value):
    """The number a cell holds (the batch layer's rows hold numbers as their exact text), or
    None for text. An integer stays an integer."""
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, str):
        text = value.strip()
        if text.lower() in SPECIAL:
            return SPECIAL[text.lower()]
        if NUMBER.fullmatch(text):
            return float(text) if any(c in text for c in ".eE") else int(text)
    return None


# The first characters that make a spreadsheet read a cell as a formula (OWASP's CSV rule).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def safe_text(value):
    """A text cell that a spreadsheet would run (it begins with one of FORMULA_STARTS and is
    not a number) after an apostrophe, which spreadsheets show as text; anything else as it
    is."""
    if isinstance(value, str) and value.startswith(FORMULA_STARTS) and as_number(value) is None:
        return "'" + value
    return value


def spreadsheet_safe(rows: Rows) -> Rows:
    """The rows with every text cell `safe_text`."""
    return [{key: safe_text(value) for key, value in row.items()} for row in rows]


def csv_bytes(rows: Rows) -> bytes:
    """Rows as CSV text, UTF-8; a file name that is not valid UTF-8 (bytes a file system
    allows) keeps its bytes (surrogate escapes) instead of stopping the write."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue().encode("utf-8", errors="surrogateescape")


def write_csv(path: Path | None, rows: Rows) -> None:
    """Write rows as CSV to `path` atomically, or to standard output when path is None or
    "-"."""
    payload = csv_bytes(rows)
    if path is None or str(path) == "-":
        if hasattr(sys.stdout, "buffer"):
            sys.stdout.flush()
            sys.stdout.buffer.write(payload)
            sys.stdout.flush()
        else:  # a text stream put in its place (tests, notebooks)
            sys.stdout.write(payload.decode("utf-8", errors="replace"))
        return
    write_atomically(Path(path), payload)
