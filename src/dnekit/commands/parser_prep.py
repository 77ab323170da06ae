"""The arguments of `dnekit prep` and `dnekit synth`, the commands that make meshes rather
than measure them (`dnekit.cli` adds them; `dnekit.commands.actions` runs them)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..presets import (
    DECIMATION_METHODS,
    NOISE_FRAMES,
    REMESH_METHODS,
    SMOOTHING_METHODS,
    STAGED_INTERMEDIATE_FACTOR,
    real,
)
from . import options


def prep_commands(commands, common) -> None:
    """prep: the preparation operations and the published protocols."""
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
    decimate.set_defaults(action="run_prep", operation="decimate")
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
    smooth.set_defaults(action="run_prep", operation="smooth")
    noise = operations.add_parser("noise", parents=[io_arguments], help="uniform noise")
    noise.add_argument("--amplitude", type=real, required=True)
    noise.add_argument("--seed", type=options.seed, required=True)
    noise.add_argument("--frame", choices=NOISE_FRAMES, default=NOISE_FRAMES[0])
    noise.set_defaults(action="run_prep", operation="noise")
    remesh = operations.add_parser(
        "remesh", parents=[io_arguments], help="a different triangulation of the same surface"
    )
    remesh.add_argument("--seed", type=options.seed, required=True)
    # correspondence needs a donor mesh: the workflow's re-meshing, not this command's.
    remesh_methods = tuple(m for m in REMESH_METHODS if m != "correspondence")
    remesh.add_argument("--method", choices=remesh_methods, default=remesh_methods[0])
    remesh.set_defaults(action="run_prep", operation="remesh")
    orient = operations.add_parser(
        "orient",
        parents=[io_arguments],
        help="wind every face like its neighbours (a mesh with flipped faces)",
    )
    orient.set_defaults(action="run_prep", operation="orient")
    repair = operations.add_parser(
        "repair",
        parents=[io_arguments],
        help="repair what can be repaired: flipped, duplicate and degenerate faces, "
        "non-manifold edges and vertices, unreferenced vertices (prints what it changed)",
    )
    repair.set_defaults(action="run_prep", operation="repair")
    _cut_operations(operations, io_arguments)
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
    protocol.set_defaults(action="run_protocol", operation="protocol")


def _cut_operations(operations, io_arguments) -> None:
    """prep cut, crop and border: molaR's plane cut and doolkit's crops."""
    from ..metrics.networks import FACE_VALUES

    cut = operations.add_parser(
        "cut",
        parents=[io_arguments],
        help="cut by a plane, as molaR's plyPlaneCut (crossing faces split at the plane)",
    )
    cut.add_argument(
        "--plane",
        required=True,
        metavar="PLANE",
        help="z=H (also x=, y=) or A,B,C,D for the plane A x + B y + C z + D = 0 (one that "
        "begins with a minus sign as --plane=-1,0,0,2)",
    )
    cut.add_argument(
        "--keep",
        choices=("above", "below"),
        default="above",
        help="the side kept: above (A x + B y + C z + D >= 0; z >= H) or below (default above)",
    )
    cut.add_argument("--other", type=Path, metavar="FILE", help="also write the other side")
    cut.set_defaults(action="run_prep", operation="cut")
    crop = operations.add_parser(
        "crop",
        parents=[io_arguments],
        help="keep the faces whose value (doolkit's) is above or below a threshold (dkcrop)",
        description="Crop the mesh, read as doolkit reads it (Rvcg), to the faces whose value "
        "is above T (strictly) and/or below T (strictly), with the vertices they use, as "
        "doolkit's dkcrop() of such a selection.",
    )
    crop.add_argument("--by", required=True, choices=FACE_VALUES, help="the face value")
    crop.add_argument("--above", type=real, metavar="T", help="keep faces with value > T")
    crop.add_argument("--below", type=real, metavar="T", help="keep faces with value < T")
    crop.set_defaults(action="run_prep", operation="crop")
    border = operations.add_parser(
        "border",
        parents=[io_arguments],
        help="the faces with a corner on the boundary (doolkit's dkborder), or the rest",
    )
    border.add_argument(
        "--remove", action="store_true", help="write the mesh without its border faces instead"
    )
    border.set_defaults(action="run_prep", operation="border")


def synth_commands(commands, common) -> None:
    """synth: the synthetic specimens."""
    synth = commands.add_parser("synth", help="synthetic specimens (labelled synthetic)")
    kinds = synth.add_subparsers(title="kinds")
    sin = kinds.add_parser("sin", help="the paper's Delaunay sin-surface")
    sin.add_argument("output", type=Path, metavar="OUT")
    sin.add_argument("--seed", type=options.seed, required=True)
    sin.add_argument("--points", type=int, default=2000)
    sin.set_defaults(action="run_synth", kind="sin")
    molars = kinds.add_parser("molars", help="the 7-genus synthetic molar sample")
    molars.add_argument("output", type=Path, metavar="OUTDIR")
    molars.add_argument("--seed", type=options.seed, required=True)
    molars.add_argument("--individuals", type=int, default=10)
    molars.add_argument("--faces", type=int, default=60_000)
    molars.set_defaults(action="run_synth", kind="molars")
