"""The interactive page: it parses, and it carries exactly the mesh and the values that
`dnekit ariadne --per-vertex` writes."""

import base64
import csv
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from conftest import data_mesh, data_mesh_names
from dnekit import clean_mesh, load_mesh
from dnekit.cli import main
from dnekit.inspection.layers import mesh_layers
from dnekit.inspection.view import LAYERS


class Scripts(HTMLParser):
    def __init__(self):
        super().__init__()
        self.scripts, self.sources, self._inside = [], [], False

    def handle_starttag(self, tag, attributes):
        if tag == "script":
            self._inside = True
            self.sources += [value for name, value in attributes if name == "src"]
            self.scripts.append("")

    def handle_endtag(self, tag):
        self._inside = tag != "script" and self._inside

    def handle_data(self, data):
        if self._inside:
            self.scripts[-1] += data


def plotted_traces(page: str) -> list[dict]:
    """The traces of the page's Plotly.newPlot call, with binary arrays decoded."""
    parser = Scripts()
    parser.feed(page)
    (call,) = [s for s in parser.scripts if "Plotly.newPlot" in s]
    arguments = re.search(r"Plotly\.newPlot\(\s*\"[^\"]+\",\s*(\[.*?\]),\s*\{\"", call, re.S)
    traces = json.loads(arguments.group(1))

    def decode(value):
        if isinstance(value, dict) and "bdata" in value:
            return np.frombuffer(base64.b64decode(value["bdata"]), dtype=value["dtype"])
        return value

    return [{key: decode(value) for key, value in trace.items()} for trace in traces]


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("view")
    mesh = data_mesh("molar_Tooth.ply")
    assert (
        main(
            [
                "view",
                str(mesh),
                "--output",
                str(folder / "tooth.html"),
                "--js",
                "shared",
                "--distance",
                "euclidean",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "ariadne",
                str(mesh),
                "--distance",
                "euclidean",
                "--output",
                str(folder / "totals.csv"),
                "--per-vertex",
                str(folder),
            ]
        )
        == 0
    )
    return folder


def menu_entries(page: str) -> list[dict]:
    """The layer menu's entries of the page's Plotly.newPlot call."""
    parser = Scripts()
    parser.feed(page)
    (call,) = [s for s in parser.scripts if "Plotly.newPlot" in s]
    layout = json.loads(re.search(r'"updatemenus":(\[.*\]),"showlegend"', call, re.S).group(1))
    return layout[0]["buttons"]


def decoded(spec) -> np.ndarray:
    return np.frombuffer(base64.b64decode(spec["bdata"]), dtype=spec["dtype"])


def csv_row(tmp_path, *command) -> dict:
    out = tmp_path / f"{command[0]}.csv"
    assert main([*command, "--output", str(out)]) == 0
    with open(out, newline="") as stream:
        (row,) = list(csv.DictReader(stream))
    return row


def test_page_holds_the_mesh_and_the_per_vertex_values(page):
    html = (page / "tooth.html").read_text()
    parser = Scripts()
    parser.feed(html)
    assert parser.sources == ["plotly.min.js"] and (page / "plotly.min.js").is_file()
    traces = plotted_traces(html)
    assert [t["name"] for t in traces] == [
        "mesh",
        "footprint outline",
        "cervical margin",
        "crown up",
        "margin plane",
    ]
    mesh = load_mesh(data_mesh("molar_Tooth.ply"))
    clean = clean_mesh(mesh, warn_components=False)
    with open(page / "molar_Tooth.ply.ariadne.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    surface = traces[0]
    # The mesh as the file gives it; ariaDNE's values on the vertices its cleaning kept.
    assert len(surface["x"]) == mesh.n_vertices and len(surface["i"]) == mesh.n_faces
    np.testing.assert_array_equal(surface["x"], mesh.vertices[:, 0])
    np.testing.assert_array_equal(clean.vertex_index, [int(r["vertex"]) for r in rows])
    # The page's values are the per-vertex table's, to every printed digit.
    np.testing.assert_array_equal(
        surface["intensity"][clean.vertex_index], [float(r["local_energy_0.08"]) for r in rows]
    )
    np.testing.assert_array_equal(surface["customdata"], np.arange(mesh.n_vertices))
    entries = menu_entries(html)
    assert [e["label"] for e in entries] == list(LAYERS.values())
    signed = decoded(entries[2]["args"][0]["intensity"][0])[clean.vertex_index]
    convex = np.array([r["convex_0.08"] == "1" for r in rows])
    np.testing.assert_array_equal(
        signed > 0, convex & (surface["intensity"][clean.vertex_index] > 0)
    )
    with open(page / "totals.csv", newline="") as stream:
        (total,) = list(csv.DictReader(stream))
    assert f"{float(total['ariadne']):.6g}" in html
    # Only the first layer's overlays (none) are shown; the title is the first layer's.
    assert [t.get("visible", True) for t in traces] == [True, False, False, False, False]
    # Each menu entry shows its own overlays and no other.
    shown = {e["label"]: e["args"][0]["visible"] for e in entries}
    assert shown["RFI footprint"] == [True, True, False, False, False]
    assert shown["cervical margin"] == [True, False, True, True, True]
    assert shown["DNE discarded"] == [True, False, False, False, False]


@pytest.mark.parametrize("name", data_mesh_names())
def test_the_layers_count_what_the_commands_count(name, tmp_path):
    """What a layer shows is what the command's CSV row says, on every test mesh."""
    path = str(data_mesh(name))
    layers = mesh_layers(load_mesh(path), 0.08, "euclidean")
    dne_row = csv_row(tmp_path, "dne", path)
    counts = layers.discard_counts()
    assert counts["boundary"] == int(dne_row["n_boundary_faces"])
    assert counts["outlier"] == int(dne_row["n_outlier_faces"])
    assert counts["ill-conditioned"] == int(dne_row["n_ill_conditioned_faces"])
    assert counts["degenerate"] == int(dne_row["n_degenerate_faces"])
    assert counts["dropped on reading"] == len(layers.faces) - int(dne_row["n_faces"])
    assert layers.dne_total == float(dne_row["dne"])
    # DNE's total is the sum of the drawn energies of the faces it kept.
    kept = layers.dne_discard == 0
    assert np.nansum(layers.dne_energy[kept]) == pytest.approx(layers.dne_total, rel=1e-12)
    opc_row = csv_row(tmp_path, "opc", path)
    assert layers.opc_total == int(opc_row["opc"])
    assert " ".join(map(str, layers.opc_per_bin)) == opc_row["opc_bins"]
    rfi_row = csv_row(tmp_path, "rfi", path)
    assert layers.area_2d == float(rfi_row["area_2d"])
    assert layers.area_3d == float(rfi_row["area_3d"])
    assert layers.slope_total == float(csv_row(tmp_path, "slope", path)["slope"])
    assert layers.arc_total == float(csv_row(tmp_path, "arc", path)["arc"])
    # Every test mesh is an open crown surface: it has an outline and a margin.
    assert len(layers.footprint) > 0 and layers.margin is not None
    assert len(layers.margin) == len(np.unique(layers.margin)) > 3


def test_shared_page_stays_small_and_inline_page_is_self_contained(page, tmp_path):
    assert (page / "tooth.html").stat().st_size < 1_500_000  # 10,000 faces, every layer
    mesh = data_mesh("signdne_low.ply")
    assert main(["view", str(mesh), "-o", str(tmp_path / "alone.html"), "--metric", "dne"]) == 0
    html = (tmp_path / "alone.html").read_text()
    parser = Scripts()
    parser.feed(html)
    assert parser.sources == [] and "plotly.js v" in html
    assert not (tmp_path / "plotly.min.js").exists()
    surface = plotted_traces(html)[0]
    assert surface["intensitymode"] == "cell" and len(surface["intensity"]) == 1999
    # Pages are reproducible: the same mesh and options give the same bytes.
    assert main(["view", str(mesh), "-o", str(tmp_path / "again.html"), "--metric", "dne"]) == 0
    assert (tmp_path / "again.html").read_bytes() == (tmp_path / "alone.html").read_bytes()


def test_view_refuses_a_page_that_is_not_html(tmp_path, capsys):
    mesh = data_mesh("signdne_low.ply")
    assert main(["view", str(mesh), "-o", str(tmp_path / "a.png")]) == 1
    assert "name it .html" in capsys.readouterr().err


def test_a_closed_surface_has_every_layer_but_the_footprint_and_the_margin(tmp_path):
    from dnekit import Mesh
    from dnekit.mesh.formats import save_ply
    from dnekit.mesh.shapes import icosphere

    save_ply(tmp_path / "ball.ply", Mesh(*icosphere(2)))
    assert main(["view", str(tmp_path / "ball.ply"), "-o", str(tmp_path / "ball.html")]) == 0
    html = (tmp_path / "ball.html").read_text()
    assert "a closed surface has no footprint" in html
    assert "a closed surface: no cervical margin" in html
    # Only the footprint outline (empty) beside the mesh: no margin, arrow or plane.
    assert [t["name"] for t in plotted_traces(html)] == ["mesh", "footprint outline"]


def test_a_file_name_is_text_in_the_title_never_markup(tmp_path):
    from dnekit import Mesh
    from dnekit.mesh.formats import save_ply
    from dnekit.mesh.shapes import hemisphere

    hostile = tmp_path / "<a href=javascript:alert(1)>x<b>.ply"
    save_ply(hostile, Mesh(*hemisphere(8, 16)))
    assert main(["view", str(hostile), "-o", str(tmp_path / "page.html")]) == 0
    page = (tmp_path / "page.html").read_text()
    assert "&lt;a href=javascript:alert(1)&gt;x&lt;b&gt;.ply" in page
    assert "<a href=javascript" not in page
