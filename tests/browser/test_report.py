"""The study's Snakemake report and one of its specimen pages, in Debian's Chromium: they
open from the file system with no console error and no network request."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from chromium import ARTEFACTS, Visit, browser  # noqa: E402, F401 (browser: the fixture)

# With the regression study of tests/test_workflow.py (built once by that group's worker).
pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("workflow")]


def test_the_report_and_a_specimen_page_open_cleanly(browser, small_study):  # noqa: F811
    from test_workflow import snakemake

    report = small_study / "results" / "report.html"
    if not report.is_file():
        done = snakemake(small_study, "--report", "results/report.html")
        assert done.returncode == 0, done.stderr[-2000:]
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    visit = Visit(browser, report, ready="body")
    try:
        visit.page.wait_for_timeout(3000)
        visit.page.screenshot(path=str(ARTEFACTS / "report.png"))
        assert "claims" in visit.page.content()
        assert visit.errors == [] and visit.requests == []
        # Nothing injected: no element with an inline event handler or a javascript: link
        # (a sample sheet's text once reached the report unescaped through rule params).
        injected = visit.page.evaluate(
            """() => Array.from(document.querySelectorAll('*')).filter(e =>
                Array.from(e.attributes).some(a => a.name.startsWith('on') ||
                    /^\\s*javascript:/i.test(a.value))).length"""
        )
        assert injected == 0
    finally:
        visit.close()
    page = sorted((small_study / "results" / "views").glob("*.html"))[0]
    visit = Visit(browser, page)
    try:
        visit.page.screenshot(path=str(ARTEFACTS / f"study_{page.stem}.png"))
        assert visit.canvas_spread() > 5
        assert visit.errors == [] and visit.requests == []
    finally:
        visit.close()
