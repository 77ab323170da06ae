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

import io
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from conftest import data_mesh  # noqa: E402
from debian_packages import Unavailable, ensure_installed  # noqa: E402
from dnekit.cli import main  # noqa: E402
from dnekit.view import LAYERS  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]
ARTEFACTS = Path(__file__).resolve().parents[2] / "test-artefacts" / "browser"
CHROMIUM_ARGUMENTS = [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
]


@pytest.fixture(scope="module")
def browser():
    try:
        ensure_installed(["chromium"], ["chromium"])
    except Unavailable as reason:
        pytest.skip(str(reason))
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=shutil.which("chromium"), headless=True, args=CHROMIUM_ARGUMENTS
        )
        yield browser
        browser.close()


class Visit:
    """A page opened with its console errors, page errors and network requests recorded."""

    def __init__(self, browser, path: Path):
        self.context = browser.new_context(viewport={"width": 1200, "height": 800})
        self.page = self.context.new_page()
        self.errors, self.requests = [], []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))

        def route(request_route):
            url = request_route.request.url
            if url.startswith("file://"):
                request_route.continue_()
            else:
                self.requests.append(url)
                request_route.abort()

        self.page.route("**/*", route)
        self.page.goto(path.as_uri())
        self.page.wait_for_selector("#dnekit-view canvas", timeout=60_000)
        self.page.wait_for_timeout(1500)

    def canvas_spread(self) -> float:
        """The standard deviation of the 3D scene's pixels (0 for a blank canvas)."""
        from PIL import Image

        box = self.page.locator("#dnekit-view canvas").first.bounding_box()
        shot = self.page.screenshot(clip=box)
        return float(np.asarray(Image.open(io.BytesIO(shot)).convert("L"), dtype=float).std())

    def state(self) -> dict:
        return self.page.evaluate(
            """() => { const gd = document.getElementById('dnekit-view');
                return { visible: gd._fullData.map(t => t.visible === true),
                         intensity: Array.from(gd._fullData[0].intensity.slice(0, 50)),
                         length: gd._fullData[0].intensity.length,
                         title: gd.layout.title.text }; }"""
        )

    def choose(self, label: str) -> None:
        self.page.locator("#dnekit-view .updatemenu-header-group").click()
        exactly = re.compile(f"^{re.escape(label)}$")
        self.page.locator("#dnekit-view .updatemenu-dropdown-button", has_text=exactly).click()
        self.page.wait_for_timeout(700)

    def close(self) -> None:
        self.context.close()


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
def test_a_page_draws_switches_every_layer_and_keeps_to_itself(browser, pages, name):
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
        assert seen["cervical margin"]["visible"] == [True, False, True, True]
        assert seen["DNE"]["visible"] == [True, False, False, False]
        assert seen["DNE"]["intensity"] != seen["ariaDNE"]["intensity"]
        assert seen["OPC patches"]["intensity"] != seen["DNE discarded"]["intensity"]
        assert visit.errors == [] and visit.requests == []
    finally:
        visit.close()
