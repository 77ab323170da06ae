"""What each `dnekit` command does with its parsed arguments (`dnekit.cli` builds them).

The commands that measure files hand their rows to the batch layer (`dnekit.commands.batch`): every
mesh is computed before anything is written, a bad file stops the command with a one-line
message and no output, or, with --keep-going, is reported while the good files' rows are
still written (exit status 1). The others (check, prep, view, map, synth) act on one input.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ParameterError
from ..metrics.registry import METRICS
from . import batch, options


def _report(path: str, message: str) -> None:
    print(f"dnekit: error: {message}", file=sys.stderr)


def run_table(args, rows_for, more_outputs=None) -> int:
    """Measure every mesh of the command (`batch.measure_each`), then write all rows at once
    with the (path, bytes) that more_outputs() gives, all or none. Exit status 1 when a file
    failed (with --keep-going) or no row was made."""
    measured = batch.measure_each(
        args.meshes, rows_for, args.keep_going, _report, progress=sys.stderr.isatty()
    )
    if measured.rows:
        extra = more_outputs() if more_outputs is not None else []
        if args.record is not None:
            extra.append((args.record, batch.record_bytes(_record(args, measured))))
        rows = measured.rows
        if getattr(args, "spreadsheet_safe", False):
            rows = batch.spreadsheet_safe(rows)
        batch.write_table(rows, args.output, extra)
    return 1 if measured.failures or not measured.rows else 0


# Options that are where the command writes, not how it measures.
_NOT_SETTINGS = (
    "run",
    "debug",
    "command_words",
    "meshes",
    "output",
    "record",
    "per_vertex",
    "spreadsheet_safe",
)


def _record(args, measured) -> dict:
    """The run record of a measuring command: its options and its own command line."""
    import shlex

    settings = {
        name: str(value) if isinstance(value, Path) else value
        for name, value in vars(args).items()
        if name not in _NOT_SETTINGS
    }
    command = shlex.join(["dnekit", *args.command_words])
    return batch.run_record(
        [str(path) for path in args.meshes], dict(measured.failures), settings, [command]
    )


def run_check(args) -> int:
    from ..inspection.check import check_file, measurable, summary_lines

    rows = [check_file(path) for path in args.meshes]
    batch.write_csv(args.output, batch.spreadsheet_safe(rows) if args.spreadsheet_safe else rows)
    print("\n".join(summary_lines(rows)), file=sys.stderr)
    return 0 if all(measurable(row) for row in rows) else 1


def run_ariadne(args) -> int:
    per_vertex = {}

    def rows_for(path):
        results = batch.ariadne_results(args, path)
        if args.per_vertex is not None:
            per_vertex[path] = results
        return batch.ariadne_rows(path, results)

    def tables():
        names = batch.per_vertex_names(args.meshes)
        return [
            (args.per_vertex / names[path], batch.csv_bytes(batch.vertex_rows(results)))
            for path, results in per_vertex.items()
        ]

    return run_table(args, rows_for, tables if args.per_vertex is not None else None)


def run_dne(args) -> int:
    metric = METRICS["dne"]

    def rows_for(path):
        mesh = batch.read_mesh(path, metric.reads_as_rvcg(args))
        return [{"file": path, "preset": args.preset, **metric.columns(mesh, args)}]

    return run_table(args, rows_for)


def run_metric(args) -> int:
    metric = METRICS[args.metric]
    return run_table(args, lambda path: [batch.metric_row(metric, args, path)])


def run_patches(args) -> int:
    return run_table(args, lambda path: batch.patch_rows(args, path))


def surface_pairs(surfaces: list) -> list[tuple[Path, Path]]:
    """The (OES, EDJ) pairs of `dnekit thickness`'s files, given one pair after another."""
    if len(surfaces) % 2:
        raise ParameterError(
            f"thickness takes pairs of surfaces, OES EDJ [OES EDJ ...]: {len(surfaces)} files "
            f"given (the last, {surfaces[-1]}, has no enamel-dentine junction)"
        )
    return list(zip(surfaces[0::2], surfaces[1::2], strict=True))


def run_thickness(args) -> int:
    """Enamel thickness of each pair (`dnekit.metrics.thickness`), a row a pair, the tables
    all or none; with --keep-going a pair that fails is reported and the others kept."""
    from ..metrics.registry import number

    pairs = surface_pairs(args.surfaces)
    if len(pairs) > 1 and (args.face_table is not None or args.vertex_table is not None):
        raise ParameterError("--per-face and --per-vertex are tables of one pair: give one")
    kept = []  # one pair's values, for its per-face and per-vertex tables (not thousands)

    def row_of(pair):
        result = batch.thickness_result(*pair, args.ray)
        kept[:] = [result] if len(pairs) == 1 else []
        return [batch.thickness_row(*pair, args.ray, result)]

    measured = batch.measure_each(pairs, row_of, args.keep_going, _report)
    if not measured.rows:
        return 1
    extra = []
    result = kept[0] if kept else None
    if args.face_table is not None:
        faces = [{"face": i, "thickness": number(v)} for i, v in enumerate(result.face)]
        extra.append((args.face_table, batch.csv_bytes(faces)))
    if args.vertex_table is not None:
        vertices = [{"vertex": i, "distance": number(v)} for i, v in enumerate(result.vertex)]
        extra.append((args.vertex_table, batch.csv_bytes(vertices)))
    rows = batch.spreadsheet_safe(measured.rows) if args.spreadsheet_safe else measured.rows
    batch.write_table(rows, args.output, extra)
    return 1 if measured.failures else 0


def run_plot(args) -> int:
    """One of molaR's figures (`dnekit.inspection.figures`) from meshes or a table."""
    from ..inspection import figures

    figures.check_output(args.output)
    kind, inputs = args.kind, args.inputs
    tables = [p for p in inputs if p.suffix.lower() in (".csv", ".tsv")]
    if tables and (kind not in ("dne-bar", "dne-pie") or len(tables) != len(inputs)):
        raise ParameterError(f"plot {kind} takes mesh files" + (
            " or one table" if kind in ("dne-bar", "dne-pie") else ""))  # fmt: skip
    if kind in ("dne-densities", "dne-pie", "footprint", "opc-bins") and len(inputs) != 1:
        raise ParameterError(f"plot {kind} draws one specimen: give one file")
    if args.of is not None and kind not in ("dne-densities", "dne-pie"):
        raise ParameterError("--of is for dne-densities and dne-pie")
    if args.pie and kind != "opc-bins":
        raise ParameterError("--pie is for opc-bins")
    of = args.of or "dne"
    if tables:
        names, parts = _dne_parts_of_table(tables[0])
        if kind == "dne-pie" and (len(parts) != 1 or of == "area"):
            raise ParameterError(f"{tables[0]}: a DNE pie from a table takes one row and --of dne")
    else:
        meshes = [batch.read_mesh(path, True) for path in inputs]
        names = [str(path) for path in inputs]
    if kind == "dne-densities":
        figures.draw_densities(figures.dne_density_data(meshes[0], of), args.output, of,
                               args.title)  # fmt: skip
    elif kind == "dne-bar":
        if not tables:
            parts = [figures.dne_parts(mesh) for mesh in meshes]
        figures.draw_dne_bar([Path(n).stem for n in names], parts, args.output, args.title)
    elif kind == "dne-pie":
        part = parts[0] if tables else figures.dne_parts(meshes[0])
        labels = [
            f"convex {'DNE' if of == 'dne' else 'area'}",
            f"concave {'DNE' if of == 'dne' else 'area'}",
        ]
        figures.draw_pie(labels, [part[f"convex_{of}"], part[f"concave_{of}"]],
                         [figures.CONVEX, figures.CONCAVE], args.output, args.title)  # fmt: skip
    elif kind == "footprint":
        figures.draw_footprint(*figures.footprint_data(meshes[0]), args.output, args.title)
    else:
        from ..metrics.networks import opc_bin_areas

        figures.draw_opc_bins(opc_bin_areas(meshes[0]), args.output, args.pie, args.title)
    print(f"{args.output}: {kind} of {', '.join(map(str, inputs))}", file=sys.stderr)
    return 0


def _dne_parts_of_table(path):
    """The specimens and their convex and concave DNE of a `dnekit dne` / `metrics` table."""
    import csv

    try:
        with open(path, newline="") as stream:
            rows = list(csv.DictReader(stream, delimiter="\t" if path.suffix == ".tsv" else ","))
    except (OSError, UnicodeDecodeError) as error:
        raise ParameterError(f"cannot read the table: {error}", path) from None
    wanted = ("file", "dne_convex", "dne_concave")
    if not rows or any(column not in rows[0] for column in wanted):
        raise ParameterError(f"a DNE table needs the columns {', '.join(wanted)}", path)
    try:
        parts = [{"convex_dne": float(r["dne_convex"]), "concave_dne": float(r["dne_concave"])}
                 for r in rows]  # fmt: skip
    except ValueError as error:
        raise ParameterError(f"a DNE value is not a number ({error})", path) from None
    return [r["file"] for r in rows], parts


def run_rfi(args) -> int:
    args.workers = options.available_cores()
    return run_table(args, lambda path: [batch.rfi_row(args, path)])


def run_opcr(args) -> int:
    metric = METRICS["opcr"]
    return run_table(
        args, lambda path: [{"file": path, **batch.metric_columns(metric, args, path)}]
    )


def run_metrics(args) -> int:
    chosen = [METRICS[name] for name in batch.chosen_metrics(args.metrics)]
    return run_table(args, lambda path: [batch.metrics_row(chosen, args, path)])


def _count(n: int, one: str, many: str) -> str:
    return f"{n:,} {one if n == 1 else many}"


def _prepared(args, mesh):
    """The mesh after `dnekit prep OPERATION`, saying on standard error what it changed."""
    from .. import prep

    if args.operation in ("cut", "crop", "border"):
        return _cut(args, mesh)
    if args.operation == "orient":
        result, turned = prep.orient_coherently(mesh)
        print(f"{args.input}: {_count(turned, 'face', 'faces')} turned", file=sys.stderr)
        return result
    if args.operation == "repair":
        from ..prep.repair import repair

        result, report = repair(mesh)
        changes = report.changes()
        said = "; ".join(changes) if changes else "nothing to repair"
        print(f"{args.input}: {said}", file=sys.stderr)
        return result
    if args.operation == "decimate":
        if args.intermediate_factor is not None and args.method != "staged":
            raise ParameterError("--intermediate-factor applies to --method staged only")
        return prep.decimate(mesh, args.faces, args.method, args.intermediate_factor)
    if args.operation == "smooth":
        return prep.smooth(mesh, args.method, args.iterations, args.step)
    if args.operation == "noise":
        return prep.add_uniform_noise(mesh, args.amplitude, args.seed, args.frame)
    if args.operation == "protocol":
        from ..prep.protocols import apply_protocol

        result, steps = apply_protocol(mesh, args.name)
        for line in steps:
            print(f"{args.input}: {line}", file=sys.stderr)
        return result
    return prep.remesh(mesh, args.seed, args.method)


def run_prep(args) -> int:
    from ..mesh.formats import load_mesh, save_ply

    if args.output.suffix.lower() != ".ply":
        raise ParameterError(f"{args.output}: prep writes binary PLY; name the output .ply")
    mesh = load_mesh(args.input, check_winding=args.operation not in ("orient", "repair"))
    result = _prepared(args, mesh)
    other = getattr(args, "other_side", None)
    if other is None:
        save_ply(args.output, result)
    else:  # prep cut --other: both sides or neither
        from ..mesh.formats import ply
        from ..writing import write_all_atomically

        write_all_atomically([(args.output, ply.encode(result)), (args.other, ply.encode(other))])
    print(
        f"{args.output}: {_count(result.n_vertices, 'vertex', 'vertices')}, "
        f"{_count(result.n_faces, 'face', 'faces')}",
        file=sys.stderr,
    )
    return 0


def _cut(args, mesh):
    """prep cut, crop and border (`dnekit.prep.cutting`); the values of a crop are doolkit's
    (`dnekit.metrics.networks.face_values`) on the mesh as Rvcg reads it."""
    import numpy as np

    from ..errors import MeshError
    from ..mesh.rvcg import rvcg_read
    from ..prep import cutting

    if args.operation == "crop":
        from ..metrics.networks import face_values

        read = rvcg_read(mesh)
        values = face_values(read, args.by)
        return cutting.crop_by_value(read, values, args.above, args.below)
    if args.operation == "border":
        border = cutting.border_faces(mesh)
        if args.remove:
            border = np.setdiff1d(np.arange(len(mesh.faces)), border)
        return cutting.crop(mesh, border)
    kept, other = cutting.kept_side(mesh, args.plane, args.keep)
    if args.other is not None:
        if other is None:
            raise MeshError(f"no face lies on the other side of {args.plane}", args.input)
        if args.other.suffix.lower() != ".ply":
            raise ParameterError(f"{args.other}: prep writes binary PLY; name it .ply")
        args.other_side = other
    return kept


def run_protocol(args) -> int:
    from ..prep.protocols import listing, protocol_named

    if args.list:
        if args.name is not None:
            raise ParameterError("prep protocol --list takes no NAME, IN or OUT")
        print(listing())
        return 0
    if args.output is None:
        raise ParameterError("prep protocol needs NAME IN OUT (or --list)")
    protocol_named(args.name)
    return run_prep(args)


def run_view(args) -> int:
    from ..inspection.view import energy_figure, write_page
    from ..mesh.formats import load_mesh

    if args.output.suffix.lower() not in (".html", ".htm"):
        raise ParameterError(f"{args.output}: view writes an HTML page; name it .html")
    figure, _ = energy_figure(
        load_mesh(args.mesh),
        args.bandwidth,
        args.distance,
        args.metric,
        workers=options.available_cores(),
    )
    write_page(figure, args.output, args.js)
    print(f"{args.output}: page of {args.mesh}", file=sys.stderr)
    return 0


def run_map(args) -> int:
    from ..inspection.maps import map_of
    from ..mesh.formats import load_mesh

    angles = None if args.angles is None else tuple(args.angles)
    edj = None if args.edj is None else load_mesh(args.edj)
    map_of(
        load_mesh(args.mesh),
        args.metric,
        args.output,
        args.orient,
        args.bandwidth,
        args.distance,
        options.available_cores(),
        view=args.view,
        angles=angles,
        log=args.log,
        dpi=args.dpi,
        units=args.units,
        edj=edj,
        ray=args.ray,
    )
    print(f"{args.output}: map of {args.mesh} ({args.metric})", file=sys.stderr)
    return 0


def run_synth(args) -> int:
    from ..mesh.formats import save_ply
    from ..study.synthetic import sin_surface, synthetic_sample

    if args.kind == "sin":
        save_ply(args.output, sin_surface(args.points, args.seed))
        print(f"{args.output}: synthetic sin-surface of {args.points} points", file=sys.stderr)
    else:
        sheet = synthetic_sample(args.output, args.seed, args.individuals, args.faces)
        print(f"{sheet}: synthetic sample sheet", file=sys.stderr)
    return 0


def run_compare(args) -> int:
    """Group effects with the phylogeny (`dnekit.study.compare`): the table of every trait,
    with --contrasts the pairs' and with --record the run record, all written or none."""
    import shlex
    import warnings

    from ..study.compare import MODELS, compare, read_trait_table
    from ..study.trees import TreeWarning

    table = read_trait_table(args.table, args.sheet)
    traits = [t.strip() for t in args.traits.split(",")] if args.traits else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TreeWarning)
        result, pairs, matched = compare(
            table, args.tree, args.taxon, args.group, traits, args.permutations, args.seed
        )
    for warning in caught:
        print(f"dnekit: warning: {warning.message}", file=sys.stderr)
    if matched["missing"]:
        print(
            f"dnekit: warning: {len(matched['missing'])} taxa of {args.table} are not in the "
            f"tree and are left out: {', '.join(map(str, matched['missing']))}",
            file=sys.stderr,
        )
    if matched["constant"]:
        print(f"dnekit: columns of one value, not compared: {', '.join(matched['constant'])}",
              file=sys.stderr)  # fmt: skip
    unused = matched["unused"]
    if unused:
        shown = ", ".join(unused[:20]) + (
            f" and {len(unused) - 20} more" if len(unused) > 20 else ""
        )
        print(f"dnekit: {len(unused)} tips of the tree have no specimens (pruned): {shown}",
              file=sys.stderr)  # fmt: skip
    extra = []
    if args.contrasts is not None:
        extra.append((args.contrasts, batch.csv_bytes(pairs.to_dict("records"))))
    if args.record is not None:
        left_out = (*_NOT_SETTINGS, "table", "tree", "contrasts", "action")
        settings = {
            k: str(v) if isinstance(v, Path) else v
            for k, v in vars(args).items()
            if k not in left_out
        }
        files = [str(p) for p in (args.table, args.tree, args.sheet) if p is not None]
        record = batch.run_record(
            files, {}, settings, [shlex.join(["dnekit", *args.command_words])]
        )
        record["models"] = MODELS
        record["phylogeny"] = {k: v for k, v in matched.items() if k not in ("means", "phylogeny")}
        extra.append((args.record, batch.record_bytes(record)))
    batch.write_table(result.to_dict("records"), args.output, extra)
    print(
        f"{args.output}: {len(result)} traits over {len(matched['taxa'])} taxa "
        f"({result['n_specimens'].iloc[0]} specimens)",
        file=sys.stderr,
    )
    return 0
