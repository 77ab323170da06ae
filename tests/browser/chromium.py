"""Debian's Chromium driven by Playwright, for the browser tests: the browser (Debian's
`chromium`, installed where it is missing: root and apt, or the tests are skipped with the
reason), and a page opened from the file system with its console errors, page errors and
network requests recorded (every request that is not for a local file is refused)."""

from __future__ import annotations

import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from debian_packages import Unavailable, ensure_installed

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


class Visit:
    """A page opened with its console errors, page errors and network requests recorded."""

    def __init__(self, browser, path: Path, ready: str = "#dnekit-view canvas"):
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
        self.page.wait_for_selector(ready, timeout=60_000)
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
        """Pick `label` in the page's layer menu."""
        self.page.locator("#dnekit-view .updatemenu-header-group").click()
        exactly = re.compile(f"^{re.escape(label)}$")
        self.page.locator("#dnekit-view .updatemenu-dropdown-button", has_text=exactly).click()
        self.page.wait_for_timeout(700)

    def close(self) -> None:
        self.context.close()


# One browser for every test module of a process that asks for it: each module imports the
# fixture, so each has a session fixture of its own, and Playwright's synchronous API can run
# only one at a time in a process.
_SHARED = {"users": 0}


@pytest.fixture(scope="session")
def browser():
    try:
        ensure_installed(["chromium"], ["chromium"])
    except Unavailable as reason:
        pytest.skip(str(reason))
    from playwright.sync_api import sync_playwright

    if _SHARED["users"] == 0:
        manager = sync_playwright()
        playwright = manager.__enter__()
        _SHARED["manager"] = manager
        _SHARED["browser"] = playwright.chromium.launch(
            executable_path=shutil.which("chromium"), headless=True, args=CHROMIUM_ARGUMENTS
        )
    _SHARED["users"] += 1
    try:
        yield _SHARED["browser"]
    finally:
        _SHARED["users"] -= 1
        if _SHARED["users"] == 0:
            _SHARED.pop("browser").close()
            _SHARED.pop("manager").__exit__(None, None, None)
