"""Every value doolkit 1.42.2 computed on its own seven surfaces
(tests/data/doolkit/doolkit_1.42.2_live.tsv), by dnekit's doolkit conventions on the mesh
as doolkit reads it (Rvcg), to the tolerance its computation allows: 1e-9 relative where
doolkit computes in double precision, 1e-6 where a step runs in VCGlib's single precision
(elevations from Rvcg's barycentres), exactly for counts and for what doolkit rounds."""

import numpy as np
import pytest

from dnekit import arc, dne, opc, relief, rfi, slope
from dnekit.rvcg import vcg_area
from test_concave_hull import SURFACES, doolkit_values, read_as_doolkit

DOUBLE, SINGLE, EXACT = 1e-9, 1e-6, 0.0


def _arc(part):
    def value(mesh):
        result = arc.arc(mesh, "doolkit")
        return {
            "mean": result.arc,
            "positive": result.arc_positive,
            "negative": result.arc_negative,
        }[part]

    return value


def _opc(rotation, bins=8):
    return lambda mesh: opc.opc_count(mesh, "doolkit", rotation, n_bins=bins).opc


# metric of the table -> (dnekit's value on the mesh as doolkit reads it, tolerance)
COMPUTED = {
    "n_vertices": (lambda m: m.n_vertices, EXACT),
    "n_faces": (lambda m: len(m.faces), EXACT),
    "area": (lambda m: vcg_area(m.vertices, m.faces), EXACT),
    "slope_mean": (lambda m: slope.slope(m, "doolkit").slope, DOUBLE),
    "slope_n_nan": (lambda m: int(np.isnan(slope.slope(m, "doolkit").face_slopes).sum()), EXACT),
    "angularity_mean": (slope.angularity, DOUBLE),
    "inclin_mean": (slope.inclination, DOUBLE),
    "elev_mean": (relief.elevation, SINGLE),
    "elev_max": (relief.elevation_maximum, SINGLE),
    "rfi_Ungar": (lambda m: rfi.rfi(m, "concave_hull").ratio, DOUBLE),
    "rfi_Boyer": (lambda m: rfi.rfi(m, "concave_hull").rfi, DOUBLE),
    "rfi_Guy": (relief.gamma, SINGLE),
    "area2d_concave": (lambda m: rfi.doolkit_footprint(m.vertices, "concave"), DOUBLE),
    "area2d_convex": (lambda m: rfi.doolkit_footprint(m.vertices, "convex"), DOUBLE),
    "arc_mean": (_arc("mean"), SINGLE),
    "arc_positive_mean": (_arc("positive"), SINGLE),
    "arc_negative_mean": (_arc("negative"), SINGLE),
    "dne_total": (lambda m: dne.doolkit_dne(m).dne, EXACT),
    "opc": (_opc(0.0), EXACT),
    "opc_rotation_-22.5": (_opc(-22.5), EXACT),
    "opc_bins4_rotation_-45": (_opc(-45.0, bins=4), EXACT),
    "opcr": (lambda m: opc.opcr(m, "doolkit").opcr, EXACT),
    "shape_FormFactor": (lambda m: relief.shape_indices(m).form_factor, SINGLE),
    "shape_Elongation": (lambda m: relief.shape_indices(m).elongation, SINGLE),
    "shape_K": (lambda m: relief.shape_indices(m).lemniscate, SINGLE),
    "hypso_hypsodonty": (lambda m: relief.hypsodonty(m).hypsodonty, EXACT),
    "hypso_height": (lambda m: relief.hypsodonty(m).height, EXACT),
    "hypso_length": (lambda m: relief.hypsodonty(m).length, EXACT),
    "hypso_width": (lambda m: relief.hypsodonty(m).width, EXACT),
    "dkprofile_elev_auc": (lambda m: relief.elevation_profile(m).auc, SINGLE),
    "dkprofile_elev_slope": (lambda m: relief.elevation_profile(m).slope, EXACT),
    "rrate_cusps": (lambda m: relief.relief_rate(m, 0.5, "upper"), SINGLE),
    "rrate_basins": (lambda m: relief.relief_rate(m, 0.5, "lower"), SINGLE),
}


def test_every_value_of_the_table_has_its_computation():
    metrics = {metric for values in doolkit_values().values() for metric in values}
    assert metrics == set(COMPUTED)


@pytest.mark.parametrize("name", SURFACES)
def test_every_value_is_doolkits(name):
    mesh = read_as_doolkit(name)
    misses = []
    for metric, expected in doolkit_values()[name].items():
        compute, tolerance = COMPUTED[metric]
        found = float(compute(mesh))
        if not (found == expected or abs(found - expected) <= tolerance * abs(expected)):
            misses.append(f"{metric}: {found!r} against doolkit's {expected!r}")
    assert not misses, misses
