"""The `dnekit` command line: its arguments, built from the registries (`dnekit.metrics`,
`dnekit.protocols`) and presets (`dnekit.presets`).

What each command then does is `dnekit.actions`'s; the measuring commands share the batch
layer (`dnekit.batch`) with the app and the workflow's scripts. Every command computes all its
meshes before it writes anything, and writes its tables atomically: a bad file stops the
command with a one-line message and no output, or, with --keep-going, is reported while the
good files' rows are still written (exit status 1).
"""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys
import warnings
from pathlib import Path

from . import __version__, actions, cli_app, cli_prep, options
from .arguments import check_arguments
from .batch import per_vertex_names  # noqa: F401  (where callers have always found it)
from .errors import DnekitError
from .metrics import METRICS, RFI_PRESETS, Metric
from .presets import (
    JS_MODES,
    MAP_LAYERS,
    MAP_VIEWS,
    OPC_PRESETS,
    ORIENTATIONS,
    VIEW_METRICS,
    real,
)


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
    # The words of the command, for a run record (--record).
    args.command_words = list(sys.argv[1:] if argv is None else argv)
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
            check_arguments(args)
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


SPREADSHEET_SAFE_HELP = (
    "write a text cell that begins with =, +, -, @, a tab or a carriage return after an "
    "apostrophe, so that no spreadsheet runs it as a formula (OWASP's rule; numbers are left "
    "as they are)"
)


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"dnekit: warning: {message}", file=sys.stderr)


def _parser() -> argparse.ArgumentParser:
    parser = options.OneLineParser(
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
    common.add_argument("--spreadsheet-safe", action="store_true", help=SPREADSHEET_SAFE_HELP)
    common.add_argument(
        "--record",
        type=Path,
        metavar="FILE",
        help="also write a run record (JSON): versions, the lock's hash, each mesh's SHA-256, "
        "every option, the files that failed, and the command that reproduces the table",
    )
    for add in (
        _check_command,
        _ariadne_command,
        _dne_command,
        _rfi_command,
        _opcr_command,
        _map_command,
        _view_command,
        cli_prep.prep_commands,
        cli_prep.synth_commands,
        cli_app.app_command,
    ):
        add(commands, common)
    for metric in METRICS.values():
        if metric.command is not None:
            _metric_command(commands, common, metric)
    _metrics_command(commands, common)
    return parser


def _check_command(commands, common) -> None:
    """check: what each mesh file is, before measuring."""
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
    check.add_argument("--spreadsheet-safe", action="store_true", help=SPREADSHEET_SAFE_HELP)
    check.set_defaults(run=actions.run_check)


def _ariadne_command(commands, common) -> None:
    """ariadne: one row per mesh and bandwidth, per-vertex tables on request."""
    aria = commands.add_parser(
        "ariadne",
        parents=[common],
        help="ariaDNE (weighted-PCA Dirichlet energy of the normal)",
        description="ariaDNE of each mesh for each bandwidth, one CSV row per mesh and "
        "bandwidth. Bandwidths are in the unit-area frame of the cleaned mesh.",
    )
    options.ariadne_options(aria)
    aria.add_argument(
        "--per-vertex",
        type=Path,
        metavar="DIR",
        help="also write each mesh's per-vertex curvature and local energy here",
    )
    aria.set_defaults(run=actions.run_ariadne)


def _dne_command(commands, common) -> None:
    """dne: molaR's, MorphoTester's or doolkit's DNE."""
    dne = commands.add_parser(
        "dne",
        parents=[common],
        help="DNE as molaR, MorphoTester or doolkit compute it",
        description="Dirichlet normal energy (Bunn et al. 2011), one row per mesh.",
    )
    options.dne_options(dne)
    dne.set_defaults(run=actions.run_dne)


def _rfi_command(commands, common) -> None:
    """rfi: the relief indices, with the footprint of each program."""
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
    options.rfi_options(rfi)
    options.orient_option(rfi)
    rfi.set_defaults(run=actions.run_rfi)


def _opcr_command(commands, common) -> None:
    """opcr: orientation patch count rotated."""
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
    options.opcr_options(opcr)
    options.orient_option(opcr)
    opcr.set_defaults(run=actions.run_opcr)


def _map_command(commands, common) -> None:
    """map: a still picture of one layer."""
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
    maps.add_argument("--dpi", type=options.at_least_one, default=300)
    maps.add_argument("--units", default="mm", help="the file's units, for the scale bar")
    options.bandwidth_option(maps)
    maps.add_argument(
        "--orient",
        choices=ORIENTATIONS,
        default="cervix",
        help="cervix (default): turn the crown by its cervical margin first, so that the views "
        "are occlusal and from the sides; none: as it lies",
    )
    maps.set_defaults(run=actions.run_map)


def _view_command(commands, common) -> None:
    """view: an interactive 3D page."""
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
    options.bandwidth_option(view)
    view.add_argument(
        "--js",
        choices=JS_MODES,
        default=JS_MODES[0],
        help="embed plotly's JavaScript (one self-contained file, default) or "
        "write it once beside the page as plotly.min.js, shared by every page "
        "in that folder",
    )
    view.set_defaults(run=actions.run_view)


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
        options.orient_option(command)
    command.set_defaults(run=actions.run_metric, metric=metric.name)


def _metrics_command(commands, common) -> None:
    """metrics: several metrics, one wide row per mesh; every registered metric's options."""
    metrics = commands.add_parser(
        "metrics", parents=[common], help="several metrics, one wide row per mesh"
    )
    metrics.add_argument(
        "--metrics",
        default="ariadne,dne,rfi,opcr",
        help="comma-separated, from " + ", ".join(METRICS) + ", or all "
        "(default ariadne,dne,rfi,opcr)",
    )
    options.ariadne_options(metrics)
    options.dne_options(metrics, shared=True)
    metrics.add_argument(
        "--rfi-preset",
        dest="rfi_preset",
        choices=tuple(RFI_PRESETS),
        default="exact",
        help="RFI's footprint (default exact)",
    )
    options.rfi_options(metrics)
    options.opcr_options(metrics)
    taken = {"opc_preset", "min_faces"}
    for metric in METRICS.values():
        for option in metric.options:
            if option.dest not in taken:
                metrics.add_argument(
                    *(option.shared_flags or option.flags), dest=option.dest, **option.keywords
                )
                taken.add(option.dest)
    options.orient_option(metrics)
    metrics.set_defaults(run=actions.run_metrics)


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
