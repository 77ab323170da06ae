"""Shared fixtures: the real test meshes of ../shared/data (skipped cleanly when absent)."""

import csv
from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
MESH_DIR = SHARED_DATA / "meshes"


def shared_mesh(name: str) -> Path:
    """Path of a mesh of ../shared/data/meshes; skips the test when it is not there."""
    path = MESH_DIR / name
    if not path.is_file():
        pytest.skip(f"shared test mesh {name} not available ({MESH_DIR})")
    return path


def shared_mesh_names() -> list[str]:
    """Every mesh of ../shared/data/meshes, or none when the folder is absent."""
    return sorted(p.name for p in MESH_DIR.glob("*.ply")) if MESH_DIR.is_dir() else []


def conformance_rows(name: str) -> list[dict]:
    """Rows of a tab-separated table of ../shared/data/conformance (lines starting with # are
    comments), or none when absent."""
    path = SHARED_DATA / "conformance" / name
    if not path.is_file():
        return []
    with open(path, newline="") as stream:
        lines = [line for line in stream if not line.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


@pytest.fixture(scope="session")
def small_study(tmp_path_factory):
    """The CI regression study (tests/workflow_small.yaml) run once locally with --cores 2.

    Shared by tests/test_workflow.py and the cluster test, which compares its SLURM run
    with this one (both are in the xdist group "workflow", so one worker builds it once).
    Tests may add to it (the report) but must not change its tables; copy it first.
    """
    from test_workflow import copy_workflow, snakemake

    folder = tmp_path_factory.mktemp("small_study")
    copy_workflow(folder)
    done = snakemake(folder, "--cores", "2")
    assert done.returncode == 0, done.stderr[-3000:]
    return folder

