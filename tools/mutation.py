"""Mutation testing of chosen modules with mutmut: how many small, plausible bugs put into a
module its tests catch (docs/testing.md, "Tests that catch mistakes"). A tool run by hand or
nightly, not in the suite: minutes a module.

    ./run python tools/mutation.py                      # every module of MODULES
    ./run python tools/mutation.py study/agreement.py   # some of them (paths under src/dnekit)

mutmut (the `mutation` dependency group of pyproject.toml) is installed into a side
environment of its own, `.mutation-venv`, layered over .venv (a .pth file), so that the
project's environment stays what requirements.lock says. Each module is mutated in a clean
copy of HEAD beside the repository (so that ../shared resolves as it does here), against the
fast tests that cover it (`-m "not slow"`; mutmut runs, for each mutant, the tests that ran
its function). Printed, and written to mutation/<module>.txt with every surviving mutant's
diff: the counts (killed, survived, not covered by these tests) and the score, killed /
(killed + survived).

A survivor that cannot change a result (a conversion to the dtype an array already has, a
tolerance that only decides how much work is done, ...) is listed, with why, in the
module's ledger, tools/mutants/<module>.tsv: one line a mutant (its function, the line it
removes, the line it adds, the reason or the key of a reason given at the file's top as
`# KEY: text`). The report names every survivor not in the ledger (the work left) and
every ledger line that no survivor matches any more (stale: the code or the tests moved).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SIDE = ROOT / ".mutation-venv"
# The modules issue 47 names.
MODULES = (
    "study/tables.py",
    "study/frames.py",
    "study/agreement.py",
    "inspection/check.py",
    "mesh/topology.py",
    "prep/repair.py",
    "commands/batch.py",
    "app/runs.py",
    "prep/hausdorff.py",
)


# A module whose names the tests import from another that re-exports them.
REEXPORTED_BY = {"study/frames.py": "study/tables.py"}
# A module whose other test files start the app in fresh processes (minutes a mutant under
# mutmut): its own unit tests only.
OWN_TESTS = {"app/runs.py": ["tests/test_app_runs.py"]}
# A module that tests reach through the command line run in-process (`dnekit.cli.main`),
# not by its name: those test files too.
THROUGH_COMMANDS = {
    "commands/batch.py": [
        "tests/test_cli.py",
        "tests/test_bad_input.py",
        "tests/test_registry.py",
        "tests/test_orient.py",
        "tests/test_networks.py",
    ]
}


def tests_of(module: str) -> list[str]:
    """The test files that name the module (its dotted path, or its name imported from its
    folder): mutmut then runs, for each mutant, those of their tests that ran its function."""
    import re

    if module in OWN_TESTS:
        return OWN_TESTS[module]
    patterns = []
    for named in dict.fromkeys([module, REEXPORTED_BY.get(module, module)]):
        dotted = "dnekit." + named.removesuffix(".py").replace("/", ".")
        folder, name = dotted.rsplit(".", 1)
        patterns.append(re.compile(rf"{re.escape(dotted)}\b"))
        patterns.append(re.compile(rf"from {re.escape(folder)} import [^\n]*\b{name}\b"))
    naming = {
        str(path.relative_to(ROOT))
        for path in (ROOT / "tests").glob("test_*.py")
        if any(pattern.search(path.read_text()) for pattern in patterns)
    }
    return sorted(naming | set(THROUGH_COMMANDS.get(module, ())))


def side_environment() -> Path:
    """.mutation-venv with the `mutation` group installed, built once."""
    python = SIDE / "bin" / "python"
    wanted = tomllib.loads((ROOT / "pyproject.toml").read_text())["dependency-groups"]["mutation"]
    stamp = SIDE / "installed-2"
    if python.is_file() and stamp.is_file() and stamp.read_text() == repr(wanted):
        return python
    subprocess.run([sys.base_prefix + "/bin/python3", "-m", "venv", str(SIDE)], check=True)
    site = subprocess.run(
        [sys.executable, "-c", "import site; print(site.getsitepackages()[0])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    own_site = next((SIDE / "lib").glob("python3.*")) / "site-packages"
    # addsitedir, not a bare path: .venv's own .pth files (dnekit's editable install) count.
    (own_site / "dnekit-environment.pth").write_text(f"import site; site.addsitedir({site!r})\n")
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", *wanted], check=True)
    stamp.write_text(repr(wanted))
    return python


LEDGERS = ROOT / "tools" / "mutants"


def survivor_key(shown: str) -> tuple[str, str, str]:
    """(function, removed line, added line) of a mutant as `mutmut show` prints it: what
    the ledger names it by (mutmut's numbers move whenever a function changes)."""
    name = shown.split(":", 1)[0].removeprefix("# ").strip()
    function = name.split("__mutmut_")[0].rsplit(".", 1)[-1]
    # mutmut names a function x_NAME and a method xǁCLASSǁNAME.
    if function.startswith("xǁ"):
        function = function[2:].replace("ǁ", ".")
    else:
        function = function.removeprefix("x_")
    lines = shown.splitlines()
    removed = [ln[1:].strip() for ln in lines if ln.startswith("-") and not ln.startswith("---")]
    added = [ln[1:].strip() for ln in lines if ln.startswith("+") and not ln.startswith("+++")]
    return function, " / ".join(removed), " / ".join(added)


def ledger_of(module: str) -> dict[tuple[str, str, str], str]:
    """The module's ledger: each listed survivor's key and the reason it cannot change a
    result (a `# KEY: text` line at the top gives a reason that many lines name)."""
    path = LEDGERS / (module.replace("/", "_").removesuffix(".py") + ".tsv")
    if not path.is_file():
        return {}
    reasons, ledger = {}, {}
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if line.startswith("# ") and ": " in line and " " not in line[2:].split(":")[0]:
            key, text = line[2:].split(": ", 1)
            reasons[key] = text
        elif line.strip() and not line.startswith("#"):
            fields = line.split("\t")
            if len(fields) != 4 or not fields[3].strip():
                raise SystemExit(f"{path}:{number}: want function, removed, added, reason")
            ledger[tuple(fields[:3])] = reasons.get(fields[3], fields[3])
    return ledger


def copy_of_head(folder: Path) -> None:
    archive = subprocess.run(["git", "archive", "HEAD"], cwd=ROOT, check=True, capture_output=True)
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive.stdout, check=True)


def configure(folder: Path, module: str, tests: list[str]) -> None:
    """The [tool.mutmut] table of the copy: the module, its tests, pytest without xdist, and
    what the tests read besides the code (mutmut runs them in mutants/, a copy of these)."""

    def listed(items):
        return "[" + ", ".join(f'"{item}"' for item in items) + "]"

    table = (
        "\n[tool.mutmut]\n"
        f"source_paths = {listed([f'src/dnekit/{module}'])}\n"
        'also_copy = ["src", "tests", "config", "workflow", "Snakefile", "docs", "mkdocs.yml"]\n'
        "pytest_add_cli_args = "
        + listed(
            ["-o", "addopts=", "-p", "no:shiny-test", "-p", "no:cacheprovider", "-m", "not slow"]
        )
        + "\n"
        f"pytest_add_cli_args_test_selection = {listed(tests)}\n"
    )
    with open(folder / "pyproject.toml", "a") as stream:
        stream.write(table)


def mutate(python: Path, module: str, tests: list[str]) -> dict[str, int]:
    mutmut = [str(python), "-m", "mutmut"]
    with tempfile.TemporaryDirectory(prefix="dnekit-mutation-", dir=ROOT.parent) as scratch:
        folder = Path(scratch)
        copy_of_head(folder)
        configure(folder, module, tests)
        env = {**os.environ, "PYTHONPATH": ""}
        run = subprocess.run(
            [*mutmut, "run", "--max-children", str(len(os.sched_getaffinity(0)))],
            cwd=folder,
            env=env,
            capture_output=True,
            text=True,
        )
        listed = subprocess.run(
            [*mutmut, "results", "--all", "true"],
            cwd=folder,
            env=env,
            capture_output=True,
            text=True,
        ).stdout
        states = [line.rsplit(": ", 1)[1] for line in listed.splitlines() if ": " in line]
        counts = {state: states.count(state) for state in ("killed", "survived", "no tests")}
        # A mutant that makes its tests run past mutmut's limit (a loop that no longer
        # ends) is caught too.
        counts["killed"] += states.count("timeout")
        survivors = [
            line.split(":")[0].strip() for line in listed.splitlines() if line.endswith("survived")
        ]
        # The functions whose mutants no selected test ran, by name.
        uncovered = sorted(
            {
                line.split(":")[0].strip().split("__mutmut_")[0].rsplit(".", 1)[-1]
                for line in listed.splitlines()
                if line.endswith("no tests")
            }
        )
        shown = [
            subprocess.run(
                [*mutmut, "show", name], cwd=folder, env=env, capture_output=True, text=True
            ).stdout
            for name in survivors
        ]
        ledger = ledger_of(module)
        keys = [survivor_key(text) for text in shown]
        open_ = [text for text, key in zip(shown, keys, strict=True) if key not in ledger]
        stale = sorted(set(ledger) - set(keys))
        counts["explained"] = len(shown) - len(open_)
        report = ROOT / "mutation" / (module.replace("/", "_") + ".txt")
        report.parent.mkdir(exist_ok=True)
        report.write_text(
            f"# {module} against {' '.join(tests)} (-m 'not slow')\n# {counts}\n"
            + (f"# not covered (functions): {', '.join(uncovered)}\n" if uncovered else "")
            + "".join(f"# stale ledger line: {' | '.join(key)}\n" for key in stale)
            + "\n# survivors not in the ledger (function, removed, added, then the diff):\n"
            + "".join("\n# " + "\t".join(survivor_key(text)) + "\n" + text for text in open_)
        )
        if not sum(counts.values()):  # mutmut stopped before any mutant: say why
            report.write_text(
                f"# {module}: no mutant run\n\n{run.stdout[-6000:]}{run.stderr[-6000:]}"
            )
            counts["failed"] = f"mutmut ran no mutant (its output: {report.relative_to(ROOT)})"
    return counts


def main() -> None:
    chosen = sys.argv[1:] or list(MODULES)
    python = side_environment()
    print(
        "| module | mutants | killed | survived | of them listed as harmless "
        "| not covered by its tests | score |"
    )
    print("|---|---|---|---|---|---|---|")
    for module in chosen:
        counts = mutate(python, module, tests_of(module))
        if "failed" in counts:
            print(f"| `{module}` | {counts['failed']} | | | | | |", flush=True)
            continue
        tested = counts["killed"] + counts["survived"]
        score = counts["killed"] / tested if tested else float("nan")
        print(
            f"| `{module}` | {counts['killed'] + counts['survived'] + counts['no tests']} "
            f"| {counts['killed']} | {counts['survived']} | {counts['explained']} "
            f"| {counts['no tests']} | {score:.0%} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
