"""The `dnekit` command line.

Every command computes all its meshes before it writes anything, and writes its tables
atomically: a bad file stops the command with a one-line message and no output, or, with
--keep-going, is reported while the good files' rows are still written (exit status 1).
"""

from __future__ import annotations

import argparse
import atexit
import csv
import io
import math
import os
import signal
import sys
import warnings
from pathlib import Path

from . import __version__
from .distances import DISTANCES
from .errors import DnekitError
from .metrics import METRICS, RFI_PRESETS, Metric
from .metrics import number as _number
from .presets import (
    ARIADNE_ENGINES,
    ARIADNE_MAX_SECONDS,
    DECIMATION_METHODS,
    JS_MODES,
    MAP_LAYERS,
    MAP_VIEWS,
    NOISE_FRAMES,
    OPC_PRESETS,
    ORIENTATIONS,
    PAPER_BANDWIDTH,
    REMESH_METHODS,
    SMOOTHING_METHODS,
    STAGED_INTERMEDIATE_FACTOR,
    VIEW_METRICS,
    real,
)
from .writing import write_all_atomically, write_atomically


class Terminated(BaseException):
    """SIGTERM, raised like Ctrl-C so that every temporary file and worker is cleaned up."""


_MAIN_PROCESS = os.getpid()


def _terminate(signum, frame):
    # A worker forked before it set up its own handlers ends at once, quietly.
    if os.getpid() != _MAIN_PROCESS:
        os._exit(128 + signum)
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "run"):
        parser.print_help()
        return 2
    global _MAIN_PROCESS
    _MAIN_PROCESS = os.getpid()
    previous = signal.signal(signal.SIGTERM, _terminate)
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _one_line_warning
        try:
            _check_arguments(args)
            return args.run(args)
        except KeyboardInterrupt:
            print("dnekit: interrupted; nothing was written", file=sys.stderr)
            return 130
        except Terminated:
            print("dnekit: terminated; nothing was written", file=sys.stderr)
            return 143
        except DnekitError as error:
            if args.debug:
                raise
            print(f"dnekit: error: {error}", file=sys.stderr)
            return 1
        except OSError as error:
            if args.debug:
                raise
            where = f"{error.filename}: " if error.filename else ""
            print(f"dnekit: error: {where}{error.strerror or error}", file=sys.stderr)
            return 1
        finally:
            signal.signal(signal.SIGTERM, previous)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dnekit", description="Dental topography metrics on triangle meshes."
    )
    parser.add_argument("--version", action="version", version=f"dnekit {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback of an error")
    parser.set_defaults(debug=False)
    commands = parser.add_subparsers(title="commands")

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("meshes", nargs="+", metavar="MESH", help="PLY, OBJ, STL or OFF files")
    common.add_argument("--output", "-o", type=Path, help="CSV file (default: standard output)")
    common.add_argument(
        "--keep-going",
        action="store_true",
        help="on a bad file, report it and still write the other files' rows",
    )

    check = commands.add_parser(
        "check",
        help="what each mesh file is, before measuring: topology, size, metrics that apply",
        description="One CSV row per file: whether it can be measured (and if not, why), its "
        "pieces, boundary loops, non-manifold edges and vertices, flipped, duplicate and "
        "degenerate faces, what molaR's reading drops, which way its crown faces, its size "
        "and likely unit, and whether each metric applies; a readable summary on standard "
        "error. Exit status 0 when every file can be measured, 1 otherwise.",
    )
    check.add_argument("meshes", nargs="+", metavar="MESH", help="PLY, OBJ, STL or OFF files")
    check.add_argument("--output", "-o", type=Path, help="CSV file (default: standard output)")
    check.set_defaults(run=_run_check)

    aria = commands.add_parser(
        "ariadne",
        parents=[common],
        help="ariaDNE (weighted-PCA Dirichlet energy of the normal)",
        description="ariaDNE of each mesh for each bandwidth, one CSV row per mesh and "
        "bandwidth. Bandwidths are in the unit-area frame of the cleaned mesh.",
    )
    _ariadne_options(aria)
    aria.add_argument(
        "--per-vertex",
        type=Path,
        metavar="DIR",
        help="also write each mesh's per-vertex curvature and local energy here",
    )
    aria.set_defaults(run=_run_ariadne)

    dne = commands.add_parser(
        "dne",
        parents=[common],
        help="DNE as molaR, MorphoTester or doolkit compute it",
        description="Dirichlet normal energy (Bunn et al. 2011), one row per mesh.",
    )
    _dne_options(dne)
    dne.set_defaults(run=_run_dne)

    rfi = commands.add_parser(
        "rfi",
        parents=[common],
        help="relief index (occlusal plane in XY)",
        description="Boyer's relief index ln(sqrt(A3D)/sqrt(A2D)), the ratio A3D/A2D (Ungar "
        "and Williamson's RFI, MorphoTester's), and doolkit's occlusal relief gamma; the "
        "mesh must have its occlusal plane in XY.",
    )
    rfi.add_argument(
        "--preset",
        dest="rfi_preset",
        choices=tuple(RFI_PRESETS),
        default="exact",
        help="the footprint: exact union of the projected triangles (default), "
        "molaR 6.0's alpha hull, MorphoTester's pixel count, or doolkit 1.42's concave "
        "hull (--footprint convex: its convex hull)",
    )
    _rfi_options(rfi)
    _orient_option(rfi)
    rfi.set_defaults(run=_run_rfi)

    opcr = commands.add_parser(
        "opcr",
        parents=[common],
        help="orientation patch count rotated (occlusal plane in XY)",
        description="OPC averaged over rotations about Z, as molaR or MorphoTester counts it.",
    )
    opcr.add_argument(
        "--preset",
        dest="opc_preset",
        choices=tuple(OPC_PRESETS),
        default=None,
        help="molaR's, MorphoTester's or doolkit's way of counting patches "
        "(default molar; --opc-preset is the same)",
    )
    _opcr_options(opcr)
    _orient_option(opcr)
    opcr.set_defaults(run=_run_opcr)

    maps = commands.add_parser(
        "map",
        help="a still map of one layer for papers (PNG, SVG or PDF)",
        description="Render one layer of `dnekit view` (what a metric counted) as a still "
        "picture: a camera preset or given angles, an orthographic camera, a colour bar with "
        "units or categories with counts, a scale bar in the file's units; the same bytes "
        "for the same input.",
    )
    maps.add_argument("mesh", type=Path, metavar="MESH")
    maps.add_argument("--output", "-o", type=Path, required=True, help="FILE.png, .svg or .pdf")
    maps.add_argument("--metric", choices=MAP_LAYERS, default=MAP_LAYERS[0], help="the layer")
    maps.add_argument("--view", choices=tuple(MAP_VIEWS), default="occlusal")
    maps.add_argument(
        "--angles",
        nargs=2,
        type=real,
        metavar=("ELEVATION", "AZIMUTH"),
        help="the camera's elevation and azimuth in degrees, instead of --view",
    )
    maps.add_argument("--log", action="store_true", help="a logarithmic colour scale")
    maps.add_argument("--dpi", type=_at_least_one, default=300)
    maps.add_argument("--units", default="mm", help="the file's units, for the scale bar")
    maps.add_argument(
        "--bandwidth",
        "-e",
        type=real,
        default=PAPER_BANDWIDTH,
        metavar="E",
        help=f"ariaDNE bandwidth (default {PAPER_BANDWIDTH:g})",
    )
    maps.add_argument("--distance", choices=DISTANCES, default=DISTANCES[0])
    maps.add_argument(
        "--orient",
        choices=ORIENTATIONS,
        default="cervix",
        help="cervix (default): turn the crown by its cervical margin first, so that the views "
        "are occlusal and from the sides; none: as it lies",
    )
    maps.set_defaults(run=_run_map)

    view = commands.add_parser(
        "view",
        help="an interactive 3D page of a mesh coloured by local energy",
        description="Write an offline HTML page showing the mesh coloured by ariaDNE's local "
        "energy per vertex, DNE's per face, or ariaDNE's convex / concave split (buttons "
        "switch between them; hovering shows the value).",
    )
    view.add_argument("mesh", type=Path, metavar="MESH")
    view.add_argument("--output", "-o", type=Path, required=True, help="HTML page to write")
    view.add_argument(
        "--metric",
        choices=VIEW_METRICS,
        default=VIEW_METRICS[0],
        help="the colouring shown first (default ariadne)",
    )
    view.add_argument(
        "--bandwidth",
        "-e",
        type=real,
        default=PAPER_BANDWIDTH,
        metavar="E",
        help=f"ariaDNE bandwidth (default {PAPER_BANDWIDTH:g})",
    )
    view.add_argument("--distance", choices=DISTANCES, default=DISTANCES[0])
    view.add_argument(
        "--js",
        choices=JS_MODES,
        default=JS_MODES[0],
        help="embed plotly's JavaScript (one self-contained file, default) or "
        "write it once beside the page as plotly.min.js, shared by every page "
        "in that folder",
    )
    view.set_defaults(run=_run_view)

    prep = commands.add_parser(
        "prep", help="mesh preparation: decimate, smooth, noise, remesh, repair, protocol"
    )
    operations = prep.add_subparsers(title="operations")
    io_arguments = argparse.ArgumentParser(add_help=False)
    io_arguments.add_argument("input", type=Path, metavar="IN")
    io_arguments.add_argument(
        "output", type=Path, metavar="OUT", help="binary PLY to write (never the input)"
    )
    decimate = operations.add_parser(
        "decimate", parents=[io_arguments], help="simplify to a face count"
    )
    decimate.add_argument("--faces", type=int, required=True)
    decimate.add_argument("--method", choices=DECIMATION_METHODS, default=DECIMATION_METHODS[0])
    decimate.add_argument(
        "--intermediate-factor",
        type=float,
        metavar="F",
        help=f"staged only: fast-simplification down to F times --faces, then the quadric "
        f"(default {STAGED_INTERMEDIATE_FACTOR:g}; larger is closer to the quadric alone "
        "and slower, docs/performance.md)",
    )
    decimate.set_defaults(run=_run_prep, operation="decimate")
    smooth = operations.add_parser("smooth", parents=[io_arguments], help="smooth")
    smooth.add_argument(
        "--method",
        default="hc_laplacian",
        choices=SMOOTHING_METHODS,
    )
    smooth.add_argument("--iterations", type=int, default=3)
    smooth.add_argument(
        "--step",
        type=real,
        help="lambda (laplacian 0.6, taubin 0.5) or implicit fairing step (0.1)",
    )
    smooth.set_defaults(run=_run_prep, operation="smooth")
    noise = operations.add_parser("noise", parents=[io_arguments], help="uniform noise")
    noise.add_argument("--amplitude", type=real, required=True)
    noise.add_argument("--seed", type=_seed, required=True)
    noise.add_argument("--frame", choices=NOISE_FRAMES, default=NOISE_FRAMES[0])
    noise.set_defaults(run=_run_prep, operation="noise")
    remesh = operations.add_parser(
        "remesh", parents=[io_arguments], help="a different triangulation of the same surface"
    )
    remesh.add_argument("--seed", type=_seed, required=True)
    # correspondence needs a donor mesh: the workflow's re-meshing, not this command's.
    remesh_methods = tuple(m for m in REMESH_METHODS if m != "correspondence")
    remesh.add_argument("--method", choices=remesh_methods, default=remesh_methods[0])
    remesh.set_defaults(run=_run_prep, operation="remesh")
    orient = operations.add_parser(
        "orient",
        parents=[io_arguments],
        help="wind every face like its neighbours (a mesh with flipped faces)",
    )
    orient.set_defaults(run=_run_prep, operation="orient")
    repair = operations.add_parser(
        "repair",
        parents=[io_arguments],
        help="repair what can be repaired: flipped, duplicate and degenerate faces, "
        "non-manifold edges and vertices, unreferenced vertices (prints what it changed)",
    )
    repair.set_defaults(run=_run_prep, operation="repair")
    protocol = operations.add_parser(
        "protocol",
        help="a published preparation protocol (--list shows them, with their steps)",
        description="Prepare a mesh by a registered protocol: dnekit prep protocol NAME IN OUT; "
        "dnekit prep protocol --list prints every protocol, its citation and steps, and "
        "which parameters are dnekit's choice where the publication leaves them open.",
    )
    protocol.add_argument("--list", action="store_true", help="list the protocols")
    protocol.add_argument("name", nargs="?", metavar="NAME")
    protocol.add_argument("input", nargs="?", type=Path, metavar="IN")
    protocol.add_argument(
        "output", nargs="?", type=Path, metavar="OUT", help="binary PLY to write (never the input)"
    )
    protocol.set_defaults(run=_run_protocol, operation="protocol")

    synth = commands.add_parser("synth", help="synthetic specimens (labelled synthetic)")
    kinds = synth.add_subparsers(title="kinds")
    sin = kinds.add_parser("sin", help="the paper's Delaunay sin-surface")
    sin.add_argument("output", type=Path, metavar="OUT")
    sin.add_argument("--seed", type=_seed, required=True)
    sin.add_argument("--points", type=int, default=2000)
    sin.set_defaults(run=_run_synth, kind="sin")
    molars = kinds.add_parser("molars", help="the 7-genus synthetic molar sample")
    molars.add_argument("output", type=Path, metavar="OUTDIR")
    molars.add_argument("--seed", type=_seed, required=True)
    molars.add_argument("--individuals", type=int, default=10)
    molars.add_argument("--faces", type=int, default=60_000)
    molars.set_defaults(run=_run_synth, kind="molars")

    for metric in METRICS.values():
        if metric.command is not None:
            _metric_command(commands, common, metric)

    metrics = commands.add_parser(
        "metrics", parents=[common], help="several metrics, one wide row per mesh"
    )
    metrics.add_argument(
        "--metrics",
        default="ariadne,dne,rfi,opcr",
        help="comma-separated, from " + ", ".join(METRICS) + ", or all "
        "(default ariadne,dne,rfi,opcr)",
    )
    _ariadne_options(metrics)
    _dne_options(metrics, shared=True)
    metrics.add_argument(
        "--rfi-preset",
        dest="rfi_preset",
        choices=tuple(RFI_PRESETS),
        default="exact",
        help="RFI's footprint (default exact)",
    )
    _rfi_options(metrics)
    _opcr_options(metrics)
    taken = {"opc_preset", "min_faces"}
    for metric in METRICS.values():
        for option in metric.options:
            if option.dest not in taken:
                metrics.add_argument(
                    *(option.shared_flags or option.flags), dest=option.dest, **option.keywords
                )
                taken.add(option.dest)
    _orient_option(metrics)
    metrics.set_defaults(run=_run_metrics)
    return parser


def _metric_command(commands, common, metric: Metric) -> None:
    """The command of a registered metric: its options, --orient where it needs the crown
    upright, one row per mesh."""
    command = commands.add_parser(
        metric.command,
        parents=[common],
        help=metric.summary,
        description=metric.summary + ", one row per mesh.",
    )
    for option in metric.options:
        command.add_argument(*option.flags, dest=option.dest, **option.keywords)
    if metric.needs_orientation:
        _orient_option(command)
    command.set_defaults(run=_run_metric, metric=metric.name)


def _ariadne_options(parser):
    parser.add_argument(
        "--bandwidth",
        "-e",
        nargs="+",
        type=real,
        default=[PAPER_BANDWIDTH],
        metavar="E",
        help="ariaDNE bandwidths epsilon (default 0.08)",
    )
    parser.add_argument("--distance", choices=DISTANCES, default=DISTANCES[0])
    parser.add_argument(
        "--cut-thresh",
        type=real,
        default=0.0,
        help="weights not above this are ignored (default 0)",
    )
    parser.add_argument(
        "--tolerance",
        type=real,
        default=None,
        help="weights below this are dropped (default 1e-16; 0 = none)",
    )
    parser.add_argument(
        "--engine",
        choices=ARIADNE_ENGINES,
        default=ARIADNE_ENGINES[0],
        help="auto (default): the faster of direct and nufft per bandwidth, by a cost "
        "model; direct: the compiled kernels; numpy: the reference; nufft: Gauss "
        "transforms, Euclidean only, within 1e-9 of direct",
    )
    parser.add_argument(
        "--max-seconds",
        type=real,
        default=ARIADNE_MAX_SECONDS,
        help="refuse, with the estimate, an ariaDNE run expected to take longer "
        f"(default {ARIADNE_MAX_SECONDS:g}; inf: no limit)",
    )
    parser.add_argument(
        "--workers",
        "--jobs",
        "-j",
        dest="workers",
        type=_at_least_one,
        default=_available_cores(),
        help="threads sharing the work (default: all cores; --jobs is the same)",
    )


def _dne_options(parser, shared: bool = False):
    from .dne import BOUNDARY_MODES, DNE_PRESETS, DOOLKIT_RANGE, OUTLIER_BY, OUTLIER_MODES

    parser.add_argument(
        "--preset",
        choices=DNE_PRESETS,
        default="molar",
        help="molaR 6.0 DNE() defaults, MorphoTester 1.1.1, or doolkit 1.42's dne() "
        "(default molar)",
    )
    parser.add_argument(
        *(("--dne-range",) if shared else ("--range", "--dne-range")),
        dest="dne_range",
        type=real,
        default=None,
        help=f"doolkit's range: faces at or above this quantile of energy count 0 "
        f"(default {DOOLKIT_RANGE}; --preset doolkit only)",
    )
    parser.add_argument(
        "--boundary",
        choices=BOUNDARY_MODES,
        help="boundary faces to exclude (default: the preset's)",
    )
    parser.add_argument(
        "--outliers",
        type=real,
        metavar="PERCENT",
        help="percent of highest energies dropped (default 0.1)",
    )
    parser.add_argument("--outlier-by", choices=OUTLIER_BY)
    parser.add_argument("--outlier-mode", choices=OUTLIER_MODES)


def _orient_option(parser):
    parser.add_argument(
        "--orient",
        choices=ORIENTATIONS,
        default="none",
        help="none: measure the mesh as it lies (occlusal plane in XY, crown "
        "up); cervix: first turn it so that the plane of its cervical margin "
        "is XY and the crown faces +Z (the rotation is written out)",
    )


def _rfi_options(parser):
    from .rfi import DOOLKIT_FOOTPRINTS, MOLAR_ALPHA, PROJECTIONS

    parser.add_argument(
        "--projection",
        choices=PROJECTIONS,
        default=None,
        help="the footprint, overriding the preset's: exact, raster "
        "(MorphoTester's pixels), alpha_hull (molaR's), concave_hull or convex_hull "
        "(doolkit's)",
    )
    parser.add_argument(
        "--footprint",
        choices=DOOLKIT_FOOTPRINTS,
        default=None,
        help="doolkit's hull under the doolkit preset: concave (its default on Linux, "
        "concaveman's) or convex (grDevices' chull, its default on macOS)",
    )
    parser.add_argument(
        "--alpha",
        type=real,
        default=MOLAR_ALPHA,
        help=f"alpha of molaR's alpha hull, in its scaled frame (default "
        f"{MOLAR_ALPHA}, molaR 6.0's)",
    )


def _opcr_options(parser):
    parser.add_argument(
        "--opc-preset",
        choices=tuple(OPC_PRESETS),
        default=None,
        help="how patches are counted (default: the --preset of DNE, molar)",
    )
    parser.add_argument("--steps", type=int, default=8, help="rotations (default 8)")
    parser.add_argument(
        "--step-degrees", type=real, default=5.625, help="degrees per rotation (default 5.625)"
    )
    parser.add_argument(
        "--min-faces",
        type=int,
        default=None,
        help="smallest counted patch (default: molaR 3, MorphoTester 5)",
    )


def _seed(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is a whole number of at least 0, got {value}")
    return value


def _at_least_one(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _check_arguments(args) -> None:
    """Refuse, before any work, outputs that would overwrite an input or cannot be written,
    and duplicated bandwidths."""
    from .errors import ParameterError

    inputs = [Path(p) for p in getattr(args, "meshes", [])]
    for single in ("input", "mesh"):
        if getattr(args, single, None) is not None:
            inputs.append(getattr(args, single))
    # synth molars writes a folder; prep's OUT is positional.
    label = "OUT" if hasattr(args, "input") else "--output"
    outputs = (
        [] if getattr(args, "kind", None) == "molars" else [(label, getattr(args, "output", None))]
    )
    for option, target in outputs:
        if target is None or (label == "--output" and str(target) == "-"):
            continue
        target = Path(target)
        for source in inputs:
            if _same_file(source, target):
                raise ParameterError(f"{target}: {option} would overwrite the input {source}")
        if target.is_dir():
            raise ParameterError(f"{target}: {option} is a directory, not a file")
        _check_writable_parent(target, option)
    per_vertex = getattr(args, "per_vertex", None)
    if per_vertex is not None:
        if per_vertex.exists() and not per_vertex.is_dir():
            raise ParameterError(f"{per_vertex}: --per-vertex must be a directory")
        _check_writable_parent(per_vertex / "x", "--per-vertex")
        output = getattr(args, "output", None)
        for mesh, name in per_vertex_names(args.meshes).items():
            planned = per_vertex / name
            if (
                output is not None
                and str(output) != "-"
                and (
                    os.path.abspath(planned) == os.path.abspath(output)
                    or _same_file(planned, Path(output))
                )
            ):
                raise ParameterError(
                    f"{output}: --output is also the per-vertex table of "
                    f"{mesh} in --per-vertex {per_vertex}"
                )
            for source in inputs:
                if _same_file(source, planned):
                    raise ParameterError(
                        f"{planned}: the per-vertex table of {mesh} would "
                        f"overwrite the input {source}"
                    )
    bandwidths = getattr(args, "bandwidth", None) or []
    bandwidths = bandwidths if isinstance(bandwidths, list) else [bandwidths]
    for bandwidth in bandwidths:
        if not math.isfinite(bandwidth) or bandwidth <= 0:
            raise ParameterError(
                f"--bandwidth: a bandwidth must be a positive number, got {bandwidth}"
            )
    repeated = sorted({b for b in bandwidths if bandwidths.count(b) > 1})
    if repeated:
        raise ParameterError(f"--bandwidth {_number(repeated[0])} is given twice")


def _same_file(first: Path, second: Path) -> bool:
    """Whether two paths name one file (through '..', symbolic or hard links)."""
    try:
        return second.exists() and first.exists() and os.path.samefile(first, second)
    except OSError:
        return False


def _check_writable_parent(target: Path, option: str) -> None:
    from .errors import ParameterError

    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError(f"{target}: {option} lies under {ancestor}, which is a file")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ParameterError(f"{target}: {option} cannot be written ({ancestor} is not writable)")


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


def _available_cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"dnekit: warning: {message}", file=sys.stderr)


def _run_table(args, rows_for, more_outputs=None) -> int:
    """Call rows_for(path) for every mesh, then write all rows at once, together with the
    (path, bytes) that more_outputs() gives, all or none."""
    from tqdm import tqdm

    rows, failed = [], False
    # A progress bar only where someone watches it (a terminal), never in a log file.
    progress = tqdm(
        args.meshes,
        unit="mesh",
        file=sys.stderr,
        disable=len(args.meshes) < 2 or not sys.stderr.isatty(),
    )
    for path in progress:
        try:
            rows.extend(rows_for(path))
        except DnekitError as error:
            if not args.keep_going:
                raise
            failed = True
            progress.clear()
            print(f"dnekit: error: {error}", file=sys.stderr)
    if rows:
        extra = more_outputs() if more_outputs is not None else []
        if args.output is None or str(args.output) == "-":
            write_all_atomically(extra)
            write_csv(None, rows)
        else:
            write_all_atomically([(Path(args.output), csv_bytes(rows)), *extra])
    return 1 if failed or not rows else 0


def _ariadne_results(args, path):
    from .ariadne import DEFAULT_TOLERANCE, ariadne
    from .formats import load_mesh

    tolerance = DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    return ariadne(
        load_mesh(path),
        args.bandwidth,
        args.distance,
        cut_thresh=args.cut_thresh,
        tolerance=tolerance,
        workers=args.workers,
        engine=args.engine,
        max_seconds=args.max_seconds,
    )


def _run_check(args) -> int:
    from .check import check_file, measurable, summary_lines

    rows = [check_file(path) for path in args.meshes]
    write_csv(args.output, rows)
    print("\n".join(summary_lines(rows)), file=sys.stderr)
    return 0 if all(measurable(row) for row in rows) else 1


def _run_ariadne(args) -> int:
    per_vertex = {}

    def rows_for(path):
        results = _ariadne_results(args, path)
        if args.per_vertex is not None:
            per_vertex[path] = results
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

    def tables():
        names = per_vertex_names(args.meshes)
        return [
            (args.per_vertex / names[path], csv_bytes(_vertex_rows(results)))
            for path, results in per_vertex.items()
        ]

    return _run_table(args, rows_for, tables if args.per_vertex is not None else None)


def _load(path, metric: Metric, args):
    return _read(path, metric.reads_as_rvcg(args))


def _read(path, as_rvcg: bool, loaded=None):
    """The mesh of a file (or the file's mesh `loaded` already), read as Rvcg reads it for
    molaR's and doolkit's presets: Rvcg's single precision also rounds what the file
    declares in single precision, so one reading serves both."""
    from .formats import load_mesh
    from .rvcg import rvcg_read

    mesh = load_mesh(path) if loaded is None else loaded
    return rvcg_read(mesh) if as_rvcg else mesh


def _run_dne(args) -> int:
    metric = METRICS["dne"]
    return _run_table(
        args,
        lambda path: [
            {"file": path, "preset": args.preset, **metric.columns(_load(path, metric, args), args)}
        ],
    )


def _oriented(args, mesh):
    """The mesh as RFI and OPCR see it, and the orientation columns: turned by its cervix
    (`--orient cervix`), or as it lies, with a warning when its crown faces -Z."""
    from .orient import cervix_orientation, faces_down

    if args.orient == "cervix":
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


def _preset_column(metric: Metric, args) -> dict:
    """The preset a metric's row was computed with, for metrics that have presets."""
    for option in metric.options:
        if option.dest.endswith("preset"):
            return {"preset": getattr(args, option.dest) or "molar"}
    return {}


def _metric_row(metric: Metric, args, path) -> dict:
    from .errors import MeshError

    mesh = _load(path, metric, args)
    reason = metric.not_applicable(_is_closed(mesh), getattr(args, "orient", "none"))
    if reason is not None:
        raise MeshError(reason, mesh.path)
    if not metric.needs_orientation:
        return metric.columns(mesh, args)
    upright, orientation = _oriented(args, mesh)
    return {**metric.columns(upright, args), **orientation}


def _is_closed(mesh) -> bool:
    from .geometry import boundary_edges

    return len(boundary_edges(mesh.faces)) == 0


def _empty_columns(metric: Metric, args) -> dict:
    """A metric's columns with no values, for a mesh it does not apply to: the columns it
    gives on a small dome (an open hemisphere) with the same options."""
    from .mesh import Mesh
    from .shapes import hemisphere

    columns = metric.columns(Mesh(*hemisphere(8, 24), path="<dome>"), args)
    if metric.needs_orientation:
        columns.update(orient=getattr(args, "orient", "none"), rotation="")
    return dict.fromkeys(columns, "")


def _run_metric(args) -> int:
    metric = METRICS[args.metric]
    return _run_table(
        args,
        lambda path: [
            {"file": path, **_preset_column(metric, args), **_metric_row(metric, args, path)}
        ],
    )


def _run_rfi(args) -> int:
    metric = METRICS["rfi"]
    args.workers = _available_cores()

    def rows_for(path):
        row = {"file": path, "preset": args.rfi_preset, **_metric_row(metric, args, path)}
        # Guy's gamma is doolkit's: measured on the file as doolkit reads it, whatever
        # the footprint, so that it equals `metrics --metrics gamma`.
        gamma = _metric_row(METRICS["gamma"], args, path)["gamma"]
        columns = list(row)
        columns.insert(columns.index("rfi_ungar") + 1, "gamma")
        row["gamma"] = gamma
        return [{name: row[name] for name in columns}]

    return _run_table(args, rows_for)


def _run_opcr(args) -> int:
    metric = METRICS["opcr"]
    return _run_table(args, lambda path: [{"file": path, **_metric_row(metric, args, path)}])


def _chosen_metrics(text: str) -> list[str]:
    from .errors import ParameterError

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


def _run_metrics(args) -> int:
    chosen = [METRICS[name] for name in _chosen_metrics(args.metrics)]

    def rows_for(path):
        row = {"file": path}
        meshes, upright, skipped, closed = {}, {}, {}, {}
        loaded = None
        for metric in chosen:
            rounded = metric.reads_as_rvcg(args)
            if rounded not in meshes:
                loaded = loaded or _read(path, False)
                meshes[rounded] = _read(path, rounded, loaded)
                closed[rounded] = _is_closed(meshes[rounded])
            mesh = meshes[rounded]
            reason = metric.not_applicable(closed[rounded], args.orient)
            if reason is not None:
                skipped.setdefault(reason, []).append(metric.name)
                row.update({k: v for k, v in _empty_columns(metric, args).items() if k not in row})
            elif metric.needs_orientation:
                if rounded not in upright:
                    upright[rounded] = _oriented(args, mesh)
                mesh, orientation = upright[rounded]
                row.update(metric.columns(mesh, args))
                row.update(orientation)
            else:
                row.update(metric.columns(mesh, args))
        if skipped:
            warnings.warn(
                f"{path}: not measured (left empty): "
                + "; ".join(f"{', '.join(names)}: {reason}" for reason, names in skipped.items()),
                stacklevel=2,
            )
        return [row]

    return _run_table(args, rows_for)


def _run_prep(args) -> int:
    from . import prep
    from .errors import ParameterError
    from .formats import load_mesh, save_ply

    if args.output.suffix.lower() != ".ply":
        raise ParameterError(f"{args.output}: prep writes binary PLY; name the output .ply")
    mesh = load_mesh(args.input, check_winding=args.operation not in ("orient", "repair"))
    if args.operation == "orient":
        result, turned = prep.orient_coherently(mesh)
        print(f"{args.input}: {_count(turned, 'face', 'faces')} turned", file=sys.stderr)
    elif args.operation == "repair":
        from .repair import repair

        result, report = repair(mesh)
        changes = report.changes()
        print(
            f"{args.input}: {'; '.join(changes) if changes else 'nothing to repair'}",
            file=sys.stderr,
        )
    elif args.operation == "decimate":
        if args.intermediate_factor is not None and args.method != "staged":
            raise ParameterError("--intermediate-factor applies to --method staged only")
        result = prep.decimate(mesh, args.faces, args.method, args.intermediate_factor)
    elif args.operation == "smooth":
        result = prep.smooth(mesh, args.method, args.iterations, args.step)
    elif args.operation == "noise":
        result = prep.add_uniform_noise(mesh, args.amplitude, args.seed, args.frame)
    elif args.operation == "protocol":
        from .protocols import apply_protocol

        result, steps = apply_protocol(mesh, args.name)
        for line in steps:
            print(f"{args.input}: {line}", file=sys.stderr)
    else:
        result = prep.remesh(mesh, args.seed, args.method)
    save_ply(args.output, result)
    print(
        f"{args.output}: {_count(result.n_vertices, 'vertex', 'vertices')}, "
        f"{_count(result.n_faces, 'face', 'faces')}",
        file=sys.stderr,
    )
    return 0


def _run_protocol(args) -> int:
    from .errors import ParameterError
    from .protocols import listing, protocol_named

    if args.list:
        if args.name is not None:
            raise ParameterError("prep protocol --list takes no NAME, IN or OUT")
        print(listing())
        return 0
    if args.output is None:
        raise ParameterError("prep protocol needs NAME IN OUT (or --list)")
    protocol_named(args.name)
    return _run_prep(args)


def _run_view(args) -> int:
    from .errors import ParameterError
    from .formats import load_mesh
    from .view import energy_figure, write_page

    if args.output.suffix.lower() not in (".html", ".htm"):
        raise ParameterError(f"{args.output}: view writes an HTML page; name it .html")
    figure, _ = energy_figure(
        load_mesh(args.mesh), args.bandwidth, args.distance, args.metric, workers=_available_cores()
    )
    write_page(figure, args.output, args.js)
    print(f"{args.output}: page of {args.mesh}", file=sys.stderr)
    return 0


def _run_map(args) -> int:
    from .formats import load_mesh
    from .maps import map_of

    angles = None if args.angles is None else tuple(args.angles)
    map_of(
        load_mesh(args.mesh),
        args.metric,
        args.output,
        args.orient,
        args.bandwidth,
        args.distance,
        _available_cores(),
        view=args.view,
        angles=angles,
        log=args.log,
        dpi=args.dpi,
        units=args.units,
    )
    print(f"{args.output}: map of {args.mesh} ({args.metric})", file=sys.stderr)
    return 0


def _count(n: int, one: str, many: str) -> str:
    return f"{n:,} {one if n == 1 else many}"


def _run_synth(args) -> int:
    from .formats import save_ply
    from .synthetic import sin_surface, synthetic_sample

    if args.kind == "sin":
        save_ply(args.output, sin_surface(args.points, args.seed))
        print(f"{args.output}: synthetic sin-surface of {args.points} points", file=sys.stderr)
    else:
        sheet = synthetic_sample(args.output, args.seed, args.individuals, args.faces)
        print(f"{sheet}: synthetic sample sheet", file=sys.stderr)
    return 0


def _vertex_rows(results) -> list[dict]:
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


def csv_bytes(rows: list[dict]) -> bytes:
    """Rows as CSV text, UTF-8; a file name that is not valid UTF-8 (bytes a file system
    allows) keeps its bytes (surrogate escapes) instead of stopping the write."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue().encode("utf-8", errors="surrogateescape")


def write_csv(path: Path | None, rows: list[dict]) -> None:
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


def run() -> None:
    """The `dnekit` command: `main`, then an exit that skips the interpreter's teardown.

    Once the output is flushed and the exit handlers have run, that teardown only frees
    memory the operating system takes back anyway, object by object; with numba's type
    registries loaded it takes about a tenth of a short command (docs/performance.md).
    An exception leaves by the normal way, with its traceback.
    """
    code = main()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except OSError:
        sys.exit(code)  # a closed pipe: let the interpreter report it as usual
    # The exit handlers (numba's, logging's, ...) as at a normal exit; every file of ours is
    # closed by then (written atomically), so nothing else is left to flush.
    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":
    run()
