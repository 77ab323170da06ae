"""The code is linted and formatted, the workflow linted, and the documentation builds with
every warning an error (what a reviewer would otherwise check by hand)."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
PYTHON_SOURCES = ["src", "tests", "benchmarks", "workflow/scripts", "docs/hooks.py"]
# The one lint accepted: dnekit's environment is requirements.lock, built by ./run for every
# rule, so no rule names a conda environment or a container of its own.
ACCEPTED_LINT = "Specify a conda environment or container for each rule."


def run(*command, cwd=ROOT):
    return subprocess.run([str(part) for part in command], cwd=cwd, capture_output=True, text=True)


def test_ruff_finds_nothing():
    done = run(BIN / "ruff", "check", *PYTHON_SOURCES)
    assert done.returncode == 0, done.stdout[-3000:]


def test_the_python_is_formatted():
    done = run(BIN / "ruff", "format", "--check", *PYTHON_SOURCES)
    assert done.returncode == 0, done.stdout[-3000:]


def test_the_rules_are_formatted():
    done = run(BIN / "snakefmt", "--check", "Snakefile", "workflow/rules")
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]


def test_snakemake_lint_finds_only_the_accepted_lint(tmp_path):
    for part in ("Snakefile", "workflow", "config"):
        source = ROOT / part
        copy = shutil.copytree if source.is_dir() else shutil.copy
        copy(source, tmp_path / part)
    done = run(sys.executable, "-m", "snakemake", "--lint", cwd=tmp_path)
    text = done.stdout + done.stderr
    lints = re.findall(r"^\s+\* (.+?):$", text, re.M)
    assert lints, text[-3000:]  # the lint ran and reported the accepted one
    assert set(lints) == {ACCEPTED_LINT}, text[-3000:]


def test_the_documentation_builds_without_a_warning(tmp_path):
    done = run(BIN / "mkdocs", "build", "--strict", "--site-dir", tmp_path / "site")
    assert done.returncode == 0, done.stderr[-3000:]
    commands = (tmp_path / "site" / "commands" / "index.html").read_text()
    # The page of commands holds every command's help, generated from the parser.
    from dnekit.cli import _parser

    subcommands = next(a for a in _parser()._actions if hasattr(a, "choices") and a.choices)
    for name in subcommands.choices:
        assert f"usage: dnekit {name}" in commands, name
    api = (tmp_path / "site" / "api" / "index.html").read_text()
    assert "dnekit.experiments.register" in api and "dnekit.metrics.register" in api
    assert "dnekit.families.dne" in api and "dnekit.study.experiments.registry.register" in api
