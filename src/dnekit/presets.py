"""The choices every option offers, and the checks every option goes through (a choice
among fixed values, a number).

The fixed values live here, in a module that imports nothing heavy, so that the command
line's choices and defaults are the library's own without importing pymeshlab, SciPy's
solvers or plotly to build its parser.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable

from .errors import ParameterError

# The paper's bandwidth: the default of `dnekit view`, of `dnekit ariadne --bandwidth`, and
# the ariaDNE that the robustness ratios are taken to.
PAPER_BANDWIDTH = 0.08
# ariaDNE's engines (dnekit.metrics.ariadne): auto chooses; direct = the compiled kernels; numpy =
# the readable reference; nufft = Gauss transforms (Euclidean only).
ARIADNE_ENGINES = ("auto", "direct", "numpy", "nufft")
# The command line refuses an ariaDNE run the cost model expects to take longer (seconds).
ARIADNE_MAX_SECONDS = 900.0
# How the orientation-dependent metrics find the occlusal plane (`dnekit.mesh.orient`).
ORIENTATIONS = ("cervix", "none")
# Mesh preparation (`dnekit.prep`).
DECIMATION_METHODS = ("quadric", "fast", "staged")
# Staged decimation: fast-simplification down to this many times the target, then MeshLab's
# quadric to the target (measured: benchmarks/bench_staged.py, docs/performance.md).
STAGED_INTERMEDIATE_FACTOR = 8
SMOOTHING_METHODS = (
    "hc_laplacian",
    "laplacian",
    "laplacian_free_boundary",
    "cotangent_laplacian",
    "taubin",
    "implicit_fairing",
    "implicit_fairing_normalized",
)
NOISE_FRAMES = ("unit_area", "raw")
REMESH_METHODS = ("correspondence", "isotropic", "poisson")
# OPC and OPCR (`dnekit.metrics.opc`): each program's smallest patch.
OPC_PRESETS = {
    "molar": {"min_faces": 3},
    "morphotester": {"min_faces": 5},
    "doolkit": {"min_faces": 3},
}
# `dnekit view`: the layers a page offers (`--metric` names the first shown), and where
# plotly's JavaScript goes.
VIEW_METRICS = (
    "ariadne",
    "dne",
    "convex",
    "dne_discarded",
    "opc",
    "slope",
    "arc",
    "footprint",
    "cervix",
)
JS_MODES = ("inline", "shared")
# `dnekit map`: the layers a still map can show, and its camera presets as (elevation,
# azimuth) in degrees. With `--orient cervix` the occlusal plane is XY and the margin's long
# axis X, so the two sides across that axis are the buccal and lingual views; which of them
# is buccal depends on the tooth, which dnekit cannot tell: "buccal" looks from -Y.
MAP_LAYERS = ("ariadne", "dne", "convex", "dne_discarded", "opc", "slope", "arc", "thickness")
# Layers that need a second surface (the enamel-dentine junction, `dnekit map --edj`).
PAIRED_LAYERS = ("thickness",)
# The layers of one surface (the app's "Look" offers these).
SINGLE_LAYERS = tuple(layer for layer in MAP_LAYERS if layer not in PAIRED_LAYERS)
# molaR's figures of one specimen (`dnekit plot`), which the app's "Look" offers beside them.
SPECIMEN_FIGURES = {
    "dne-densities": "molaR: DNE densities",
    "dne-pie": "molaR: DNE convex / concave",
    "footprint": "molaR: RFI footprint (Check2D)",
    "opc-bins": "molaR: OPC bin areas",
}
LOOK_CHOICES = {**{layer: layer for layer in SINGLE_LAYERS}, **SPECIMEN_FIGURES}
MAP_VIEWS = {
    "occlusal": (90.0, -90.0),
    "buccal": (0.0, -90.0),
    "lingual": (0.0, 90.0),
    "mesial": (0.0, 180.0),
    "distal": (0.0, 0.0),
}


def check_choice(name: str, value: str, valid: Iterable[str]) -> None:
    """Raise a ParameterError naming the option and its valid values when `value` is not
    one of them.

    Examples
    --------
    >>> check_choice("preset", "molar", ("molar", "doolkit"))
    >>> check_choice("preset", "R", ("molar", "doolkit"))
    Traceback (most recent call last):
    ...
    dnekit.errors.ParameterError: unknown preset 'R'; choose one of molar, doolkit
    """
    valid = tuple(valid)
    if value not in valid:
        raise ParameterError(f"unknown {name} {value!r}; choose one of {', '.join(valid)}")


def real(text: str) -> float:
    """A number given on the command line: what float() reads, but without the digit
    separators Python allows ("1_0" is not 10).

    Examples
    --------
    >>> real("0.08"), real("1e-3")
    (0.08, 0.001)
    >>> real("1_0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: not a number: '1_0'
    """
    if "_" in text:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
