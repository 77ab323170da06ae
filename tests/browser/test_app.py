"""`dnekit app` in a real browser (Debian's Chromium, driven by Playwright): three real
meshes and a broken file added, every metric chosen under molaR's convention, measured; the
table on the page and the downloaded CSV equal `dnekit metrics` on the same files, byte for
byte, by the command line the run record gives; the broken file's reason is shown; the
settings are saved, the app restarted and the settings found again. Every request beyond
127.0.0.1 is refused and recorded, and none may be made; no console error, no traceback.
"""

from __future__ import annotations

import io
import json
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from openpyxl import load_workbook

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from chromium import ARTEFACTS, browser  # noqa: E402, F401 (browser: the fixture)

from app_process import App  # noqa: E402
from conftest import data_mesh  # noqa: E402
from dnekit.commands.batch import sha256_of  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]
TEETH = ["molar_Tooth.ply", "signdne_low.ply", "Cercocebus_atys_89373.ply"]


def workers_of(pid: int) -> list[int]:
    """The app's measuring worker processes (multiprocessing's spawned children) that still
    run: one that has ended but is not yet reaped (a zombie, whose command line can no longer
    be read) or that ends while it is looked at is no worker."""
    import psutil

    running = []
    for child in psutil.Process(pid).children(recursive=True):
        try:
            if child.status() != psutil.STATUS_ZOMBIE and "spawn_main" in " ".join(child.cmdline()):
                running.append(child.pid)
        except (psutil.ZombieProcess, psutil.NoSuchProcess):
            pass
    return running


def open_page(browser, app):  # noqa: F811 (the fixture)
    context = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    page = context.new_page()
    seen = {"errors": [], "requests": []}
    page.on("console", lambda m: m.type == "error" and seen["errors"].append(m.text))
    page.on("pageerror", lambda error: seen["errors"].append(str(error)))

    def route(request_route):
        url = request_route.request.url
        if url.startswith(f"http://127.0.0.1:{app.port}/") or url.startswith(
            f"ws://127.0.0.1:{app.port}/"
        ):
            request_route.continue_()
        else:
            seen["requests"].append(url)
            request_route.abort()

    page.route("**/*", route)
    page.goto(app.url)
    page.wait_for_selector("#meshes", state="attached", timeout=30_000)
    page.wait_for_timeout(500)
    return context, page, seen


def six_digits(cell: str) -> str:
    """A CSV cell as the page shows it by default: a decimal number to six significant digits."""
    try:
        number = float(cell)
    except ValueError:
        return cell
    return f"{number:.6g}" if any(c in cell for c in ".en") else cell


def downloaded(page, button: str) -> bytes:
    with page.expect_download() as info:
        page.click(button)
    return Path(info.value.path()).read_bytes()


def test_the_app_measures_as_the_command_does_and_keeps_its_settings(browser, tmp_path):  # noqa: F811
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    for name in TEETH:
        shutil.copy(data_mesh(name), meshes / name)
    (meshes / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\n")
    settings = tmp_path / "settings.json"
    app = App(settings)
    try:
        assert app.answered_after < 3.0, app.answered_after
        context, page, seen = open_page(browser, app)
        page.set_input_files("#meshes", [str(meshes / n) for n in [*TEETH, "broken.ply"]])
        page.wait_for_function(
            "document.querySelectorAll('#files tbody tr').length == 4", timeout=60_000
        )
        page.click("#all_metrics")
        page.select_option("#convention", "molar")
        page.fill("#bandwidths", "0.06 0.08")
        page.select_option("#distance", "euclidean")
        page.select_option("#orient", "cervix")
        page.wait_for_timeout(500)
        page.click("#run")
        page.wait_for_function(
            "document.querySelector('#progress').textContent.startsWith('Done')", timeout=180_000
        )
        assert page.text_content("#progress") == "Done: 3 of 4 files measured."
        assert "broken.ply" in page.text_content("#failures")
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(ARTEFACTS / "app_results.png"), full_page=True)

        table = downloaded(page, "#download_csv")
        record = json.loads(downloaded(page, "#download_record"))
        # The command the record gives, run where the meshes lie under the same names.
        done = subprocess.run(
            [sys.executable, "-m", "dnekit.cli", *shlex.split(record["command"])[1:]],
            cwd=meshes,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 1, done.stderr  # --keep-going over the broken file
        assert (meshes / "dnekit-metrics.csv").read_bytes() == table
        lines = table.decode().splitlines()
        header, rows = lines[0].split(","), [line.split(",") for line in lines[1:]]
        assert [row[0] for row in rows] == TEETH and "ariadne_0.06" in "".join(header)
        # The table on the page holds the same cells to six significant digits, the long
        # columns (the nine numbers of the rotation, the warnings) hidden, and says how
        # each file went.
        shown = page.locator("#results tbody tr")
        assert shown.count() == 3
        columns = [
            c.text_content() for c in page.locator("#results thead tr").first.locator("th").all()
        ]
        assert "rotation" in header and "rotation" not in columns and columns[0] == "file"
        assert set(columns) <= set(header) and len(columns) >= len(header) - 3
        for k, row in enumerate(rows):
            cells = dict(zip(header, row, strict=True))
            expected = [six_digits(cells[c]) for c in columns]
            assert [cell.text_content() for cell in shown.nth(k).locator("td").all()] == expected
        page.fill("#digits", "3")
        page.check("#long_columns")
        page.wait_for_function(
            "[...document.querySelectorAll('#results thead th')]"
            ".some(t => t.textContent == 'rotation')"
        )
        first = dict(zip(header, rows[0], strict=True))
        shown_first = shown.first.locator("td").all()
        columns = [
            c.text_content() for c in page.locator("#results thead tr").first.locator("th").all()
        ]
        value = shown_first[columns.index("dne")].text_content()
        assert value == f"{float(first['dne']):.3g}" and value != first["dne"]
        statuses = [
            row.locator("td").last.text_content() for row in page.locator("#files tbody tr").all()
        ]
        assert statuses[:3] == ["measured"] * 3 and "broken.ply" in statuses[3]
        assert {m["file"]: m["sha256"] for m in record["meshes"]} == {
            n: sha256_of(meshes / n) for n in [*TEETH, "broken.ply"]
        }
        assert "broken.ply" in record["failed"] and record["settings"]["orient"] == "cervix"
        xlsx = downloaded(page, "#download_xlsx")
        workbook = load_workbook(io.BytesIO(xlsx)).active
        cells = [list(row) for row in workbook.iter_rows()]
        assert [c.value for c in cells[0]] == header
        assert all(c.data_type != "f" for row in cells for c in row)  # no formula
        dne = header.index("dne")
        assert cells[1][0].value == TEETH[0]
        # Numbers to 16 significant digits, as spreadsheets keep them (the CSV has them all).
        assert [row[dne].value for row in cells[1:]] == pytest.approx(
            [float(r[dne]) for r in rows], rel=1e-15
        )
        assert {row[dne].data_type for row in cells[1:]} == {"n"}  # numbers as numbers

        # Groups: typed in the files' table, then from a sample sheet; a metric by group.
        group_cell = page.locator("#files tbody tr").nth(1).locator("td").nth(1)
        group_cell.dblclick()
        group_cell.locator("textarea").fill("typed group")
        group_cell.locator("textarea").press("Enter")
        page.wait_for_function(
            "document.querySelectorAll('#files tbody tr')[1].children[1].textContent"
            " == 'typed group'"
        )
        sheet = tmp_path / "specimens.tsv"
        sheet.write_text(
            "specimen_id\tpath\tgenus\tdiet\n"
            "molar\tteeth/molar_Tooth.ply\tAlouatta\tfolivore\n"
            "Cercocebus_atys_89373\telsewhere/Cercocebus_atys_89373.ply\tCercocebus\thard-object\n"
        )
        page.select_option("#sheet_column", "diet")
        page.set_input_files("#sheet", str(sheet))
        page.wait_for_function(
            "document.querySelector('#app-message').textContent.includes('2 of 4 files matched')"
        )
        groups = [
            row.locator("td").nth(1).text_content() for row in page.locator("#files tbody tr").all()
        ]
        assert groups == ["folivore", "typed group", "hard-object", ""]
        page.select_option("#plot_metric", "dne")
        page.select_option("#plot_kind", "box")
        page.click("#plot")
        page.wait_for_selector("#group_plot img", timeout=60_000)
        assert page.get_attribute("#group_plot img", "src").startswith("data:image/png")
        assert downloaded(page, "#download_plot_png")[:8] == b"\x89PNG\r\n\x1a\n"
        svg = downloaded(page, "#download_plot_svg")
        assert b"<svg" in svg[:400] and b"hard-object" in svg and b"typed group" in svg
        assert downloaded(page, "#download_plot_svg") == svg  # the same bytes again
        page.screenshot(path=str(ARTEFACTS / "app_groups.png"), full_page=True)
        record = json.loads(downloaded(page, "#download_record"))
        assert {m["file"]: m.get("group") for m in record["meshes"]}[
            "molar_Tooth.ply"
        ] == "folivore"

        # A run cancelled at once stops its workers, says so, and the next run works.
        page.click("#run")
        page.click("#cancel")
        page.wait_for_function(
            "document.querySelector('#progress').textContent.startsWith('Cancelled')",
            timeout=30_000,
        )
        assert "cancelled" in page.text_content("#failures")
        page.click("#run")
        page.wait_for_function(
            "document.querySelector('#progress').textContent.startsWith('Done')", timeout=180_000
        )
        assert downloaded(page, "#download_csv") == table

        # Look: the 3D view with the layers of `dnekit view`, switched; the map of a layer.
        page.select_option("#look_file", "molar_Tooth.ply")
        page.select_option("#map_layer", "opc")
        page.click("#look")
        frame = page.frame_locator("#view-frame")
        frame.locator("#dnekit-view canvas").first.wait_for(timeout=60_000)
        page.wait_for_selector("#map_image img", timeout=60_000)
        assert page.get_attribute("#map_image img", "src").startswith("data:image/png")
        title = frame.locator("#dnekit-view .gtitle")
        view = next(f for f in page.frames if "/views/" in f.url)
        legend = """() => { const gd = document.getElementById('dnekit-view');
            const shown = gd._fullData.filter(t => t.visible === true);
            return shown.map(t => (t.colorbar && t.colorbar.title && t.colorbar.title.text)
                || t.name || '').join(' | '); }"""
        before, legend_before = title.text_content(), view.evaluate(legend)
        frame.locator("#dnekit-view .updatemenu-header-group").click()
        frame.locator("#dnekit-view .updatemenu-dropdown-button", has_text="OPC patches").click()
        page.wait_for_timeout(700)
        assert title.text_content() != before and "OPC" in title.text_content()
        assert view.evaluate(legend) != legend_before
        page.screenshot(path=str(ARTEFACTS / "app_look.png"), full_page=True)
        assert downloaded(page, "#download_map_png")[:8] == b"\x89PNG\r\n\x1a\n"
        assert downloaded(page, "#download_map_svg").lstrip()[:5] in (b"<?xml", b"<svg ")
        assert downloaded(page, "#download_map_pdf")[:5] == b"%PDF-"

        page.click("#save_settings")
        page.wait_for_timeout(500)
        saved = json.loads(settings.read_text())
        assert saved["bandwidths"] == [0.06, 0.08] and saved["distance"] == "euclidean"
        assert len(saved["metrics"]) == 14
        assert seen["errors"] == [] and seen["requests"] == []
        assert "Traceback" not in page.content()
        context.close()
    finally:
        log = app.stop()
    assert "Traceback" not in log, log[-3000:]

    (tmp_path / "record.json").write_text(json.dumps(record))
    folder = tmp_path / "folder"
    folder.mkdir()
    shutil.copy(data_mesh("signdne_low.ply"), folder)  # 59 KB
    shutil.copy(data_mesh("Cercocebus_atys_89373.ply"), folder)  # 297 KB
    (folder / "notes.txt").write_text("collected 2019")
    again = App(settings, "--max-file-mb", "0.1")
    try:
        context, page, seen = open_page(browser, again)
        # The page starts with the saved settings.
        assert page.input_value("#bandwidths") == "0.06 0.08"
        assert page.input_value("#distance") == "euclidean"
        page.fill("#bandwidths", "0.1")
        page.click("#load_settings")
        page.wait_for_function("document.querySelector('#bandwidths').value == '0.06 0.08'")
        # A run record is settings too.
        page.fill("#bandwidths", "0.1")
        page.select_option("#distance", "geodesic")
        page.set_input_files("#record", str(tmp_path / "record.json"))
        page.wait_for_function("document.querySelector('#distance').value == 'euclidean'")
        assert page.input_value("#bandwidths") == "0.06 0.08"
        # A folder: its meshes checked, the one above the size limit and the other file
        # named with their reasons.
        page.set_input_files("#mesh_folder", str(folder))
        page.wait_for_function(
            "document.querySelectorAll('#files tbody tr').length == 3", timeout=60_000
        )
        files = page.text_content("#files")
        assert "larger than 0.1 MB" in files and "not a PLY, OBJ, STL or OFF file" in files
        assert "signdne_low.ply" in files and files.count("left out") == 2
        assert seen["errors"] == [] and seen["requests"] == []
        assert "Traceback" not in page.content()
        # A page closed during a run: its workers are stopped.
        page.click("#run")
        page.wait_for_function(
            "document.querySelector('#progress').textContent.startsWith('Measuring')"
        )
        # (Left alone, a finished run's idle workers would wait for work that never comes.)
        assert workers_of(again.process.pid) != []
        context.close()
        deadline = time.perf_counter() + 20
        while workers_of(again.process.pid) and time.perf_counter() < deadline:
            time.sleep(0.2)
        assert workers_of(again.process.pid) == []
    finally:
        log = again.stop()
    assert "Traceback" not in log, log[-3000:]


EVIL_PAGE = """<!DOCTYPE html><html><body><script>
const app = "127.0.0.1:PORT", tried = {};
async function attempt() {
  for (const [name, url] of [["page", `http://${app}/`], ["icon", `http://${app}/favicon.ico`]]) {
    try { const r = await fetch(url, {credentials: "include"}); tried[name] = r.status; }
    catch (e) { tried[name] = "refused"; }
    try { await fetch(url, {credentials: "include", mode: "no-cors"}); }
    catch (e) { tried[name + "_blind"] = "refused"; }
  }
  await new Promise(done => {
    const socket = new WebSocket(`ws://${app}/websocket/`);
    socket.onopen = () => { tried.socket = "open"; socket.send('{"method":"init","data":{}}'); };
    socket.onmessage = m => { tried.message = m.data; };
    socket.onclose = () => { tried.socket = tried.socket || "closed"; done(); };
    setTimeout(done, 5000);
  });
  document.title = "done " + JSON.stringify(tried);
}
attempt();
</script></body></html>"""


def test_another_origin_cannot_open_a_session_beside_the_users_tab(browser, tmp_path):  # noqa: F811
    """The user's own tab is open (its cookie set) in the same browser; a page served from
    another origin then tries the app's page, icon and WebSocket: every one is refused, and
    no second session (so no folder) is made."""
    import http.server
    import threading

    app = App(tmp_path / "settings.json")
    context, page, seen = open_page(browser, app)
    (tmp_path / "evil").mkdir()
    (tmp_path / "evil" / "index.html").write_text(EVIL_PAGE.replace("PORT", str(app.port)))
    handler = lambda *a: http.server.SimpleHTTPRequestHandler(*a, directory=str(tmp_path / "evil"))  # noqa: E731
    evil = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=evil.serve_forever, daemon=True).start()
    try:
        sessions = app.root() / "sessions"
        assert len(list(sessions.iterdir())) == 1  # the user's own tab
        other = context.new_page()
        other.goto(f"http://127.0.0.1:{evil.server_address[1]}/index.html")
        other.wait_for_function("document.title.startsWith('done')", timeout=20_000)
        tried = json.loads(other.title()[5:])
        assert tried["page"] == "refused" and tried["icon"] == "refused", tried  # no CORS
        assert tried["socket"] == "closed" and "message" not in tried, tried
        assert len(list(sessions.iterdir())) == 1
        # The user's tab still works, with no console error (the icon included).
        page.click("#all_metrics")
        page.wait_for_timeout(300)
        assert seen["errors"] == [] and seen["requests"] == []
        context.close()
    finally:
        evil.shutdown()
        log = app.stop()
    assert "Traceback" not in log, log[-3000:]


# The real teeth of tests/data/phylo/real_traits.tsv: their genera, and leaves or not.
COMPARED = {
    "Cercocebus_atys_89373.ply": ("Cercocebus", "frugivore"),
    "Cercopithecus_mitis_452554.ply": ("Cercopithecus", "frugivore"),
    "Colobus_guereza_1938-9-9-4.ply": ("Colobus", "folivore"),
    "Theropithecus_gelada_1963-58.ply": ("Theropithecus", "folivore"),
    "molar_Tooth.ply": ("Chlorocebus", "frugivore"),
    "callicebus_ariadne.ply": ("Callicebus", "frugivore"),
}
TREE = Path(__file__).resolve().parents[1] / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"


def test_the_groups_are_compared_with_a_tree_as_the_command_compares_them(browser, tmp_path):  # noqa: F811
    """Six real teeth measured, their genera and diets from a sample sheet, the 10kTrees
    tree added: the comparison shown and downloaded is `dnekit compare`'s on the downloaded
    table and the sheet, byte for byte, and its run record names the tree and the taxa."""
    meshes = tmp_path / "meshes"
    meshes.mkdir()
    for name in COMPARED:
        shutil.copy(data_mesh(name), meshes / name)
    sheet = tmp_path / "specimens.tsv"
    sheet.write_text(
        "specimen_id\tpath\tgenus\tdiet\n"
        + "".join(f"s{k}\tteeth/{n}\t{g}\t{d}\n" for k, (n, (g, d)) in enumerate(COMPARED.items()))
    )
    app = App(tmp_path / "settings.json")
    try:
        context, page, seen = open_page(browser, app)
        page.set_input_files("#meshes", [str(meshes / n) for n in COMPARED])
        page.wait_for_function(
            "document.querySelectorAll('#files tbody tr').length == 6", timeout=60_000
        )
        page.select_option("#orient", "cervix")
        page.click("#run")
        page.wait_for_function(
            "document.querySelector('#progress').textContent.startsWith('Done')", timeout=180_000
        )
        page.click("#compare")  # nothing to compare with yet: said
        page.wait_for_function(
            "document.querySelector('#app-message').textContent.includes('add a tree first')"
        )
        page.select_option("#sheet_column", "diet")
        page.set_input_files("#sheet", str(sheet))
        page.wait_for_function(
            "document.querySelector('#app-message').textContent.includes('6 of 6 files matched')"
        )
        page.set_input_files("#tree", str(TREE))
        page.wait_for_function(
            "document.querySelector('#app-message').textContent.includes('Tree 10kTrees')"
        )
        page.fill("#permutations", "200")
        page.click("#compare")
        page.wait_for_function(
            "!['Comparing', 'Add a tree'].some(t => "
            "document.querySelector('#compare_progress').textContent.startsWith(t))",
            timeout=60_000,
        )
        assert page.text_content("#compare_progress") == "Compared over 6 taxa of the tree."
        page.wait_for_function(
            "document.querySelectorAll('#phylo_results tbody tr').length > 0", timeout=20_000
        )
        shown = page.locator("#phylo_results tbody tr")
        table = downloaded(page, "#download_csv")
        compared = downloaded(page, "#download_phylo_csv")
        record = json.loads(downloaded(page, "#download_phylo_record"))
        assert shown.count() == len(compared.decode().splitlines()) - 1 > 3
        page.screenshot(path=str(ARTEFACTS / "app_phylogeny.png"), full_page=True)
        assert seen["errors"] == [] and seen["requests"] == []
        context.close()
    finally:
        log = app.stop()
    assert "Traceback" not in log, log[-3000:]
    (tmp_path / "metrics.csv").write_bytes(table)
    done = subprocess.run(
        [sys.executable, "-m", "dnekit.cli", "compare", "metrics.csv", "--sheet", str(sheet),
         "--tree", str(TREE), "--taxon", "genus", "--group", "diet", "--permutations", "200",
         "--output", "command.csv"],
        cwd=tmp_path, capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "command.csv").read_bytes() == compared
    phylogeny = record["phylogeny"]
    assert phylogeny["tree"] == TREE.name and phylogeny["tree_sha256"] == sha256_of(TREE)
    assert phylogeny["taxon_of_file"] == {n: g for n, (g, _) in COMPARED.items()}
    assert sorted(phylogeny["taxa"]) == sorted(g for g, _ in COMPARED.values())
    assert phylogeny["permutations"] == 200 and phylogeny["missing"] == []
