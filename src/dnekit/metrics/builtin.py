"""The metrics dnekit ships, registered in the order the tables list them (DNE first, as in
the paper's), with their commands' options."""

from __future__ import annotations

from ..presets import real
from .columns import (
    RFI_RVCG_PRESETS,
    angularity,
    arc_columns,
    ariadne_columns,
    ariadne_study,
    dne_columns,
    dne_study,
    elevation_columns,
    gamma,
    hypsodonty_columns,
    inclination,
    is_molar_dne,
    opc_columns,
    opc_preset,
    opcr_columns,
    relief_rate_columns,
    rfi_columns,
    shape_index_columns,
    single,
    slope_columns,
    study_from,
)
from .registry import PRESET_HELP, Metric, Option, register

register(
    Metric(
        "ariadne",
        "ariaDNE (weighted-PCA Dirichlet energy of the normal)",
        ariadne_columns,
        ariadne_study,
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
        dne_columns,
        dne_study,
        per_face=True,
        reads_as_rvcg=is_molar_dne,
        family="energy of the normal",
    )
)

register(
    Metric(
        "rfi",
        "relief index (occlusal plane in XY)",
        rfi_columns,
        study_from(rfi_columns, ("rfi",)),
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
        opcr_columns,
        study_from(opcr_columns, ("opcr",)),
        needs_orientation=True,
        reads_as_rvcg=lambda options: opc_preset(options) != "morphotester",
        family="complexity",
    )
)

register(
    Metric(
        "opc",
        "orientation patch count at one orientation",
        opc_columns,
        study_from(opc_columns, ("opc",)),
        command="opc",
        needs_orientation=True,
        per_face=True,
        reads_as_rvcg=lambda options: opc_preset(options) != "morphotester",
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
        slope_columns,
        study_from(slope_columns, ("slope",)),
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
        arc_columns,
        study_from(arc_columns, ("arc",)),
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
        *single("angularity", angularity),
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
        *single("inclination", inclination),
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
        elevation_columns,
        study_from(elevation_columns, ("elevation",)),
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
        relief_rate_columns,
        study_from(relief_rate_columns, ("relief_rate",)),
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
        hypsodonty_columns,
        study_from(hypsodonty_columns, ("hypsodonty",)),
        command="hypsodonty",
        needs_orientation=True,
        family="size and shape",
    )
)

register(
    Metric(
        "shape_indices",
        "doolkit's form factor, basin elongation and lemniscate ratio",
        shape_index_columns,
        study_from(shape_index_columns, ("form_factor",)),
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
        *single("gamma", gamma),
        needs_orientation=True,
        family="relief",
    )
)
