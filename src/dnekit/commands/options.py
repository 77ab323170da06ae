"""The option groups that several `dnekit` commands share (`dnekit.cli`), each built from
the registries and presets, and the argument types of the command line."""

from __future__ import annotations

import argparse
import os

from ..mesh.distances import DISTANCES
from ..presets import (
    ARIADNE_ENGINES,
    ARIADNE_MAX_SECONDS,
    OPC_PRESETS,
    ORIENTATIONS,
    PAPER_BANDWIDTH,
    real,
)


def available_cores() -> int:
    """The cores this process may run on (its affinity, as a cluster job is given)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def bandwidth_option(parser) -> None:
    """One ariaDNE bandwidth (the pictures: view, map)."""
    parser.add_argument(
        "--bandwidth",
        "-e",
        type=real,
        default=PAPER_BANDWIDTH,
        metavar="E",
        help=f"ariaDNE bandwidth (default {PAPER_BANDWIDTH:g})",
    )
    parser.add_argument("--distance", choices=DISTANCES, default=DISTANCES[0])


def ariadne_options(parser):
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
        type=at_least_one,
        default=available_cores(),
        help="threads sharing the work (default: all cores; --jobs is the same)",
    )


def dne_options(parser, shared: bool = False):
    from ..metrics.dne import BOUNDARY_MODES, DNE_PRESETS, DOOLKIT_RANGE, OUTLIER_BY, OUTLIER_MODES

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


def orient_option(parser):
    parser.add_argument(
        "--orient",
        choices=ORIENTATIONS,
        default="none",
        help="none: measure the mesh as it lies (occlusal plane in XY, crown "
        "up); cervix: first turn it so that the plane of its cervical margin "
        "is XY and the crown faces +Z (the rotation is written out)",
    )


def rfi_options(parser):
    from ..metrics.rfi import DOOLKIT_FOOTPRINTS, MOLAR_ALPHA, PROJECTIONS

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
    parser.add_argument(
        "--find-alpha",
        action="store_true",
        help="search the alpha from --alpha as molaR's RFI(findAlpha = TRUE) does (its "
        "findA), and write it in an alpha column (molar preset)",
    )


def opcr_options(parser):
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


def seed(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is a whole number of at least 0, got {value}")
    return value


def at_least_one(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def port(text: str) -> int:
    """A TCP port a user's server may listen on: 1 to 65535."""
    value = int(text)
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port is a whole number from 1 to 65535, got {value}")
    return value


def positive_mb(text: str) -> float:
    """A size in megabytes: a positive, finite number."""
    import math

    from ..presets import real

    value = real(text)
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a positive number of megabytes, got {text}")
    return value


class OneLineParser(argparse.ArgumentParser):
    """argparse's parser, whose usage errors are one line (the usage is in --help)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")
