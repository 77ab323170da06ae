"""molaR's figures from dnekit's numbers (`dnekit.inspection.figures`, `dnekit plot`):
the numbers each draws against molaR 6.0's (tests/data/networks/molar_figures.tsv, made by
tools/networks_reference.R), and the same bytes every time."""

import csv
from pathlib import Path

import numpy as np
import pytest

from conftest import data_mesh, reference_mesh
from dnekit.cli import main
from dnekit.errors import ParameterError
from dnekit.inspection import figures
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.rvcg import rvcg_read

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "networks" / "molar_figures.tsv"
DOOLKIT = ROOT / "tests" / "data" / "doolkit"


def reference() -> dict:
    rows = {}
    with open(REFERENCE, newline="") as stream:
        for row in csv.DictReader(stream, delimiter="\t"):
            rows.setdefault(row["mesh"], []).append(row)
    return rows


def value(rows, figure, part, what) -> float:
    (row,) = [r for r in rows if (r["figure"], r["part"], r["what"]) == (figure, part, what)]
    return float(row["value"])


def test_the_density_bandwidth_is_rs():
    # R 4.2.2: bw.nrd0(c(1, 2, 4, 8, 16)); with a zero IQR the sd decides.
    assert figures.bw_nrd0(np.array([1.0, 2, 4, 8, 16])) == pytest.approx(
        2.9207538685519072, rel=1e-15
    )
    assert figures.bw_nrd0(np.array([1.0, 1, 1, 1, 5])) == pytest.approx(
        1.166872749618789, rel=1e-15
    )
    # R's density leaves non-finite values out, counts them in n, and so integrates to the
    # finite values' share
    density = figures.kernel_density(np.array([0.0, 1.0, -np.inf]))
    assert density.n == 3 and len(density.x) == 512
    assert np.trapezoid(density.y, density.x) == pytest.approx(2 / 3, abs=2e-3)


def test_the_figures_numbers_are_molars():
    for name, rows in reference().items():
        mesh = rvcg_read(load_mesh(reference_mesh(name)))
        parts = figures.dne_parts(mesh)
        for part in ("convex", "concave"):
            assert parts[f"{part}_area"] == pytest.approx(
                value(rows, "DNEpie", part, "area"), rel=1e-9
            ), name
            assert parts[f"{part}_dne"] == pytest.approx(
                value(rows, "DNEbar", part, "dne"), rel=1e-9
            ), name
        for of, label in (("dne", "DNE"), ("area", "area")):
            densities = figures.dne_density_data(mesh, of)
            for part in ("convex", "concave"):
                figure = f"DNEDensities_{label}"
                mine = densities[part]
                (n,) = {int(r["n"]) for r in rows if (r["figure"], r["part"]) == (figure, part)}
                assert mine.n == n, (name, of, part)
                assert mine.bandwidth == pytest.approx(value(rows, figure, part, "bw"), rel=1e-12)
                # The grid's ends lie 3 bandwidths past the extreme faces; the lowest log
                # energy (a face of almost none, 1e-9) is rounding in both programs.
                start, end = value(rows, figure, part, "from"), value(rows, figure, part, "to")
                assert mine.x[-1] == pytest.approx(end, abs=1e-9)
                assert abs(mine.x[0] - start) < 0.02 * (end - start)
                # R bins the values before its FFT: its curve is within a little of the
                # exact one, compared at R's own grid points.
                peak = mine.y.max()
                for at in (1, 100, 256, 400, 512):
                    where = start + (end - start) * (at - 1) / 511
                    theirs = value(rows, figure, part, f"y{at}")
                    ours = np.interp(where, mine.x, mine.y)
                    assert abs(ours - theirs) < 5e-3 * peak, (name, of, part, at)
        footprint = [r for r in rows if r["figure"] == "Check2D"]
        if footprint:
            triangles, _ = figures.footprint_data(mesh)
            assert len(triangles) == int(value(rows, "Check2D", "footprint", "triangles")), name


def test_every_figure_is_written_with_the_same_bytes_twice(tmp_path):
    tooth, hills = str(data_mesh("molar_Tooth.ply")), str(data_mesh("signdne_low.ply"))
    cases = [
        ["dne-densities", tooth],
        ["dne-densities", tooth, "--of", "area"],
        ["dne-bar", tooth, hills],
        ["dne-pie", tooth],
        ["footprint", tooth],
        ["opc-bins", tooth, "--pie"],
    ]
    for number, case in enumerate(cases):
        # every kind as PNG; two of them as SVG and PDF too (the format is matplotlib's)
        for suffix in (".png", ".svg", ".pdf") if number in (0, 2) else (".png",):
            first, second = tmp_path / f"a{number}{suffix}", tmp_path / f"b{number}{suffix}"
            assert main(["plot", *case, "-o", str(first)]) == 0
            assert main(["plot", *case, "-o", str(second)]) == 0
            assert first.read_bytes() == second.read_bytes(), case
            assert first.stat().st_size > 1000


def test_a_dne_bar_from_a_table_is_the_bar_from_the_meshes(tmp_path):
    tooth, low = str(data_mesh("molar_Tooth.ply")), str(data_mesh("signdne_low.ply"))
    table = tmp_path / "dne.csv"
    assert main(["dne", tooth, low, "-o", str(table)]) == 0
    from_table, from_meshes = tmp_path / "t.png", tmp_path / "m.png"
    assert main(["plot", "dne-bar", str(table), "-o", str(from_table)]) == 0
    assert main(["plot", "dne-bar", tooth, low, "-o", str(from_meshes)]) == 0
    assert from_table.read_bytes() == from_meshes.read_bytes()


def test_bad_plot_requests_are_refused_with_nothing_written(tmp_path, capsys):
    tooth = str(data_mesh("molar_Tooth.ply"))
    out = tmp_path / "f.png"
    for case, said in (
        (["dne-densities", tooth, tooth], "one file"),
        (["footprint", tooth, "--pie"], "--pie is for opc-bins"),
        (["opc-bins", tooth, "--of", "area"], "--of is for"),
    ):
        assert main(["plot", *case, "-o", str(out)]) == 1
        assert said in capsys.readouterr().err and not out.exists()
    bad_table = tmp_path / "t.csv"
    bad_table.write_text("file,dne\nx,1\n")
    assert main(["plot", "dne-bar", str(bad_table), "-o", str(out)]) == 1
    assert "dne_convex" in capsys.readouterr().err and not out.exists()
    with pytest.raises(ParameterError, match="not '.jpg'"):
        figures.check_output(tmp_path / "f.jpg")


def test_a_face_of_kappa_zero_is_concave_as_molar_counts_it():
    """molaR's Concave_Area takes kappa <= 0: on a flat sheet (every kappa 0) all of it."""
    from dnekit.mesh.core import Mesh
    from dnekit.mesh.shapes import grid

    parts = figures.dne_parts(Mesh(*grid(8)))
    assert parts["convex_area"] == 0 and parts["concave_area"] == pytest.approx(1.0, rel=1e-12)


def test_no_footprint_is_drawn_where_molars_rfi_stops():
    from dnekit import MeshError, load_mesh
    from dnekit.inspection import figures

    hills = load_mesh(data_mesh("molar_Hills.ply"), round_to_declared=True)
    with pytest.raises(MeshError, match=r"molar_Hills.ply: molaR's RFI stops \(alpha adjustment"):
        figures.footprint_data(hills)
