"""The registry of metrics: every topographic metric dnekit computes, in one place.

Each `Metric` says how to compute the columns of one mesh's row under the options a user
chose (the `dnekit` commands and `dnekit metrics`), which values the robustness study
tabulates for it (with the default presets), and what it needs: the crown turned
occlusal side up (`needs_orientation`), a bandwidth, coordinates read the way molaR reads
them. `dnekit metrics`, the commands generated from the registry, the study's experiments
and its tables all take their lists from `METRICS`, so a metric added here appears in all
of them.

The options are an `argparse.Namespace` (or any object with the same attributes); an
attribute a metric reads and the caller did not set takes the metric's default.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .mesh import Mesh
from .presets import real


def number(value) -> str:
    """A number as plain decimal text, the shortest that reads back to the same float."""
    return repr(float(value))


@dataclass(frozen=True)
class Option:
    """One option of a metric: its attribute name, command-line flags, and argparse keywords.

    On the metric's own command the flags are `flags`; on `dnekit metrics`, where several
    metrics share one parser, `shared_flags` (which avoid clashes such as every metric's
    ``--preset``)."""

    dest: str
    flags: tuple[str, ...]
    keywords: dict
    shared_flags: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Metric:
    """One metric of the registry.

    Attributes
    ----------
    name : its name in ``dnekit metrics --metrics`` and in the study's tables
    summary : one line for the command's help
    columns : (mesh, options) -> the CSV columns of the mesh's row
    study : (mesh, bandwidths, distance=..., workers=...) -> {label: value}, the values
        the robustness study takes (default presets; the bandwidths and ariaDNE's distance
        only for metrics that take them); a label is the metric's name, or (name,
        bandwidth) for a metric with one value per bandwidth
    command : the name of its own ``dnekit`` command, or None
    options : its `Option`s
    needs_orientation : measured on the crown turned occlusal side up (`--orient`)
    takes_bandwidth : has one value per ariaDNE bandwidth
    per_face : has a value per face (for maps of the mesh; `dnekit view` shows ariaDNE
        and DNE only so far)
    reads_as_rvcg : (options) -> whether the mesh is read as molaR's and doolkit's reader
        (Rvcg) reads it: coordinates in single precision, duplicate vertices merged,
        degenerate and duplicate faces dropped (`dnekit.rvcg.rvcg_read`)
    study_labels : the labels of the values `study` gives (the name by default; ariaDNE's
        are ``ariadne_<bandwidth>``), in the order the study's tables list them
    open_surface_only : why the metric has no meaning on a closed surface, or None where it
        has one (see `not_applicable`)
    family : what kind of shape it measures (how the app groups the metrics): energy of the
        normal, relief, complexity, slope and curvature, size and shape
    """

    name: str
    summary: str
    columns: Callable[[Mesh, object], dict]
    study: Callable[[Mesh, tuple], dict]
    command: str | None = None
    options: tuple[Option, ...] = ()
    needs_orientation: bool = False
    takes_bandwidth: bool = False
    per_face: bool = False
    reads_as_rvcg: Callable[[object], bool] = field(default=lambda options: True)
    study_labels: tuple[str, ...] = ()
    open_surface_only: str | None = None
    family: str = "other"

    def labels(self) -> tuple[str, ...]:
        return self.study_labels or (self.name,)

    def not_applicable(self, closed: bool, orient: str = "cervix") -> str | None:
        """Why the metric cannot be measured on a mesh that is `closed` (or not) with this
        orientation (``cervix`` or ``none``), or None where it can.

        Examples
        --------
        >>> METRICS["rfi"].not_applicable(closed=True, orient="none")[:40]
        'RFI compares an open crown surface with '
        >>> METRICS["slope"].not_applicable(closed=True, orient="none") is None
        True
        """
        if not closed:
            return None
        if self.open_surface_only is not None:
            return self.open_surface_only
        if self.needs_orientation and orient == "cervix":
            return (
                "a closed surface has no cervical margin to orient by (--orient none measures "
                "it as it lies)"
            )
        return None


def defaults(metric: Metric) -> SimpleNamespace:
    """The metric's default options."""
    return SimpleNamespace(**{o.dest: o.keywords.get("default") for o in metric.options})


# --- the metrics -------------------------------------------------------------------------


def _ariadne_columns(mesh, options):
    from .ariadne import DEFAULT_TOLERANCE, ariadne

    tolerance = getattr(options, "tolerance", None)
    row = {}
    for result in ariadne(
        mesh,
        getattr(options, "bandwidth", [0.08]),
        getattr(options, "distance", "geodesic"),
        cut_thresh=getattr(options, "cut_thresh", 0.0),
        tolerance=DEFAULT_TOLERANCE if tolerance is None else tolerance,
        workers=getattr(options, "workers", 1),
        engine=getattr(options, "engine", "auto"),
        max_seconds=getattr(options, "max_seconds", None),
    ):
        label = number(result.bandwidth)
        row[f"ariadne_{label}"] = number(result.total)
        row[f"ariadne_convex_{label}"] = number(result.convex)
        row[f"ariadne_concave_{label}"] = number(result.concave)
    return row


def _ariadne_study(mesh, bandwidths, distance="geodesic", workers=1, **_):
    from .ariadne import ariadne

    return {
        ("ariadne", r.bandwidth): r.total
        for r in ariadne(mesh, bandwidths, distance, workers=workers)
    }


def _dne_options(options):
    from .dne import dne_options

    return dne_options(
        getattr(options, "preset", "molar"),
        boundary=getattr(options, "boundary", None),
        outlier_percent=getattr(options, "outliers", None),
        outlier_by=getattr(options, "outlier_by", None),
        outlier_mode=getattr(options, "outlier_mode", None),
    )


def _doolkit_dne_columns(mesh, options):
    from .dne import DOOLKIT_RANGE, doolkit_dne
    from .errors import ParameterError

    given = [
        flag
        for flag, name in (
            ("--boundary", "boundary"),
            ("--outliers", "outliers"),
            ("--outlier-by", "outlier_by"),
            ("--outlier-mode", "outlier_mode"),
        )
        if getattr(options, name, None) is not None
    ]
    if given:
        raise ParameterError(
            f"{', '.join(given)}: not options of doolkit's dne(), which drops the faces "
            "with a vertex on the boundary and those at or above the --range quantile"
        )
    value_range = getattr(options, "dne_range", None)
    result = doolkit_dne(mesh, DOOLKIT_RANGE if value_range is None else value_range)
    # doolkit reports the total rounded to 3 decimals, with no convex/concave split and no
    # conditioning test.
    return {
        "dne": number(result.dne),
        "dne_convex": "",
        "dne_concave": "",
        "n_faces": result.n_faces,
        "n_boundary_faces": result.n_boundary_faces,
        "n_outlier_faces": result.n_outlier_faces,
        "n_ill_conditioned_faces": 0,
        "n_degenerate_faces": result.n_pseudo_inverse_faces,
    }


def _dne_columns(mesh, options):
    from .dne import dne

    if getattr(options, "preset", "molar") == "doolkit":
        return _doolkit_dne_columns(mesh, options)
    if getattr(options, "dne_range", None) is not None:
        from .errors import ParameterError

        raise ParameterError("--range is doolkit's: give it with --preset doolkit")
    result = dne(mesh, _dne_options(options))
    return {
        "dne": number(result.dne),
        "dne_convex": number(result.convex),
        "dne_concave": number(result.concave),
        "n_faces": result.n_faces,
        "n_boundary_faces": result.n_boundary_faces,
        "n_outlier_faces": result.n_outlier_faces,
        "n_ill_conditioned_faces": result.n_ill_conditioned_faces,
        "n_degenerate_faces": result.n_degenerate_faces,
    }


def _dne_study(mesh, bandwidths, **_):
    from .dne import dne

    return {"dne": dne(mesh, preset="molar").dne}


# RFI's presets: the footprint each program draws (dnekit's exact union by default);
# doolkit's is its concave hull unless `footprint` says convex.
RFI_PRESETS = {
    "exact": "exact",
    "molar": "alpha_hull",
    "morphotester": "raster",
    "doolkit": "concave_hull",
}
# The presets whose program reads the file through Rvcg.
RFI_RVCG_PRESETS = ("molar", "doolkit")


def _rfi_projection(options) -> str:
    from .errors import ParameterError

    projection = getattr(options, "projection", None)
    preset = getattr(options, "rfi_preset", "exact") or "exact"
    footprint = getattr(options, "footprint", None)
    if footprint is not None:
        if preset != "doolkit" or projection is not None:
            raise ParameterError(
                "--footprint chooses between doolkit's hulls: give it with the doolkit "
                "preset and without --projection"
            )
        return f"{footprint}_hull"
    return projection or RFI_PRESETS[preset]


def _rfi_columns(mesh, options):
    from .rfi import MOLAR_ALPHA, rfi

    alpha = getattr(options, "alpha", None)
    result = rfi(
        mesh,
        _rfi_projection(options),
        workers=getattr(options, "workers", 1),
        alpha=MOLAR_ALPHA if alpha is None else alpha,
    )
    row = {
        "rfi": number(result.rfi),
        "rfi_ratio": number(result.ratio),
        "area_3d": number(result.area_3d),
        "area_2d": number(result.area_2d),
        "rfi_ungar": number(result.ratio),
    }
    if result.alpha_adjustment_needed is not None:
        row["alpha_adjustment_needed"] = int(result.alpha_adjustment_needed)
    return row


def _opc_preset(options) -> str:
    return getattr(options, "opc_preset", None) or "molar"


def _opcr_columns(mesh, options):
    from .opc import opcr

    result = opcr(
        mesh,
        _opc_preset(options),
        getattr(options, "steps", 8),
        getattr(options, "step_degrees", 5.625),
        getattr(options, "min_faces", None),
    )
    return {
        "opcr": number(result.opcr),
        "opc_runs": " ".join(str(count) for _, count in result.runs),
    }


def _opc_columns(mesh, options):
    from .opc import opc_count

    result = opc_count(
        mesh,
        _opc_preset(options),
        getattr(options, "rotation", 0.0),
        getattr(options, "min_faces", None),
        getattr(options, "min_area", 0.0),
        getattr(options, "opc_bins", 8),
    )
    return {"opc": result.opc, "opc_bins": " ".join(str(count) for count in result.per_bin)}


def _slope_columns(mesh, options):
    from .slope import slope

    result = slope(mesh, getattr(options, "slope_preset", "molar"))
    return {"slope": number(result.slope), "inverted": int(result.inverted)}


def _arc_columns(mesh, options):
    from .arc import arc

    low, high = getattr(options, "arc_range", (0.01, 0.99))
    result = arc(
        mesh,
        getattr(options, "arc_preset", "molar"),
        getattr(options, "arc_boundary", "vertex"),
        (low, high),
        getattr(options, "arc_precision", "single"),
    )
    return {
        "arc": number(result.arc),
        "arc_positive": number(result.arc_positive),
        "arc_negative": number(result.arc_negative),
    }


def _elevation_columns(mesh, options):
    from .relief import PROFILE_PERCENTS, elevation, elevation_maximum, elevation_profile

    row = {"elevation": number(elevation(mesh)), "elevation_max": number(elevation_maximum(mesh))}
    if getattr(options, "profile", False):
        profile = elevation_profile(mesh)
        row["hypsometric_auc"] = number(profile.auc)
        row["hypsometric_slope"] = number(profile.slope)
        for percent, value in zip(PROFILE_PERCENTS, profile.curve, strict=True):
            row[f"hypsometry_{percent}"] = number(value)
    return row


def _hypsodonty_columns(mesh, options):
    from .relief import hypsodonty

    result = hypsodonty(mesh)
    return {
        "hypsodonty": number(result.hypsodonty),
        "hypso_height": number(result.height),
        "hypso_length": number(result.length),
        "hypso_width": number(result.width),
    }


def _relief_rate_columns(mesh, options):
    from .relief import relief_rate

    return {
        "relief_rate": number(
            relief_rate(
                mesh,
                getattr(options, "relief_quantile", 0.5),
                getattr(options, "relief_part", "upper"),
            )
        )
    }


def _shape_index_columns(mesh, options):
    from .relief import shape_indices

    indices = shape_indices(mesh)
    return {
        "form_factor": number(indices.form_factor),
        "elongation": number(indices.elongation),
        "lemniscate_ratio": number(indices.lemniscate),
        "length": number(indices.length),
    }


def _single(column: str, compute: Callable[[Mesh], float]):
    """A metric with one value: its CSV columns and its study values."""
    return (
        lambda mesh, options: {column: number(compute(mesh))},
        lambda mesh, bandwidths, **_: {column: compute(mesh)},
    )


def _study_from(columns, picked: tuple[str, ...], options=None):
    """Study values: columns of the default options, as floats."""

    def study(mesh, bandwidths, **_):
        row = columns(mesh, options or SimpleNamespace())
        return {name: float(row[name]) for name in picked}

    return study


def _inclination(mesh):
    from .slope import inclination

    return inclination(mesh)


def _angularity(mesh):
    from .slope import angularity

    return angularity(mesh)


def _gamma(mesh):
    from .relief import gamma

    return gamma(mesh)


def _is_molar_dne(options) -> bool:
    return (getattr(options, "preset", "molar") or "molar") in ("molar", "doolkit")


PRESET_HELP = "the program whose definition is followed"

METRICS: dict[str, Metric] = {}


def register(metric: Metric) -> Metric:
    """Add a metric to the registry (a test can register one of its own)."""
    if metric.name in METRICS:
        raise ValueError(f"metric {metric.name} is registered twice")
    METRICS[metric.name] = metric
    return metric


def unregister(name: str) -> None:
    METRICS.pop(name)


register(
    Metric(
        "ariadne",
        "ariaDNE (weighted-PCA Dirichlet energy of the normal)",
        _ariadne_columns,
        _ariadne_study,
        takes_bandwidth=True,
        per_face=True,
        reads_as_rvcg=lambda options: False,
        family="energy of the normal",
    )
)
register(
    Metric(
        "dne",
        "DNE as molaR, MorphoTester or doolkit compute it",
        _dne_columns,
        _dne_study,
        per_face=True,
        reads_as_rvcg=_is_molar_dne,
        family="energy of the normal",
    )
)
register(
    Metric(
        "rfi",
        "relief index (occlusal plane in XY)",
        _rfi_columns,
        _study_from(_rfi_columns, ("rfi",)),
        needs_orientation=True,
        open_surface_only=(
            "RFI compares an open crown surface with its occlusal footprint; a closed "
            "surface's footprint counts its underside"
        ),
        reads_as_rvcg=lambda options: (
            (getattr(options, "rfi_preset", "exact") or "exact") in RFI_RVCG_PRESETS
        ),
        family="relief",
    )
)
register(
    Metric(
        "opcr",
        "orientation patch count rotated (occlusal plane in XY)",
        _opcr_columns,
        _study_from(_opcr_columns, ("opcr",)),
        needs_orientation=True,
        reads_as_rvcg=lambda options: _opc_preset(options) != "morphotester",
        family="complexity",
    )
)
register(
    Metric(
        "opc",
        "orientation patch count at one orientation",
        _opc_columns,
        _study_from(_opc_columns, ("opc",)),
        command="opc",
        needs_orientation=True,
        per_face=True,
        reads_as_rvcg=lambda options: _opc_preset(options) != "morphotester",
        options=(
            Option(
                "opc_preset",
                ("--preset",),
                {
                    "choices": ("molar", "doolkit", "morphotester"),
                    "default": None,
                    "help": f"{PRESET_HELP} (default molar)",
                },
                ("--opc-preset",),
            ),
            Option(
                "rotation",
                ("--rotation",),
                {"type": real, "default": 0.0, "help": "degrees about Z (default 0)"},
            ),
            Option(
                "min_faces",
                ("--min-faces",),
                {
                    "type": int,
                    "default": None,
                    "help": "smallest counted patch (default: molaR and doolkit 3, MorphoTester 5)",
                },
            ),
            Option(
                "opc_bins",
                ("--bins",),
                {
                    "type": int,
                    "default": 8,
                    "help": "direction bins (default 8; another number for doolkit's "
                    "preset only, as its opc(bins = 4))",
                },
                ("--opc-bins",),
            ),
            Option(
                "min_area",
                ("--min-area",),
                {
                    "type": real,
                    "default": 0.0,
                    "help": "count the patches above this fraction "
                    "of the surface area instead (molaR's "
                    "minimum_area; default 0: off)",
                },
            ),
        ),
        family="complexity",
    )
)
register(
    Metric(
        "slope",
        "mean face slope in degrees (occlusal plane in XY)",
        _slope_columns,
        _study_from(_slope_columns, ("slope",)),
        command="slope",
        needs_orientation=True,
        per_face=True,
        options=(
            Option(
                "slope_preset",
                ("--preset",),
                {
                    "choices": ("molar", "doolkit"),
                    "default": "molar",
                    "help": f"{PRESET_HELP}: molaR 6.0 (area-weighted, whole degrees, 0-180) "
                    "or doolkit 1.42 (mean, 0-90); default molar",
                },
                ("--slope-preset",),
            ),
        ),
        family="slope and curvature",
    )
)
register(
    Metric(
        "arc",
        "area-relative curvature (Guy et al. 2013)",
        _arc_columns,
        _study_from(_arc_columns, ("arc",)),
        command="arc",
        per_face=True,
        options=(
            Option(
                "arc_preset",
                ("--preset",),
                {
                    "choices": ("molar", "doolkit"),
                    "default": "molar",
                    "help": f"{PRESET_HELP}: molaR 6.0 ARC() or doolkit 1.42 arc(); default molar",
                },
                ("--arc-preset",),
            ),
            Option(
                "arc_boundary",
                ("--boundary",),
                {
                    "choices": ("vertex", "leg", "none"),
                    "default": "vertex",
                    "help": "molaR's BoundaryDiscard (doolkit: always vertex)",
                },
                ("--arc-boundary",),
            ),
            Option(
                "arc_range",
                ("--range",),
                {
                    "type": real,
                    "nargs": 2,
                    "default": (0.01, 0.99),
                    "metavar": ("LOW", "HIGH"),
                    "help": "outlier quantiles (default 0.01 0.99)",
                },
                ("--arc-range",),
            ),
            Option(
                "arc_precision",
                ("--precision",),
                {
                    "choices": ("single", "double"),
                    "default": "single",
                    "help": "single: VCGlib's arithmetic, as molaR and doolkit get it from "
                    "Rvcg (default); double: the same formulas in double precision",
                },
                ("--arc-precision",),
            ),
        ),
        family="slope and curvature",
    )
)
register(
    Metric(
        "angularity",
        "doolkit's angularity (slope of the slope), degrees",
        *_single("angularity", _angularity),
        command="angularity",
        needs_orientation=True,
        per_face=True,
        family="slope and curvature",
    )
)
register(
    Metric(
        "inclination",
        "doolkit's mean inclination, degrees (0 down, 180 up)",
        *_single("inclination", _inclination),
        command="inclination",
        needs_orientation=True,
        per_face=True,
        family="slope and curvature",
    )
)
register(
    Metric(
        "elevation",
        "doolkit's mean face elevation above the lowest point",
        _elevation_columns,
        _study_from(_elevation_columns, ("elevation",)),
        command="elevation",
        needs_orientation=True,
        per_face=True,
        options=(
            Option(
                "profile",
                ("--profile",),
                {
                    "action": "store_true",
                    "default": False,
                    "help": "also the hypsometric profile (doolkit's dkprofile: area under "
                    "the curve, slope at the mean, the curve at every 10 percent)",
                },
                ("--elevation-profile",),
            ),
        ),
        family="relief",
    )
)
register(
    Metric(
        "relief_rate",
        "doolkit's relief rate of the part above a quantile of elevation",
        _relief_rate_columns,
        _study_from(_relief_rate_columns, ("relief_rate",)),
        command="relief-rate",
        needs_orientation=True,
        options=(
            Option(
                "relief_quantile",
                ("--quantile",),
                {
                    "type": real,
                    "default": 0.5,
                    "help": "where the crown is cut, as a quantile of face elevation (default "
                    "0.5, doolkit's median)",
                },
                ("--relief-quantile",),
            ),
            Option(
                "relief_part",
                ("--part",),
                {
                    "choices": ("upper", "lower"),
                    "default": "upper",
                    "help": "the part above (cusps) or below (basins) the cut; default upper",
                },
                ("--relief-part",),
            ),
        ),
        family="relief",
    )
)
register(
    Metric(
        "hypsodonty",
        "doolkit's hypsodonty index and the crown's height, length and width",
        _hypsodonty_columns,
        _study_from(_hypsodonty_columns, ("hypsodonty",)),
        command="hypsodonty",
        needs_orientation=True,
        family="size and shape",
    )
)
register(
    Metric(
        "shape_indices",
        "doolkit's form factor, basin elongation and lemniscate ratio",
        _shape_index_columns,
        _study_from(_shape_index_columns, ("form_factor",)),
        command="shape-indices",
        needs_orientation=True,
        study_labels=("form_factor",),
        family="size and shape",
    )
)
register(
    Metric(
        "gamma",
        "occlusal relief gamma (Guy et al. 2013, doolkit's)",
        *_single("gamma", _gamma),
        needs_orientation=True,
        family="relief",
    )
)


def label_order(labels) -> list[str]:
    """The study's metric labels in the order its tables list them: ariaDNE by bandwidth,
    then the other metrics in the registry's order (DNE first, as in the paper's tables),
    then any label the registry does not know, alphabetically.

    Examples
    --------
    >>> label_order(["slope", "dne", "ariadne_0.1", "ariadne_0.08", "zz"])
    ['ariadne_0.08', 'ariadne_0.1', 'dne', 'slope', 'zz']
    """
    labels = list(dict.fromkeys(labels))
    known = [
        label
        for metric in METRICS.values()
        if metric.name != "ariadne"
        for label in metric.labels()
    ]

    def key(label):
        if label.startswith("ariadne_"):
            try:
                return (0, float(label.removeprefix("ariadne_")), "")
            except ValueError:
                return (0, float("inf"), label)
        if label in known:
            return (1, known.index(label), "")
        return (2, 0, label)

    return sorted(labels, key=key)


def study_values(
    mesh: Mesh,
    oriented: Mesh | None,
    bandwidths,
    names=None,
    distance: str = "geodesic",
    workers: int = 1,
) -> list[tuple[str, float, float]]:
    """(metric, bandwidth, value) of every registered metric (or those named) with the
    default presets: orientation-dependent ones on `oriented` (the crown turned occlusal
    side up; skipped when None), ariaDNE at each bandwidth. The label of a metric with
    one value is its name. A metric with no bandwidth that is undefined on the mesh (it
    raises a DnekitError) gives NaN, with a warning; ariaDNE's errors are the mesh's."""
    from .errors import DnekitError

    values = []
    for name in names or METRICS:
        metric = METRICS[name]
        if metric.needs_orientation and oriented is None:
            continue
        target = oriented if metric.needs_orientation else mesh
        try:
            measured = metric.study(target, bandwidths, distance=distance, workers=workers)
        except DnekitError as error:
            if metric.takes_bandwidth:
                raise
            # One metric undefined on one mesh (gamma of a crown without a steep face)
            # leaves that value out, said, not the specimen's other metrics.
            warnings.warn(f"{name} is undefined here, left out (NaN): {error}", stacklevel=2)
            measured = {label: np.nan for label in metric.labels()}
        for label, value in measured.items():
            label, bandwidth = label if isinstance(label, tuple) else (label, np.nan)
            values.append((label, bandwidth, float(value)))
    return values
