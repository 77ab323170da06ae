"""The package's layers (docs/architecture.md, tools/layers.py): every import goes down, no
sibling imports its sibling, no circle, the kernels import nothing of dnekit, no module over
600 lines and no function over 80; `import dnekit` and `dnekit --help` stay light; the old
import paths of 0.1.0 still work, with a warning."""

import ast
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import layers  # noqa: E402

GRAPH = layers.import_graph()
# What `import dnekit` and `dnekit --help` never load (the command line may load SciPy,
# which the metrics' registry imports).
HEAVY = ("pymeshlab", "plotly", "shiny", "numba", "matplotlib", "dendropy")


def test_every_import_goes_down_a_layer_or_stays_in_its_folder():
    assert layers.wrong_imports(GRAPH) == []


def test_no_module_imports_itself_round_a_circle():
    assert layers.circles(GRAPH) == []


def test_the_check_sees_an_import_that_runs_up_and_a_circle():
    """The checks themselves: an upward import (mesh -> metrics), a sibling's (prep ->
    metrics), a kernel that imports dnekit and a circle are all named."""
    graph = {
        "dnekit.mesh.core": {"dnekit.metrics.dne"},
        "dnekit.metrics.dne": {"dnekit.mesh.core"},
        "dnekit.prep.noise": {"dnekit.metrics.dne"},
        "dnekit.kernels.vector": {"dnekit.errors"},
        "dnekit.errors": set(),
    }
    wrong = layers.wrong_imports(graph)
    assert any(
        w.startswith("dnekit.mesh.core (layer 2, mesh) -> dnekit.metrics.dne") for w in wrong
    )
    assert any(
        w.startswith("dnekit.prep.noise (layer 3, prep) -> dnekit.metrics.dne") for w in wrong
    )
    assert "dnekit.kernels.vector -> dnekit.errors: a kernel imports dnekit" in wrong
    assert layers.circles(graph) == [["dnekit.mesh.core", "dnekit.metrics.dne"]]


def test_every_module_is_in_a_layer():
    groups = {name for _, name, _ in layers.LAYERS}
    assert {m: layers.group_of(m) for m in GRAPH if layers.group_of(m) not in groups} == {}


def _function_lengths(path: Path) -> dict[str, int]:
    return {
        node.name: node.end_lineno - node.lineno + 1
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
    }


# Functions over 80 lines that stay whole, each with its reason.
LONG_FUNCTIONS = {}


@pytest.mark.parametrize("path", sorted(layers.modules().values()), ids=lambda p: p.name)
def test_no_module_over_600_lines_and_no_function_over_80(path):
    name = str(path.relative_to(ROOT / "src"))
    assert len(path.read_text().splitlines()) <= 600, name
    too_long = {
        function: n
        for function, n in _function_lengths(path).items()
        if n > 80 and f"{name}:{function}" not in LONG_FUNCTIONS
    }
    assert too_long == {}, name


def _loaded(code: str, heavy=HEAVY) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", code + f"; print([m for m in {heavy!r} if m in sys.modules])"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert done.returncode == 0, done.stderr
    return eval(done.stdout.strip().splitlines()[-1])


def test_import_dnekit_loads_no_heavy_library():
    assert _loaded("import sys, dnekit", (*HEAVY, "pandas", "scipy")) == []


def test_dnekit_help_loads_no_heavy_library():
    code = (
        "import sys, contextlib, io; from dnekit.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try: main(['--help'])\n"
        "    except SystemExit: pass\n"
        "for command in ('metrics', 'prep', 'app'):\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        try: main([command, '--help'])\n"
        "        except SystemExit: pass\n"
        "import sys"
    )
    assert _loaded(code) == []


def test_an_old_import_path_gives_the_same_module_with_a_warning():
    """A plugin's `from dnekit.dne import dne` (0.1.0) keeps working: the module is the one
    at its new path (so a patch of one is a patch of the other), said once with the new
    path, and `dnekit.dne`, the Python face's function, stays the function."""
    code = (
        "import sys, warnings; warnings.simplefilter('error', DeprecationWarning)\n"
        "import dnekit\n"
        "try:\n"
        "    from dnekit.dne import dne\n"
        "except DeprecationWarning as said: print(said)\n"
        "warnings.simplefilter('ignore')\n"
        "from dnekit.dne import dne, DNEResult\n"
        "import dnekit.metrics.dne as new\n"
        "print(sys.modules['dnekit.dne'] is new, dne is new.dne, callable(dnekit.dne),"
        " dnekit.dne is not new, new.__spec__.name)\n"
        "from dnekit.formats.ply import read\n"
        "import dnekit.mesh.formats.ply as ply; print(read is ply.read)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("dnekit.dne has moved to dnekit.metrics.dne; import it from there")
    assert lines[1:] == ["True True True True dnekit.metrics.dne", "True"]


def test_the_plugin_paths_say_nothing():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from dnekit.experiments import Experiment, register  # noqa: F401

        from dnekit.mesh import Mesh  # noqa: F401
        from dnekit.metrics import Metric  # noqa: F401
        from dnekit.metrics import register as register_metric  # noqa: F401
    import dnekit.study.experiments as experiments

    assert sys.modules["dnekit.experiments"] is experiments
