"""concaveman's concave hull and doolkit 1.42's footprints and relief indices.

The hulls are compared index by index with mapbox's concaveman 1.1.1 itself
(tests/data/conformance/concaveman_1.1.1_cases.json), and the footprints and relief indices
with what doolkit 1.42.2 computed on its own surfaces (tests/data/doolkit)."""

import json

import numpy as np
import pytest

from conftest import TEST_DATA
from dnekit.errors import MeshError, ParameterError
from dnekit.mesh.core import Mesh
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.rvcg import rvcg_read, vcg_area
from dnekit.metrics.concave_hull import concave_hull
from dnekit.metrics.polygons import (
    convex_hull_order,
    jsonlite_rounded,
    orientation_sign,
    polygon_area,
)
from dnekit.metrics.rfi import doolkit_footprint, rfi

DOOLKIT = TEST_DATA / "doolkit"
SURFACES = sorted(p.name for p in DOOLKIT.glob("*.ply"))


def doolkit_values() -> dict:
    import csv

    with open(DOOLKIT / "doolkit_1.42.2_live.tsv", newline="") as stream:
        rows = list(csv.DictReader(stream, delimiter="\t"))
    values = {}
    for row in rows:
        values.setdefault(row["mesh"], {})[row["metric"]] = float(row["value"])
    return values


def read_as_doolkit(name: str) -> Mesh:
    return rvcg_read(load_mesh(DOOLKIT / name, round_to_declared=True))


def test_the_seven_surfaces_and_their_values_are_there():
    assert len(SURFACES) == 7
    assert set(doolkit_values()) == set(SURFACES)


CASES = json.loads((TEST_DATA / "conformance" / "concaveman_1.1.1_cases.json").read_text())


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_hull_is_concavemans_index_for_index(name, engine):
    points = np.array(CASES[name]["points"], dtype=float)
    assert concave_hull(points, engine=engine).tolist() == CASES[name]["hull"]


def test_the_cases_cover_what_they_are_named_for():
    # Collinear points: the ring is the two ends and back (the middle points dropped).
    assert len(CASES["collinear"]["hull"]) == 3
    # Two clusters: the ring reaches into both, digging between them.
    points = np.array(CASES["two_clusters"]["points"])
    ring = points[CASES["two_clusters"]["hull"]]
    assert (ring[:, 0] < 1.0).any() and (ring[:, 0] > 4.0).any()
    convex = points[np.r_[convex_hull_order(points), convex_hull_order(points)[:1]]]
    assert polygon_area(ring) < 0.9 * polygon_area(convex)
    # Repeated points: each index on the ring once.
    hull = CASES["repeated_points"]["hull"]
    assert len(set(hull[:-1])) == len(hull) - 1


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_hull_is_the_readable_one(seed):
    rng = np.random.default_rng(seed)
    points = rng.random((1500, 2))
    if seed % 2:
        points = np.round(points * 40) / 8  # a lattice: ties everywhere
    assert (concave_hull(points) == concave_hull(points, engine="python")).all()


def test_orientation_is_exact_where_doubles_are_not():
    # Three points on a line that doubles cannot tell from a turn.
    a, b = np.array([[0.1, 0.1]]), np.array([[0.3, 0.3]])
    c = np.array([[0.7, 0.7]])
    assert orientation_sign(a, b, c).tolist() == [int(np.sign(_exact(a[0], b[0], c[0])))]
    nudged = np.array([[0.7, np.nextafter(0.7, 1.0)]])
    assert orientation_sign(a, b, nudged)[0] == int(np.sign(_exact(a[0], b[0], nudged[0])))
    assert orientation_sign(a, b, nudged)[0] != 0


def _exact(a, b, c):
    from fractions import Fraction

    ax, ay, bx, by, cx, cy = (Fraction(float(v)) for v in (*a, *b, *c))
    return (ay - cy) * (bx - cx) - (ax - cx) * (by - cy)


def test_jsonlite_rounding():
    # What jsonlite's num_to_char (modp_dtoa2, 4 decimals) makes of them: a tie goes up from
    # an odd last digit only (1.03125 = 1 + 1/32 is exactly 1.0312|5); 12.34565 is
    # 12.3456499... in binary; a carry reaches the whole part; 1e-5 and below keep 5
    # significant digits.
    values = np.array([1.03125, 1.21875, 12.34565, 0.99996, 2.00004, 7.5e-06, 0.0, -1.23456])
    assert jsonlite_rounded(values).tolist() == [
        1.0312,
        1.2188,
        12.3456,
        1.0,
        2.0,
        7.5e-06,
        0.0,
        -1.2346,
    ]


def test_bad_points_are_refused():
    with pytest.raises(ParameterError, match=r"\(n, 2\)"):
        concave_hull(np.zeros((4, 3)))
    with pytest.raises(ParameterError, match="finite"):
        concave_hull(np.array([[0.0, 0.0], [np.nan, 1.0], [1.0, 0.0]]))
    with pytest.raises(ParameterError, match="unknown engine"):
        concave_hull(np.zeros((3, 2)), engine="js")


@pytest.mark.parametrize("name", SURFACES)
def test_footprints_and_relief_indices_are_doolkits(name):
    expected = doolkit_values()[name]
    mesh = read_as_doolkit(name)
    assert (mesh.n_vertices, len(mesh.faces)) == (expected["n_vertices"], expected["n_faces"])
    # Rvcg's single-precision area, bit for bit.
    assert vcg_area(mesh.vertices, mesh.faces) == expected["area"]
    for method in ("concave", "convex"):
        area = doolkit_footprint(mesh.vertices, method)
        assert area == pytest.approx(expected[f"area2d_{method}"], rel=1e-9, abs=0)
    concave = rfi(mesh, "concave_hull")
    assert concave.ratio == pytest.approx(expected["rfi_Ungar"], rel=1e-9, abs=0)
    assert concave.rfi == pytest.approx(expected["rfi_Boyer"], rel=1e-9, abs=0)
    assert concave.area_3d == expected["area"]


def test_a_footprint_lost_to_jsonlites_rounding_is_refused():
    # doolkit's concave footprint goes through 4 decimals in the file's units: a strip
    # 3e-5 wide has none left (its second row rounds onto its first), its convex one does.
    x = np.arange(11.0)
    vertices = np.vstack(
        [np.column_stack([x, 0 * x, np.sin(x)]), np.column_stack([x, 0 * x + 3e-5, np.cos(x)])]
    )
    faces = np.array(
        [[k, k + 1, k + 12] for k in range(10)] + [[k, k + 12, k + 11] for k in range(10)]
    )
    strip = Mesh(vertices, faces, path="strip.ply")
    with pytest.raises(MeshError, match="strip.ply: doolkit's concave hull .* has no area"):
        rfi(strip, "concave_hull")
    assert rfi(strip, "convex_hull").area_2d == pytest.approx(10 * 3e-5)


def test_rfi_command_with_doolkits_preset(tmp_path, capsys):
    from dnekit.cli import main
    from test_cli import read_rows

    name = "doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply"
    expected = doolkit_values()[name]
    out = tmp_path / "rfi.csv"
    for footprint, extra in (("concave", []), ("convex", ["--footprint", "convex"])):
        assert (
            main(["rfi", str(DOOLKIT / name), "--preset", "doolkit", *extra, "--output", str(out)])
            == 0
        )
        (row,) = read_rows(out)
        assert row["preset"] == "doolkit"
        assert float(row["area_2d"]) == pytest.approx(expected[f"area2d_{footprint}"], rel=1e-9)
        assert float(row["area_3d"]) == expected["area"]
        if footprint == "concave":
            assert float(row["rfi_ungar"]) == pytest.approx(expected["rfi_Ungar"], rel=1e-9)
            assert float(row["rfi"]) == pytest.approx(expected["rfi_Boyer"], rel=1e-9)
        # Guy's gamma as doolkit reads the file, under every footprint and preset.
        assert float(row["gamma"]) == pytest.approx(expected["rfi_Guy"], rel=1e-9)
    # The Pongo surface's unreferenced vertices: read as written, they would be its lowest
    # point; gamma is doolkit's under dnekit's own footprint too, and equals the metric's.
    assert main(["rfi", str(DOOLKIT / name), "--output", str(out)]) == 0
    exact_gamma = read_rows(out)[0]["gamma"]
    assert (
        main(
            [
                "metrics",
                str(DOOLKIT / name),
                "--metrics",
                "gamma",
                "--orient",
                "none",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    assert read_rows(out)[0]["gamma"] == exact_gamma
    assert float(exact_gamma) == pytest.approx(expected["rfi_Guy"], rel=1e-9)
    capsys.readouterr()
    assert main(["rfi", str(DOOLKIT / name), "--footprint", "convex", "--output", str(out)]) == 1
    assert "--footprint chooses between doolkit's hulls" in capsys.readouterr().err
