"""`dnekit app` timed in Chromium, beside `dnekit metrics` on the same files.

Run from the repository root, after `./run true` has built the environment (Debian's
chromium installed):

    ./run python benchmarks/bench_app.py [--copies 2]

Printed: how long the app takes to answer its first request after it is started; the time
from the Measure click to "Done" for ten meshes of about 10,000 faces (the five shared real
teeth of 9,900-10,000 faces, each added `--copies` times under another name) with every
metric, molaR's convention, ariaDNE at 0.08 by geodesic distance, the crowns turned by their
cervix; how long a click during that run (Save settings) takes to be answered on the page;
and `dnekit metrics --metrics all --orient cervix` on the same files as one command.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "browser"))

TEETH = [
    "molar_Tooth.ply",
    "callicebus_ariadne.ply",
    "Cercocebus_atys_89373.ply",
    "Colobus_guereza_1938-9-9-4.ply",
    "Theropithecus_gelada_1963-58.ply",
]


def answer_time(page) -> float:
    """Seconds from a click on Save settings to its new message on the page (a round trip
    to the app's process), timed in the page itself."""
    return (
        page.evaluate(
            """() => new Promise(resolve => {
                const target = document.querySelector('#message');
                const before = target.textContent;
                const start = performance.now();
                const watch = new MutationObserver(() => {
                    if (target.textContent !== before) {
                        watch.disconnect();
                        resolve(performance.now() - start);
                    }
                });
                watch.observe(target, {childList: true, subtree: true, characterData: true});
                document.querySelector('#save_settings').click();
            })"""
        )
        / 1000
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=2)
    arguments = parser.parse_args()
    from chromium import CHROMIUM_ARGUMENTS
    from playwright.sync_api import sync_playwright
    from test_app import App

    work = Path(tempfile.mkdtemp(prefix="bench-app-"))
    names = []
    for copy in range(arguments.copies):
        for name in TEETH:
            target = work / f"{copy}_{name}"
            shutil.copy(ROOT / "tests" / "data" / "meshes" / name, target)
            names.append(target.name)
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; {len(names)} meshes"
    )
    app = App(work / "settings.json")
    print(f"first answer after start: {app.answered_after:.2f} s")
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=shutil.which("chromium"), headless=True, args=CHROMIUM_ARGUMENTS
            )
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(app.url)
            page.wait_for_selector("#meshes", state="attached")
            page.set_input_files("#meshes", [str(work / name) for name in names])
            page.wait_for_function(
                f"document.querySelectorAll('#files tbody tr').length == {len(names)}",
                timeout=120_000,
            )
            page.click("#all_metrics")
            page.select_option("#orient", "cervix")
            page.wait_for_timeout(500)
            idle = [answer_time(page) for _ in range(3)]
            started = time.perf_counter()
            page.click("#run")
            page.wait_for_function(
                "document.querySelector('#progress').textContent.startsWith('Measuring')"
            )
            busy = []
            while page.text_content("#progress").startswith("Measuring") and len(busy) < 5:
                busy.append(answer_time(page))
                page.wait_for_timeout(300)
            page.wait_for_function(
                "document.querySelector('#progress').textContent.startsWith('Done')",
                timeout=600_000,
            )
            measured = time.perf_counter() - started
            print(f"app, every metric on {len(names)} meshes: {measured:.1f} s")
            print(
                "a click (Save settings) answered after, idle: "
                + ", ".join(f"{1000 * t:.0f}" for t in idle)
                + " ms; during the run: "
                + ", ".join(f"{1000 * t:.0f}" for t in busy)
                + " ms"
            )
            browser.close()
    finally:
        app.stop()
    command = [sys.executable, "-m", "dnekit.cli", "metrics", *names, "--metrics", "all"]
    command += ["--orient", "cervix", "--output", "command.csv"]
    started = time.perf_counter()
    subprocess.run(command, cwd=work, check=True, capture_output=True)
    print(f"dnekit metrics, the same: {time.perf_counter() - started:.1f} s")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
