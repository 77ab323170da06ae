"""MkDocs hooks: the Commands page ends with every command's help, generated from dnekit's
own parser, so that the page cannot drift from the program; the Methods page shows each
metric's map on a real tooth, drawn by `dnekit.inspection.maps` while the site is built (never
committed as images); the app's page shows the screenshots its browser test took; the
Architecture page shows the layers as the code's imports draw them (tools/layers.py)."""

import argparse
import os
import tempfile
from pathlib import Path

HELP_MARKER = "<!-- dnekit-help -->"
MAPS_MARKER = "<!-- dnekit-maps -->"
SCREENSHOTS_MARKER = "<!-- dnekit-app-screenshots -->"
LAYERS_MARKER = "<!-- dnekit-layers -->"
RUN_MARKER = "<!-- dnekit-run -->"  # the page's Python blocks are run, and what they print shown
ROOT = Path(__file__).resolve().parents[1]
MAP_TOOTH = ROOT / "tests" / "data" / "meshes" / "molar_Tooth.ply"
SCREENSHOTS = ROOT / "test-artefacts" / "browser"
# What each map shows, as the Methods page says it.
MAP_CAPTIONS = {
    "ariadne": "ariaDNE's local energy per vertex (ε = 0.08)",
    "dne": "DNE's energy × area per face (molaR's)",
    "convex": "ariaDNE's convex and concave vertices",
    "dne_discarded": "the faces DNE leaves out (boundary faces, the 0.1 % outliers)",
    "opc": "the OPC patches, coloured by direction (molaR's bins)",
    "slope": "each face's slope (molaR's)",
    "arc": "each face's area-relative curvature (ARC)",
}
_drawn = {}


def _helps() -> str:
    from dnekit.cli import _parser as build_parser

    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal's width
    parser = build_parser()
    blocks = [("dnekit", parser.format_help())]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            blocks += [
                (f"dnekit {name}", sub.format_help()) for name, sub in action.choices.items()
            ]
    return "\n".join(f"### `{name}`\n\n```text\n{text.rstrip()}\n```\n" for name, text in blocks)


def _draw_maps(folder: Path) -> dict[str, Path]:
    """Every map layer of the shared molar, turned by its cervix: one computation of the
    layers, one picture each."""
    from dnekit.inspection.layers import mesh_layers
    from dnekit.inspection.maps import render_map
    from dnekit.mesh.formats import load_mesh
    from dnekit.mesh.orient import cervix_orientation
    from dnekit.presets import SINGLE_LAYERS

    mesh = load_mesh(MAP_TOOTH)
    layers = mesh_layers(cervix_orientation(mesh).apply(mesh), 0.08, "euclidean", 2)
    drawn = {}
    for layer in SINGLE_LAYERS:  # of one surface (the thickness map needs a second)
        drawn[layer] = render_map(layers, layer, folder / f"{layer}.png", dpi=90, units="mm")
    return drawn


def on_files(files, config):
    from mkdocs.structure.files import File

    folder = Path(tempfile.mkdtemp(prefix="dnekit-docs-"))
    for layer, path in _draw_maps(folder).items():
        files.append(File.generated(config, f"maps/{layer}.png", abs_src_path=str(path)))
        _drawn[layer] = f"maps/{layer}.png"
    layers_picture = folder / "layers.svg"
    layers_picture.write_text(_layers().picture(_layers().import_graph()))
    files.append(File.generated(config, "layers.svg", abs_src_path=str(layers_picture)))
    for shot in sorted(SCREENSHOTS.glob("app_*.png")):
        files.append(File.generated(config, f"screenshots/{shot.name}", abs_src_path=str(shot)))
    return files


def _maps() -> str:
    rows = [
        f"| `{layer}` | {MAP_CAPTIONS.get(layer, layer)} | ![{layer}]({path}) |"
        for layer, path in _drawn.items()
    ]
    return "\n".join(["| layer | what it shows | molaR's example molar |", "|---|---|---|", *rows])


def _layers():
    """tools/layers.py: the layers and the import graph, read from the source."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("dnekit_layers", ROOT / "tools" / "layers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _layer_table() -> str:
    """Each layer's modules, from the code, with the imports that leave each group."""
    layers = _layers()
    graph = layers.import_graph()
    order = {name: layer for layer, name, _ in layers.LAYERS}
    rows = ["| layer | folder | modules | imports into the layers below |", "|---|---|---|---|"]
    for layer, group, _ in reversed(layers.LAYERS):
        members = sorted(m for m in graph if layers.group_of(m) == group)
        below = sorted(
            {layers.group_of(t) for m in members for t in graph[m]} - {group},
            key=lambda g: -order[g],
        )
        names = ", ".join(f"`{m.removeprefix('dnekit.')}`" for m in members)
        rows.append(f"| {layer} | {group} | {names} | {', '.join(below) or 'none'} |")
    wrong = layers.wrong_imports(graph) + [" <-> ".join(c) for c in layers.circles(graph)]
    rows += [
        "",
        f"Imports against the order: {len(wrong)}" + (": " + "; ".join(wrong) if wrong else "."),
    ]
    return "\n".join(rows)


def _screenshots() -> str:
    shots = sorted(SCREENSHOTS.glob("app_*.png"))
    if not shots:
        return (
            "*The screenshots are taken by the app's browser test "
            "(`./run pytest tests/browser/test_app.py`); this site was built before it ran.*"
        )
    return "\n\n".join(f"![{shot.stem}](screenshots/{shot.name})" for shot in shots)


def _run_blocks(markdown: str) -> str:
    """Each ```python block of the page run in turn (one namespace, in the repository's
    folder), followed by what it printed: the example cannot drift from the code, and an
    error stops the build."""
    import contextlib
    import io
    import re

    namespace: dict = {}
    found = []

    def run(match) -> str:
        code = match.group(1)
        printed = io.StringIO()
        here = os.getcwd()
        os.chdir(ROOT)
        try:
            with contextlib.redirect_stdout(printed):
                exec(compile(code, f"python.md block {len(found) + 1}", "exec"), namespace)
        finally:
            os.chdir(here)
        found.append(code)
        shown = printed.getvalue().rstrip()
        return match.group(0) + (f"\n\n```text\n{shown}\n```" if shown else "")

    return re.sub(r"```python\n(.*?)```", run, markdown.replace(RUN_MARKER, ""), flags=re.S)


def on_page_markdown(markdown, page, config, files):
    if RUN_MARKER in markdown:
        markdown = _run_blocks(markdown)
    for marker, text in (
        (HELP_MARKER, _helps),
        (MAPS_MARKER, _maps),
        (SCREENSHOTS_MARKER, _screenshots),
        (LAYERS_MARKER, _layer_table),
    ):
        if marker in markdown:
            markdown = markdown.replace(marker, text())
    return markdown
