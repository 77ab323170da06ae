"""Each metric family's columns and study values, as the registry calls them: (mesh, options)
-> the columns of one mesh's row, under the options of the commands (their presets
resolved), and (mesh, bandwidths) -> the values the study tabulates."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from types import SimpleNamespace

from ..mesh.core import Mesh
from .registry import number


def ariadne_columns(mesh, options):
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


def ariadne_study(mesh, bandwidths, distance="geodesic", workers=1, **_):
    from .ariadne import ariadne

    return {
        ("ariadne", r.bandwidth): r.total
        for r in ariadne(mesh, bandwidths, distance, workers=workers)
    }


def dne_options(options):
    from .dne import dne_options

    return dne_options(
        getattr(options, "preset", "molar"),
        boundary=getattr(options, "boundary", None),
        outlier_percent=getattr(options, "outliers", None),
        outlier_by=getattr(options, "outlier_by", None),
        outlier_mode=getattr(options, "outlier_mode", None),
    )


def doolkit_dne_columns(mesh, options):
    from ..errors import ParameterError
    from .dne import DOOLKIT_RANGE, doolkit_dne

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


def dne_columns(mesh, options):
    from .dne import dne

    if getattr(options, "preset", "molar") == "doolkit":
        return doolkit_dne_columns(mesh, options)
    if getattr(options, "dne_range", None) is not None:
        from ..errors import ParameterError

        raise ParameterError("--range is doolkit's: give it with --preset doolkit")
    result = dne(mesh, dne_options(options))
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


def dne_study(mesh, bandwidths, **_):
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


def rfi_projection(options) -> str:
    from ..errors import ParameterError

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


def rfi_columns(mesh, options):
    from .rfi import MOLAR_ALPHA, MolarStop, rfi

    alpha = getattr(options, "alpha", None)
    find = bool(getattr(options, "find_alpha", False))
    projection = rfi_projection(options)
    if find and projection != "alpha_hull":
        from ..errors import ParameterError

        raise ParameterError("--find-alpha searches molaR's alpha: give it with --preset molar")
    try:
        result = rfi(
            mesh,
            projection,
            workers=getattr(options, "workers", 1),
            alpha=MOLAR_ALPHA if alpha is None else alpha,
            find=find,
        )
    except MolarStop as stop:
        if not getattr(options, "keep_going", False):
            raise
        # --keep-going: the file's other values are kept, RFI left empty with molaR's reason
        warnings.warn(f"{stop}; RFI left empty", stacklevel=2)
        row = dict.fromkeys(("rfi", "rfi_ratio", "area_3d", "area_2d", "rfi_ungar"), "")
        row.update({"alpha_adjustment_needed": "", "alpha_stop": stop.reason})
        return {**row, "alpha": ""} if find else row
    row = {
        "rfi": number(result.rfi),
        "rfi_ratio": number(result.ratio),
        "area_3d": number(result.area_3d),
        "area_2d": number(result.area_2d),
        "rfi_ungar": number(result.ratio),
    }
    if result.alpha_adjustment_needed is not None:
        row["alpha_adjustment_needed"] = int(result.alpha_adjustment_needed)
        row["alpha_stop"] = ""
    if find:
        row["alpha"] = number(result.alpha)
    return row


def opc_preset(options) -> str:
    return getattr(options, "opc_preset", None) or "molar"


def opcr_columns(mesh, options):
    from .opc import opcr

    result = opcr(
        mesh,
        opc_preset(options),
        getattr(options, "steps", 8),
        getattr(options, "step_degrees", 5.625),
        getattr(options, "min_faces", None),
    )
    return {
        "opcr": number(result.opcr),
        "opc_runs": " ".join(str(count) for _, count in result.runs),
    }


def opc_columns(mesh, options):
    from .opc import opc_count

    result = opc_count(
        mesh,
        opc_preset(options),
        getattr(options, "rotation", 0.0),
        getattr(options, "min_faces", None),
        getattr(options, "min_area", 0.0),
        getattr(options, "opc_bins", 8),
    )
    return {"opc": result.opc, "opc_bins": " ".join(str(count) for count in result.per_bin)}


def slope_columns(mesh, options):
    from .slope import slope

    result = slope(mesh, getattr(options, "slope_preset", "molar"))
    return {"slope": number(result.slope), "inverted": int(result.inverted)}


def arc_columns(mesh, options):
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


def elevation_columns(mesh, options):
    from .relief import PROFILE_PERCENTS, elevation, elevation_maximum, elevation_profile

    row = {"elevation": number(elevation(mesh)), "elevation_max": number(elevation_maximum(mesh))}
    if getattr(options, "profile", False):
        profile = elevation_profile(mesh)
        row["hypsometric_auc"] = number(profile.auc)
        row["hypsometric_slope"] = number(profile.slope)
        for percent, value in zip(PROFILE_PERCENTS, profile.curve, strict=True):
            row[f"hypsometry_{percent}"] = number(value)
    return row


def hypsodonty_columns(mesh, options):
    from .relief import hypsodonty

    result = hypsodonty(mesh)
    return {
        "hypsodonty": number(result.hypsodonty),
        "hypso_height": number(result.height),
        "hypso_length": number(result.length),
        "hypso_width": number(result.width),
    }


def relief_rate_columns(mesh, options):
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


def shape_index_columns(mesh, options):
    from .relief import shape_indices

    indices = shape_indices(mesh)
    return {
        "form_factor": number(indices.form_factor),
        "elongation": number(indices.elongation),
        "lemniscate_ratio": number(indices.lemniscate),
        "length": number(indices.length),
    }


def single(column: str, compute: Callable[[Mesh], float]):
    """A metric with one value: its CSV columns and its study values."""
    return (
        lambda mesh, options: {column: number(compute(mesh))},
        lambda mesh, bandwidths, **_: {column: compute(mesh)},
    )


def study_from(columns, picked: tuple[str, ...], options=None):
    """Study values: columns of the default options, as floats."""

    def study(mesh, bandwidths, **_):
        row = columns(mesh, options or SimpleNamespace())
        return {name: float(row[name]) for name in picked}

    return study


def inclination(mesh):
    from .slope import inclination

    return inclination(mesh)


def angularity(mesh):
    from .slope import angularity

    return angularity(mesh)


def gamma(mesh):
    from .relief import gamma

    return gamma(mesh)


def is_molar_dne(options) -> bool:
    return (getattr(options, "preset", "molar") or "molar") in ("molar", "doolkit")
