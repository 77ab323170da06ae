"""The interactive pages in a real browser: Debian's Chromium, driven by Playwright.

Debian's `chromium` package is installed by the test where it is missing (root and apt;
otherwise the test is skipped with the reason); PyPI's playwright drives it through
`executable_path`, so no browser is downloaded. WebGL is SwiftShader's (no GPU). Each page
is opened from the file system with every network request refused and recorded: the page
must draw a canvas that is not blank, every entry of its layer menu must switch the layer
(and its overlays), the title must be fully visible, and nothing may go to the console as
an error or to the network. The screenshots are kept in test-artefacts/browser/.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from chromium import ARTEFACTS, Visit, browser  # noqa: E402, F401 (browser: the fixture)

from conftest import data_mesh  # noqa: E402
from dnekit.cli import main  # noqa: E402
from dnekit.inspection.view import LAYERS  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pages")
    for name, js in (("molar_Tooth.ply", "shared"), ("signdne_low.ply", "inline")):
        output = folder / f"{name}.html"
        assert (
            main(
                [
                    "view",
                    str(data_mesh(name)),
                    "-o",
                    str(output),
                    "--js",
                    js,
                    "--distance",
                    "euclidean",
                ]
            )
            == 0
        )
    return folder


@pytest.mark.parametrize("name", ["molar_Tooth.ply", "signdne_low.ply"])
def test_a_page_draws_switches_every_layer_and_keeps_to_itself(browser, pages, name):  # noqa: F811 (the fixture)
    visit = Visit(browser, pages / f"{name}.html")
    try:
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        visit.page.screenshot(path=str(ARTEFACTS / f"{name}.png"))
        assert visit.canvas_spread() > 5, "the 3D scene is blank"
        # The title is entirely inside the page and above the menu, never under it.
        title = visit.page.locator("#dnekit-view .gtitle").bounding_box()
        menu = visit.page.locator("#dnekit-view .updatemenu-header-group").bounding_box()
        assert title["x"] >= 0 and title["y"] >= 0
        assert title["x"] + title["width"] <= 1200
        assert title["y"] + title["height"] <= menu["y"], (title, menu)
        seen = {}
        for label in LAYERS.values():
            visit.choose(label)
            state = visit.state()
            seen[label] = state
            shown = visit.page.locator("#dnekit-view .gtitle")
            assert shown.text_content() == state["title"]
            box = shown.bounding_box()
            assert box["x"] >= 0 and box["x"] + box["width"] <= 1200, label
            stem = re.sub(r"\W+", "_", label)
            visit.page.screenshot(path=str(ARTEFACTS / f"{name}.{stem}.png"))
            assert visit.canvas_spread() > 5, label
        # Every layer has its own colouring and title; the overlays follow their layer.
        titles = {state["title"] for state in seen.values()}
        assert len(titles) == len(LAYERS)
        assert seen["RFI footprint"]["visible"][:2] == [True, True]
        assert seen["cervical margin"]["visible"] == [True, False, True, True, True]
        assert seen["DNE"]["visible"] == [True, False, False, False, False]
        assert seen["DNE"]["intensity"] != seen["ariaDNE"]["intensity"]
        assert seen["OPC patches"]["intensity"] != seen["DNE discarded"]["intensity"]
        assert visit.errors == [] and visit.requests == []
    finally:
        visit.close()
