"""Shared fixtures: the real test meshes and published values of tests/data (SOURCES.md there).

They are part of the repository, so a missing one is an error, never a skipped test."""

import csv
import shutil
from pathlib import Path

import pytest

TEST_DATA = Path(__file__).resolve().parent / "data"
MESH_DIR = TEST_DATA / "meshes"


def _existing(path: Path) -> Path:
    if not path.is_file():
        raise FileNotFoundError(
            f"test data {path} is missing: it belongs to the repository (tests/data/SOURCES.md)"
        )
    return path


def data_mesh(name: str) -> Path:
    """Path of a mesh of tests/data/meshes."""
    return _existing(MESH_DIR / name)


def reference_mesh(name: str) -> Path:
    """A mesh of tests/data/doolkit or tests/data/meshes, by name (the reference tables of
    tests/data/networks name both)."""
    doolkit = TEST_DATA / "doolkit" / name
    return _existing(doolkit if doolkit.exists() else MESH_DIR / name)


def networks_reference(name: str) -> list[dict]:
    """The rows of a table of tests/data/networks (made by tools/networks_reference.R)."""
    with open(_existing(TEST_DATA / "networks" / name), newline="") as stream:
        return list(csv.DictReader(stream, delimiter="\t"))


def data_mesh_names() -> list[str]:
    """Every mesh of tests/data/meshes."""
    names = sorted(p.name for p in MESH_DIR.glob("*.ply"))
    if not names:
        raise FileNotFoundError(f"no test meshes in {MESH_DIR} (tests/data/SOURCES.md)")
    return names


def conformance_rows(name: str) -> list[dict]:
    """Rows of a tab-separated table of tests/data/conformance (lines starting with # are
    comments)."""
    path = _existing(TEST_DATA / "conformance" / name)
    with open(path, newline="") as stream:
        lines = [line for line in stream if not line.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


@pytest.fixture(scope="session")
def small_study(tmp_path_factory, worker_id):
    """The CI regression study (tests/workflow_small.yaml) run once locally with --cores 2.

    Built once for the whole run, whichever worker asks first (the others wait for it on a
    lock in the run's shared temporary folder): tests/test_workflow.py, the report's browser
    test and the cluster tests, which compare their SLURM runs with it, read it from
    different workers. Tests may add to it (the report) but must not change its tables;
    copy it first.
    """
    import fcntl

    from test_workflow import copy_workflow, snakemake

    # Under xdist each worker's basetemp is a folder of the run's own; alone, basetemp is.
    shared = tmp_path_factory.getbasetemp()
    shared = shared.parent if worker_id != "master" else shared
    folder, built = shared / "small_study", shared / "small_study.built"
    with open(shared / "small_study.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not built.exists():
            shutil.rmtree(folder, ignore_errors=True)  # a build that failed in another worker
            folder.mkdir()
            copy_workflow(folder)
            done = snakemake(folder, "--cores", "2")
            assert done.returncode == 0, done.stderr[-3000:]
            built.touch()
    return folder


# Daily work (`./run pytest -m "not slow"`) leaves out, besides the tests marked slow where
# they are written, every test that runs a study (tests/test_workflow.py), a SLURM cluster or
# a browser: minutes each.
SLOW_MARKERS = {"cluster", "browser"}
SLOW_MODULES = {"test_workflow.py"}


def pytest_collection_modifyitems(config, items):
    for item in items:
        marked = {marker.name for marker in item.iter_markers()}
        if marked & SLOW_MARKERS or item.path.name in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)


# tests/plugins holds modules that register metrics and experiments on import, for the
# workflow to load (config `plugins`); collecting them (--doctest-modules) would register
# them in the test process itself.
collect_ignore = ["plugins"]
