"""Every value doolkit 1.42.2 computed on its own seven surfaces
(tests/data/doolkit/doolkit_1.42.2_live.tsv), by dnekit's doolkit conventions on the mesh
as doolkit reads it (Rvcg), to the tolerance its computation allows: 1e-9 relative where
doolkit computes in double precision, 1e-6 where a step runs in VCGlib's single precision
(elevations from Rvcg's barycentres), exactly for counts and for what doolkit rounds."""

import numpy as np
import pytest

from dnekit.mesh.rvcg import vcg_area
from dnekit.metrics import arc, dne, opc, relief, rfi, slope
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


# Which program each preset follows reads the file through Rvcg (molaR, doolkit) or as
# written (MorphoTester, dnekit's exact footprint): written out here, apart from the registry.
READINGS = [
    ("dne", "--preset", "molar", True),
    ("dne", "--preset", "doolkit", True),
    ("dne", "--preset", "morphotester", False),
    ("rfi", "--rfi-preset", "exact", False),
    ("rfi", "--rfi-preset", "molar", True),
    ("rfi", "--rfi-preset", "doolkit", True),
    ("rfi", "--rfi-preset", "morphotester", False),
    ("opc", "--opc-preset", "molar", True),
    ("opc", "--opc-preset", "doolkit", True),
    ("opc", "--opc-preset", "morphotester", False),
    ("opcr", "--opc-preset", "doolkit", True),
    ("opcr", "--opc-preset", "morphotester", False),
    ("slope", "--slope-preset", "molar", True),
    ("slope", "--slope-preset", "doolkit", True),
    ("arc", "--arc-preset", "molar", True),
    ("arc", "--arc-preset", "doolkit", True),
    ("gamma", None, None, True),
    ("hypsodonty", None, None, True),
    ("elevation", None, None, True),
    ("angularity", None, None, True),
    ("shape_indices", None, None, True),
]


def seamed_tooth(folder):
    """molaR's Tooth with a seam: the faces right of its middle get copies of the vertices
    they share with the others (same positions), and a stray vertex in no face below and
    beside the crown, written in double precision. Rvcg merges the copies, drops the stray
    vertex and rounds to single precision; read as written, the seam is a boundary through
    the crown, the stray vertex counts where vertices do and every digit is kept."""
    from conftest import data_mesh
    from dnekit.mesh.formats import load_mesh

    mesh = load_mesh(data_mesh("molar_Tooth.ply"))
    vertices, faces = mesh.vertices, mesh.faces.copy()
    right = vertices[faces].mean(axis=1)[:, 0] > np.median(vertices[:, 0])
    shared = np.intersect1d(faces[right].ravel(), faces[~right].ravel())
    copies = {int(v): len(vertices) + k for k, v in enumerate(shared)}
    faces[right] = np.vectorize(lambda v: copies.get(int(v), v))(faces[right])
    stray = [vertices[:, 0].max() + 1.0, vertices[:, 1].max() + 1.0, vertices[:, 2].min() - 1.0]
    vertices = np.vstack([vertices, vertices[shared], stray]) * (1 + 1e-9)
    path = folder / "seamed.ply"
    header = [
        "ply",
        "format ascii 1.0",
        f"element vertex {len(vertices)}",
        "property double x",
        "property double y",
        "property double z",
        f"element face {len(faces)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines = [" ".join(repr(float(c)) for c in v) for v in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in f) for f in faces]
    path.write_text("\n".join(header + lines) + "\n")
    return path


@pytest.mark.parametrize(("name", "flag", "preset", "as_rvcg"), READINGS)
def test_every_preset_bearing_column_comes_from_its_programs_reading(
    name, flag, preset, as_rvcg, tmp_path
):
    import argparse
    import warnings

    from dnekit.cli import main
    from dnekit.errors import DnekitError
    from dnekit.mesh.formats import load_mesh
    from dnekit.mesh.rvcg import rvcg_read
    from dnekit.metrics.registry import METRICS, defaults
    from test_cli import read_rows

    path = seamed_tooth(tmp_path)
    out = tmp_path / "row.csv"
    command = ["metrics", str(path), "--metrics", name, "--orient", "none", "--output", str(out)]
    if flag:
        command += [flag, preset]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(command) == 0
        (row,) = read_rows(out)
        options = argparse.Namespace(**vars(defaults(METRICS[name])))
        dest = {"--preset": "preset", "--rfi-preset": "rfi_preset", "--opc-preset": "opc_preset"}
        if flag:
            setattr(options, dest.get(flag, flag.removeprefix("--").replace("-", "_")), preset)
        plain = load_mesh(path)
        read = {False: plain, True: rvcg_read(load_mesh(path, round_to_declared=True))}
        expected = METRICS[name].columns(read[as_rvcg], options)
        try:
            other = METRICS[name].columns(read[not as_rvcg], options)
        except DnekitError:
            other = {}  # the other reading cannot even be measured (a vertex in no face)
    for column, value in expected.items():
        assert row[column] == str(value), column
    assert any(str(other.get(column)) != str(value) for column, value in expected.items())


def test_single_precision_overflow_is_a_clear_refusal():
    # doolkit's arithmetic is Rvcg's single precision: a crown in units that overflow it is
    # refused by name, never measured as inf or nan.
    from dnekit.errors import MeshError
    from dnekit.mesh.core import Mesh
    from dnekit.mesh.shapes import hemisphere

    vertices, faces = hemisphere(8, 24)
    huge = Mesh(vertices * 1e25, faces, path="huge.ply")
    for compute in (
        lambda: dne.doolkit_dne(huge),
        lambda: rfi.rfi(huge, "concave_hull"),
        lambda: relief.elevation(Mesh(vertices * 1e40, faces, path="huge.ply")),
    ):
        with pytest.raises(MeshError, match="huge.ply: .*single precision"):
            compute()
