"""The interactive page: it parses, and it carries exactly the mesh and the values that
`dnekit ariadne --per-vertex` writes."""

import base64
import csv
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from conftest import data_mesh
from dnekit import clean_mesh, load_mesh
from dnekit.cli import main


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


def test_page_holds_the_mesh_and_the_per_vertex_values(page):
    html = (page / "tooth.html").read_text()
    parser = Scripts()
    parser.feed(html)
    assert parser.sources == ["plotly.min.js"] and (page / "plotly.min.js").is_file()
    traces = plotted_traces(html)
    assert [t["name"] for t in traces] == ["ariaDNE", "DNE", "convex / concave"]
    clean = clean_mesh(load_mesh(data_mesh("molar_Tooth.ply")), warn_components=False)
    with open(page / "molar_Tooth.ply.ariadne.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    for trace in traces:
        assert len(trace["x"]) == clean.n_vertices == len(rows)
        assert len(trace["i"]) == clean.n_faces
    aria = traces[0]
    # The page's values are the per-vertex table's, to every printed digit.
    np.testing.assert_array_equal(aria["intensity"], [float(r["local_energy_0.08"]) for r in rows])
    np.testing.assert_array_equal(aria["customdata"], [int(r["vertex"]) for r in rows])
    convex = np.array([r["convex_0.08"] == "1" for r in rows])
    np.testing.assert_array_equal(traces[2]["intensity"] > 0, convex & (aria["intensity"] > 0))
    assert traces[1]["intensitymode"] == "cell" and len(traces[1]["intensity"]) == clean.n_faces
    with open(page / "totals.csv", newline="") as stream:
        (total,) = list(csv.DictReader(stream))
    assert f"{float(total['ariadne']):.6g}" in html
    assert [t.get("visible", True) for t in traces] == [True, False, False]


def test_shared_page_stays_small_and_inline_page_is_self_contained(page, tmp_path):
    assert (page / "tooth.html").stat().st_size < 3_000_000
    mesh = data_mesh("signdne_low.ply")
    assert main(["view", str(mesh), "-o", str(tmp_path / "alone.html"), "--metric", "dne"]) == 0
    html = (tmp_path / "alone.html").read_text()
    parser = Scripts()
    parser.feed(html)
    assert parser.sources == [] and "plotly.js v" in html
    assert not (tmp_path / "plotly.min.js").exists()
    assert [t.get("visible", True) for t in plotted_traces(html)] == [False, True, False]
    # Pages are reproducible: the same mesh and options give the same bytes.
    assert main(["view", str(mesh), "-o", str(tmp_path / "again.html"), "--metric", "dne"]) == 0
    assert (tmp_path / "again.html").read_bytes() == (tmp_path / "alone.html").read_bytes()


def test_view_refuses_a_page_that_is_not_html(tmp_path, capsys):
    mesh = data_mesh("signdne_low.ply")
    assert main(["view", str(mesh), "-o", str(tmp_path / "a.png")]) == 1
    assert "name it .html" in capsys.readouterr().err
