"""dnekit's layers, read from its own imports: which layer each module is in, every import
between dnekit's modules (those inside functions too), and the picture of the layers that
the documentation shows (docs/architecture.md, drawn by docs/hooks.py at each build).

The order, bottom to top (an import goes down, never up; the two folders of layer 3 never
import each other); tests/test_layers.py holds the code to it.

    python tools/layers.py            # each layer's modules, and any import that breaks the order
"""

from __future__ import annotations

import ast
import html
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src"

# (layer, group, what the group holds): a module's group is its folder (or its name, for
# the modules of the top folder), looked up here in this order.
LAYERS = (
    (0, "kernels", "compiled kernels (numba); import nothing of dnekit"),
    (0, "base", "errors, presets, writing, provenance"),
    (1, "numerics", "correctly rounded libm, fixed-order eigen, sparse solves, R's statistics"),
    (
        2,
        "mesh",
        "the Mesh, file formats, geometry, topology, Rvcg's reading, cleaning, orientation",
    ),
    (3, "metrics", "one module per metric family, and the registry"),
    (3, "prep", "decimation, smoothing, noise, re-meshing, repair, protocols"),
    (4, "inspection", "check, per-face layers, energies, 3D views and maps"),
    (5, "study", "experiments, tables, agreement, claims, diet, plots, summary, sample sheet"),
    (6, "commands", "the command line's grammar and actions, the batch layer"),
    (7, "app", "the local web application"),
    (8, "face", "import dnekit (api, families), the dnekit command (cli)"),
)
BASE = {"errors", "presets", "writing", "provenance"}
FACE = {"__init__", "__main__", "api", "families", "cli", "_moved"}


def modules(root: Path = ROOT) -> dict[str, Path]:
    """{dotted name: file} of every module of the package."""
    found = {}
    for path in sorted((root / "dnekit").rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def group_of(module: str) -> str:
    """The layer group of a module: its folder under dnekit, or base / face for the top's."""
    parts = module.split(".")
    if len(parts) == 1:
        return "face"
    if parts[1] in BASE:
        return "base"
    if parts[1] in FACE:
        return "face"
    if len(parts) == 2 and (ROOT / "dnekit" / f"{parts[1]}.py").is_file():
        raise LookupError(f"{module}: a top-level module in no layer (tools/layers.py)")
    return parts[1]


def layer_of(module: str) -> int:
    group = group_of(module)
    return next(layer for layer, name, _ in LAYERS if name == group)


def _imported(name: str, path: Path, node, known) -> list[str]:
    """The dnekit modules an import statement of module `name` (file `path`) loads."""
    if isinstance(node, ast.Import):
        targets = [alias.name for alias in node.names]
    else:
        if node.level:
            package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
            package = package[: len(package) - node.level + 1]
            base = ".".join(package + ([node.module] if node.module else []))
        else:
            base = node.module or ""
        targets = [f"{base}.{alias.name}" for alias in node.names]
        targets = [t if t in known else base for t in targets]
    found = []
    for target in targets:
        while target not in known and "." in target:
            target = target.rsplit(".", 1)[0]
        if target in known and target.startswith("dnekit") and target != name:
            found.append(target)
    return found


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """{module: the dnekit modules it imports}, at the top or inside functions."""
    known = modules(root)
    graph = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        graph[name] = {
            target
            for node in ast.walk(tree)
            if isinstance(node, ast.Import | ast.ImportFrom)
            for target in _imported(name, path, node, known)
        }
    return graph


def wrong_imports(graph: dict[str, set[str]]) -> list[str]:
    """Every import that runs up, sideways into a sibling, or out of the kernels."""
    wrong = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            mine, theirs = group_of(module), group_of(target)
            if mine == "kernels" and theirs != "kernels":
                wrong.append(f"{module} -> {target}: a kernel imports dnekit")
            elif mine != theirs and layer_of(target) >= layer_of(module):
                wrong.append(
                    f"{module} (layer {layer_of(module)}, {mine}) -> {target} "
                    f"(layer {layer_of(target)}, {theirs})"
                )
    return wrong


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: strongly connected groups of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            group = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                group.append(top)
                if top == node:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def picture(graph: dict[str, set[str]]) -> str:
    """The layers as an SVG: one band a layer, top to bottom, each group with its modules and
    how many imports it makes into each lower layer."""
    rows = sorted({layer for layer, _, _ in LAYERS}, reverse=True)
    width, band, pad = 980, 74, 8
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" '
        f'height="{len(rows) * band + pad}" font-family="sans-serif" font-size="11">'
    ]
    for row, layer in enumerate(rows):
        groups = [(name, text) for lay, name, text in LAYERS if lay == layer]
        y = pad + row * band
        cell = (width - 60) / len(groups)
        parts.append(f'<text x="4" y="{y + 20}" font-weight="bold">{layer}</text>')
        for k, (name, text) in enumerate(groups):
            x = 30 + k * cell
            members = sorted(m for m in graph if group_of(m) == name)
            shown = ", ".join(m.split(".")[-1] if m != "dnekit" else "dnekit" for m in members)
            below = {}
            for member in members:
                for target in graph[member]:
                    if group_of(target) != name:
                        below[layer_of(target)] = below.get(layer_of(target), 0) + 1
            arrows = ", ".join(f"{n} into {lay}" for lay, n in sorted(below.items(), reverse=True))
            parts += [
                f'<rect x="{x}" y="{y}" width="{cell - 6}" height="{band - 8}" rx="5" '
                'fill="#eef3f8" stroke="#4a6a8a"/>',
                f'<text x="{x + 6}" y="{y + 15}" font-weight="bold">{html.escape(name)}: '
                f"{html.escape(text)}</text>",
                *(
                    f'<text x="{x + 6}" y="{y + 30 + 12 * i}">{html.escape(line)}</text>'
                    for i, line in enumerate(_wrapped(shown, int((cell - 12) / 6))[:2])
                ),
                f'<text x="{x + 6}" y="{y + band - 14}" fill="#555">imports: '
                f"{html.escape(arrows or 'none')}</text>",
            ]
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def _wrapped(text: str, width: int) -> list[str]:
    lines, line = [], ""
    for word in text.split(" "):
        if line and len(line) + len(word) + 1 > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return [*lines, line] if line else lines


if __name__ == "__main__":
    graph = import_graph()
    for layer, name, _ in LAYERS:
        members = sorted(m for m in graph if group_of(m) == name)
        print(f"{layer} {name} ({len(members)}): {', '.join(members)}")
    for line in wrong_imports(graph) + [" <-> ".join(c) for c in circles(graph)]:
        print("WRONG", line)
