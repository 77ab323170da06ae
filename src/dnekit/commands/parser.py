"""The grammar of the `dnekit` command line: every command's arguments, built from the
registries (`dnekit.metrics`, `dnekit.prep.protocols`) and the presets (`dnekit.presets`).

It binds no handler: each command records the name of its action (`args.action`), and
`dnekit.cli` runs it. So the batch layer and the app can read the commands' defaults from
here without importing the actions (which import them).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..metrics import METRICS, RFI_PRESETS, Metric
from ..presets import JS_MODES, MAP_LAYERS, MAP_VIEWS, OPC_PRESETS, ORIENTATIONS, VIEW_METRICS, real
from ..provenance import __version__
from . import options, parser_app, parser_compare, parser_prep

SPREADSHEET_SAFE_HELP = (
    "write a text cell that begins with =, +, -, @, a tab or a carriage return after an "
    "apostrophe, so that no spreadsheet runs it as a formula (OWASP's rule; numbers are left "
    "as they are)"
)


def build_parser() -> argparse.ArgumentParser:
    """The whole grammar of `dnekit`; each command names its action (`args.action`), which
    `dnekit.cli` binds, so that the grammar imports no action."""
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
        _patches_command,
        _thickness_command,
        _plot_command,
        parser_prep.prep_commands,
        parser_prep.synth_commands,
        parser_compare.compare_command,
        parser_app.app_command,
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
    check.set_defaults(action="run_check")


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
    aria.set_defaults(action="run_ariadne")


def _dne_command(commands, common) -> None:
    """dne: molaR's, MorphoTester's or doolkit's DNE."""
    dne = commands.add_parser(
        "dne",
        parents=[common],
        help="DNE as molaR, MorphoTester or doolkit compute it",
        description="Dirichlet normal energy (Bunn et al. 2011), one row per mesh.",
    )
    options.dne_options(dne)
    dne.set_defaults(action="run_dne")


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
    rfi.set_defaults(action="run_rfi")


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
    opcr.set_defaults(action="run_opcr")


def _patches_command(commands, common) -> None:
    """patches: doolkit's polygon networks of any face value."""
    from ..metrics.networks import DEFAULT_MIN_FACES, FACE_VALUES

    patches = commands.add_parser(
        "patches",
        parents=[common],
        help="patches of adjacent faces by any face value, per bin (doolkit's poly.network)",
        description="Cut a face value (doolkit's slope, inclination, orientation, elevation, "
        "angularity, DNE or ARC per face, on the mesh as Rvcg reads it) into equal bins and "
        "count in each the patches of edge-adjacent faces of that bin, as doolkit 1.42's "
        "poly.network() makes them (a bin includes both its ends). One row a bin: its "
        "range, the patches counted, their faces and their area (Rvcg's); --each-patch: one "
        "row a patch.",
    )
    patches.add_argument("--by", required=True, choices=FACE_VALUES, help="the face value")
    patches.add_argument(
        "--bins", type=options.at_least_one, default=1, help="equal bins of the range (default 1)"
    )
    patches.add_argument(
        "--range",
        nargs=2,
        type=real,
        metavar=("LOW", "HIGH"),
        help="the range the bins divide (default: slope 0-90, inclination 0-180, orientation "
        "0-360, the others the faces' smallest to largest value)",
    )
    patches.add_argument(
        "--min-faces",
        type=options.at_least_one,
        default=DEFAULT_MIN_FACES,
        help=f"the smallest counted patch, in faces (doolkit's min.size; default "
        f"{DEFAULT_MIN_FACES})",
    )
    patches.add_argument("--each-patch", action="store_true", help="one row a patch")
    options.orient_option(patches)
    patches.set_defaults(action="run_patches")


def _thickness_command(commands, common) -> None:
    """thickness: enamel thickness from paired surfaces (doolkit's oedist)."""
    thickness = commands.add_parser(
        "thickness",
        help="enamel thickness: distances from the outer enamel surface to the EDJ (oedist)",
        description="The distance from each vertex of the outer enamel surface (OES) to the "
        "enamel-dentine junction (EDJ), both read as doolkit reads them (Rvcg), averaged on "
        "each OES face over its corners, as doolkit 1.42's oedist() (Morpho's meshDist): "
        "the closest point of the EDJ, or with --ray the nearer hit along the vertex's "
        "normal. One row a pair: the faces' mean, median and maximum, the area-weighted "
        "mean and the thickness times area summed.",
    )
    thickness.add_argument(
        "surfaces",
        nargs="+",
        type=Path,
        metavar="OES EDJ",
        help="pairs of surfaces, each outer enamel surface then its enamel-dentine junction",
    )
    thickness.add_argument(
        "--keep-going",
        action="store_true",
        help="on a bad pair, report it and still write the other pairs' rows",
    )
    thickness.add_argument("--spreadsheet-safe", action="store_true", help=SPREADSHEET_SAFE_HELP)
    thickness.add_argument(
        "--ray", action="store_true", help="along each vertex's normal (Morpho's ray = TRUE)"
    )
    thickness.add_argument("--output", "-o", type=Path, help="CSV file (default: standard output)")
    thickness.add_argument(
        "--per-face", dest="face_table", type=Path, metavar="CSV", help="also each face's value"
    )
    thickness.add_argument(
        "--per-vertex",
        dest="vertex_table",
        type=Path,
        metavar="CSV",
        help="also each OES vertex's distance",
    )
    thickness.set_defaults(action="run_thickness")


def _plot_command(commands, common) -> None:
    """plot: molaR's figures from dnekit's numbers."""
    from ..inspection.figures import KINDS

    plot = commands.add_parser(
        "plot",
        help="molaR's figures: DNE densities, DNE bars and pies, the footprint, OPC bin areas",
        description="Draw one of molaR 6.0's figures from dnekit's numbers (the molaR preset, "
        "each mesh read as Rvcg reads it): dne-densities (DNEDensities: one mesh), dne-bar "
        "(DNEbar: meshes, or a `dnekit dne`/`metrics` CSV with dne_convex and dne_concave), "
        "dne-pie (DNEpie: one mesh, or a one-row CSV), footprint (Check2D: one mesh), "
        "opc-bins (OPCbinareas: one mesh). PNG, SVG or PDF, the same bytes every time.",
    )
    plot.add_argument("kind", choices=KINDS)
    plot.add_argument("inputs", nargs="+", type=Path, metavar="MESH-or-CSV")
    plot.add_argument("--output", "-o", type=Path, required=True, help="FILE.png, .svg or .pdf")
    plot.add_argument(
        "--of",
        choices=("dne", "area"),
        default=None,
        help="dne-densities and dne-pie: of DNE (default) or of face area",
    )
    plot.add_argument("--pie", action="store_true", help="opc-bins: a pie instead of bars")
    plot.add_argument("--title", default="", help="the figure's title")
    plot.set_defaults(action="run_plot")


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
    maps.add_argument(
        "--metric", "--layer", choices=MAP_LAYERS, default=MAP_LAYERS[0], help="the layer"
    )
    maps.add_argument(
        "--edj",
        type=Path,
        metavar="EDJ",
        help="the enamel-dentine junction under MESH (an outer enamel surface), for the "
        "thickness layer (doolkit's oedist per face; turned with MESH)",
    )
    maps.add_argument("--ray", action="store_true", help="thickness along the vertex normals")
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
    maps.set_defaults(action="run_map")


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
    view.set_defaults(action="run_view")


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
    command.set_defaults(action="run_metric", metric=metric.name)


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
    metrics.set_defaults(action="run_metrics")
