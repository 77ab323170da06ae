"""alphahull 2.5's `ahull()` and molaR 6.0's footprint, stop, warning and `findA()` against
the real programs (tests/data/alphahull, made by tools/alphahull_reference.py with R 4.2.2,
alphahull 2.5, interp 1.1.3 and molaR 6.0): the test meshes as given and mirrored, read as
Rvcg reads them, and constructed point sets."""

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from dnekit import Mesh, MeshError, load_mesh
from dnekit.mesh.rvcg import rvcg_read
from dnekit.metrics.alpha_arcs import _same_order, chained
from dnekit.metrics.alpha_hull import alpha_hull
from dnekit.metrics.molar_footprint import (
    ALONE,
    REPEATED_START,
    alpha_hull_footprint,
    find_alpha,
    find_alpha_of_points,
    molar_points,
)
from dnekit.metrics.rfi import MolarStop, rfi

ALPHAHULL = Path(__file__).resolve().parent / "data" / "alphahull"
MESHES = Path(__file__).resolve().parent / "data" / "meshes"
ARC_COLUMNS = ("c1", "c2", "r", "v.x", "v.y", "theta")


def _table(name):
    with open(ALPHAHULL / name, newline="") as stream:
        return list(csv.DictReader(stream, delimiter="\t"))


def _results():
    cases = {}
    for row in _table("results.tsv"):
        cases.setdefault(row["case"], {})[row["what"]] = row["value"].strip()
    return cases


def _arcs():
    arcs = {}
    for row in _table("arcs.tsv"):
        values = [float(row[k]) for k in ARC_COLUMNS]
        arcs.setdefault(row["case"], []).append(
            (values, int(row["end1"]) - 1, int(row["end2"]) - 1)
        )
    return arcs


def _point_sets():
    sets = {}
    for row in _table("points.tsv"):
        sets.setdefault(row["set"], []).append((float(row["x"]), float(row["y"])))
    return {name: np.array(points) for name, points in sets.items()}


RESULTS, ARCS = _results(), _arcs()
MESH_CASES = [name for name, v in RESULTS.items() if "point set" not in v.get("rfi", "point set")]
POINT_SETS = _point_sets()


def _case_mesh(name):
    mesh = load_mesh(MESHES / (name.removesuffix("_mirrored") + ".ply"))
    if name.endswith("_mirrored"):
        mesh = Mesh(mesh.vertices * [-1, 1, 1], mesh.faces[:, ::-1], path=f"{name}.ply")
    return rvcg_read(mesh)


def assert_same_arcs(hull, name):
    """The arcs alphahull gave: as many, each arc's circle, direction and angle to 1e-9
    (one to one), the same ends, and chained in its order.

    Where arcs cross, alphahull cuts them one pair after another in the order of the
    triangulation's edges, which interp's S-hull lists otherwise than Triangle: the arcs
    cut then differ a little (molaR stops on every such case, as dnekit does); both must
    have cut, nearly as many arcs, and most arcs the same."""
    theirs = ARCS[name]
    values = RESULTS[name]
    reference = np.array([arc for arc, _, _ in theirs])
    distance, nearest = cKDTree(reference).query(hull.arcs)
    if int(values["n_xahull"]) > int(values["n_points"]):
        assert hull.n_cuts > 0, name
        assert abs(len(hull.ends) - len(theirs)) <= 0.01 * len(theirs), name
        assert (distance < 1e-9).mean() > 0.97, name
        return
    assert hull.n_cuts == 0 and len(hull.points) == int(values["n_points"]), name
    assert len(hull.ends) == len(theirs) == int(values["n_arcs"]), name
    assert distance.max() < 1e-9, name
    assert len(set(nearest.tolist())) == len(theirs), name
    ends = {(start, end) for _, start, end in theirs}
    assert set(map(tuple, hull.ends.tolist())) == ends, name
    # chained: each arc starts where the one before ended
    chain = hull.ends[hull.ends[:, 0] != hull.ends[:, 1]]
    if len(chain) > 1:
        assert (chain[1:, 0] == chain[:-1, 1]).mean() > 0.9, name


FAST_CASES = ["molar_Tooth", "molar_Hills", "signdne_low", "Colobus_guereza_1938-9-9-4"]


def _check_mesh_case(name):
    mesh = _case_mesh(name)
    assert_same_arcs(alpha_hull(molar_points(mesh.vertices).scaled, 0.075), name)
    values = RESULTS[name]
    footprint = alpha_hull_footprint(mesh.vertices, 0.075)
    why = {"": "", "zero-length arc": ALONE, "repeated end1": REPEATED_START}[values["stop"]]
    assert footprint.reason == (f"alpha adjustment required ({why})" if why else ""), name
    wanted = values["find_alpha"]
    if wanted[0].isdigit():  # findA goes on where RFI stops: the alpha it finds
        assert find_alpha(mesh.vertices, 0.075) == float(wanted), name
    else:  # Hills: its own (slow) test below
        assert name.startswith("molar_Hills"), name
    if values["stop"]:
        with pytest.raises(
            MolarStop,
            match=f"{name}.ply: molaR's RFI stops at alpha 0.075: alpha adjustment required",
        ):
            rfi(mesh, "alpha_hull")
        assert values["rfi"] == "alpha adjustment required"
        return
    result = rfi(mesh, "alpha_hull")
    # molaR's own numbers, bit for bit: its area (the fan's Gram determinants in long
    # double), vcgArea's 3D area and log(sqrt(A3D) / sqrt(A2D))
    assert result.area_2d == float(values["area_2d"]), name
    assert result.rfi == pytest.approx(float(values["rfi"]), rel=1e-14, abs=0), name
    assert result.alpha_adjustment_needed == (values["alpha_warning"] == "TRUE"), name


@pytest.mark.parametrize("name", FAST_CASES)
def test_arcs_stop_warning_area_and_find_alpha_are_molars(name):
    _check_mesh_case(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in MESH_CASES if n not in FAST_CASES])
def test_arcs_stop_warning_area_and_find_alpha_are_molars_on_every_case(name):
    _check_mesh_case(name)


def test_every_case_of_the_reference_is_here():
    assert len(MESH_CASES) == 26
    assert sum(bool(RESULTS[n]["stop"]) for n in MESH_CASES) == 8
    # the cases where arcs cross and alphahull cuts them, all of which molaR stops on
    assert sorted(n for n in MESH_CASES if RESULTS[n]["n_xahull"] != RESULTS[n]["n_points"]) == [
        "molar_Hills", "molar_Hills_mirrored", "signdne_low", "signdne_low_mirrored",
        "signdne_noise1", "signdne_noise1_mirrored", "signdne_noise2", "signdne_noise2_mirrored",
    ]  # fmt: skip


@pytest.mark.slow  # findA's 72 hulls on Hills, up to alphas where many arcs cross
def test_hills_find_alpha_fails_as_molars_and_rfi_falls_back_to_the_alpha_given():
    hills = _case_mesh("molar_Hills")
    assert RESULTS["molar_Hills"]["find_alpha"] == "missing value where TRUE/FALSE needed"
    # findA fails (the warning says with what), and RFI goes on with the alpha given
    with pytest.warns(
        UserWarning, match="missing value where TRUE/FALSE needed; RFI with alpha 0.075"
    ):
        with pytest.raises(MolarStop, match="alpha adjustment required"):
            rfi(hills, "alpha_hull", find=True)


@pytest.mark.parametrize("name", ["ring", "two_clusters", "collinear_runs", "star", "random_disc"])
def test_constructed_point_sets_are_alphahulls(name):
    points = POINT_SETS[name]
    hull = alpha_hull(points, 0.075)
    assert_same_arcs(hull, name)
    stops = (
        len(np.unique(hull.ends[:, 0])) != len(hull.ends)
        or (hull.ends[:, 0] == hull.ends[:, 1]).any()
    )
    assert stops == bool(RESULTS[name]["stop"])
    wanted = RESULTS[name]["find_alpha"]
    if wanted[0].isdigit():
        assert find_alpha_of_points(points, 0.075) == float(wanted)
    else:
        with pytest.raises(
            MeshError, match=wanted.rstrip("!").replace("Alpha", "alpha").split(" after")[0]
        ):
            find_alpha_of_points(points, 0.075)


def test_points_the_same_to_15_digits_or_in_single_precision_are_refused_as_interp_does():
    # interp's tri.mesh compares the points as R prints them (15 digits): given twice, or
    # apart by less than that, they are "duplicate data points"
    assert "duplicate data points" in RESULTS["repeated_points"]["error"]
    with pytest.raises(MeshError, match="duplicate data points"):
        alpha_hull(POINT_SETS["repeated_points"], 0.075)
    square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])
    close = np.vstack([square, [0.5 + 1e-16, 0.5]])
    with pytest.raises(MeshError, match="points 4 and 5 are the same to 15 digits"):
        alpha_hull(close, 1.0)
    # S-hull then works in single precision: points the same there are duplicates to it
    # (R 4.2.2, alphahull 2.5: "shull: duplicate points found" for these)
    apart = np.vstack([square, [0.5 + 1e-13, 0.5]])
    with pytest.raises(MeshError, match="shull: duplicate points found"):
        alpha_hull(apart, 10.0)
    assert len(alpha_hull(np.vstack([square, [0.5 + 1e-6, 0.5]]), 10.0).ends) == 4
    with pytest.raises(MeshError, match="linear structure"):
        alpha_hull(np.column_stack([np.arange(5.0), np.arange(5.0)]), 1.0)
    with pytest.raises(MeshError, match="at least three"):
        alpha_hull(square[:2], 1.0)


def test_chained_order_and_rs_recycled_comparison():
    # from the first arc, each followed by the first remaining one that starts at its end
    ends = np.array([[0, 1], [5, 6], [2, 0], [1, 2], [6, 5]])
    assert chained(ends).tolist() == [0, 3, 2, 1, 4]
    assert chained(np.zeros((0, 2), dtype=np.int64)).tolist() == []
    # R's all(order == pattern) where sort() dropped a NaN angle: the shorter recycled
    pattern = ("theta1", "beta1", "beta2", "theta2")
    assert _same_order(list(pattern), pattern)
    assert not _same_order(["theta1", "beta1", "theta2", "beta2"], pattern)
    assert _same_order(["theta1", "theta1", "theta1"], ("theta1",) * 4)
    assert not _same_order(["theta1", "beta1", "beta2"], pattern)  # the 4th is theta1 again
    assert _same_order([], pattern)  # logical(0): all() is TRUE


def test_rfi_stop_in_the_command_line(tmp_path, capsys):
    from dnekit.cli import main

    hills = MESHES / "molar_Hills.ply"
    tooth = MESHES / "molar_Tooth.ply"
    output = tmp_path / "rfi.csv"
    command = ["rfi", "--preset", "molar", str(tooth), str(hills), "--output", str(output)]
    assert main(command) != 0
    assert not output.exists()
    assert (
        "molar_Hills.ply: molaR's RFI stops at alpha 0.075: alpha adjustment required"
        in capsys.readouterr().err
    )
    assert main([*command, "--keep-going"]) == 0
    assert "RFI left empty" in capsys.readouterr().err
    rows = list(csv.DictReader(open(output)))
    assert [Path(r["file"]).name for r in rows] == ["molar_Tooth.ply", "molar_Hills.ply"]
    assert rows[0]["alpha_stop"] == "" and float(rows[0]["rfi"]) == pytest.approx(
        0.5910641744, abs=1e-9
    )
    assert rows[1]["alpha_stop"] == f"alpha adjustment required ({ALONE})"
    assert rows[1]["rfi"] == rows[1]["area_2d"] == rows[1]["alpha_adjustment_needed"] == ""
    assert rows[1]["area_3d"] == "" and rows[1]["gamma"] != ""
    # What the message advises: molaR's alpha search passes on signdne_low (molaR's own
    # findAlpha's alpha, tests/data/alphahull); on Hills it fails as molaR's does, and the
    # exact footprint measures it.
    low = MESHES / "signdne_low.ply"
    assert main(["rfi", "--preset", "molar", str(low)]) == 1
    said = capsys.readouterr().err
    assert "--find-alpha searches an alpha that passes" in said and "--preset exact" in said
    assert main(["rfi", "--preset", "molar", "--find-alpha", str(low), "-o", str(output)]) == 0
    (row,) = csv.DictReader(open(output))
    assert float(row["alpha"]) == pytest.approx(0.152, abs=1e-12) and float(row["rfi"]) > 0
    assert main(["rfi", "--preset", "exact", str(hills), "-o", str(output)]) == 0
    (row,) = csv.DictReader(open(output))
    assert float(row["rfi"]) > 0


def test_the_loops_shortcut_decides_as_the_loop_does():
    """`any_pair_acts` (every pair at once) is False exactly where alphahull's loop leaves
    every arc as it was: on random point sets at many alphas, and on the reference cases."""
    from dnekit.metrics import alpha_arcs
    from dnekit.metrics import alpha_hull as hulls

    rng = np.random.default_rng(46)
    seen = set()
    for trial in range(40):
        points = rng.normal(0, 1, (150, 2)) * [1, 0.5]
        alpha = float(rng.uniform(0.15, 1.5))
        edges = hulls.delaunay_edges(points)
        _, shape = hulls.alpha_shape(edges, points, alpha)
        arcs, ends = hulls._one_sided_arcs(edges, shape, points, alpha)
        loop = alpha_arcs.CutArcs(arcs, ends, points)
        acts = alpha_arcs.any_pair_acts(arcs, ends, loop.crossings)
        try:
            loop.run()
        except MeshError:
            assert acts, trial
            continue
        after, after_ends, _ = loop.result()
        changed = len(after) != len(arcs) or not (
            np.array_equal(after, arcs) and np.array_equal(after_ends, ends)
        )
        assert acts == changed, trial
        seen.add(acts)
    assert seen == {True, False}
