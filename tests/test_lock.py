"""requirements.lock is in step with pyproject.toml, and the environment is the lock's.

./run builds .venv from the lock alone (`pip install --require-hashes --no-deps`), so a
requirement of pyproject.toml that the lock does not satisfy would be missing, or a wrong
version, on every fresh machine: this catches it without the network.
"""

import hashlib
import re
import sys
import tomllib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import pytest
from packaging.markers import Marker
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
LOCKED_EXTRAS = ("test",)
LOCKED_GROUPS = ("build", "lock")


def locked_pins() -> list[tuple[str, str, Marker | None, list[str]]]:
    """(name, version, marker, hashes) of every entry of requirements.lock."""
    entries = []
    for block in re.split(r"\n(?=\S)", LOCK.read_text()):
        head = block.split("\n", 1)[0].rstrip(" \\")
        if not head or head.startswith("#"):
            continue
        pin, _, marker = head.partition(" ; ")
        name, version_ = pin.split("==")
        hashes = re.findall(r"--hash=sha256:([0-9a-f]{64})", block)
        entries.append(
            (canonicalize_name(name), version_, Marker(marker) if marker else None, hashes)
        )
    return entries


def pins_here() -> dict[str, str]:
    """The locked version of each package that applies to this interpreter and platform."""
    return {
        name: ver for name, ver, marker, _ in locked_pins() if marker is None or marker.evaluate()
    }


def project_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    listed = list(project["project"]["dependencies"])
    for extra in LOCKED_EXTRAS:
        listed += project["project"]["optional-dependencies"][extra]
    for group in LOCKED_GROUPS:
        listed += project["dependency-groups"][group]
    return [Requirement(text) for text in listed]


def test_every_lock_entry_is_pinned_with_hashes():
    entries = locked_pins()
    assert len(entries) > 50
    assert all(hashes for *_, hashes in entries), [e[0] for e in entries if not e[3]]


def test_the_lock_satisfies_every_requirement_of_pyproject():
    pins = pins_here()
    for requirement in project_requirements():
        name = canonicalize_name(requirement.name)
        assert name in pins, f"{requirement} is not in requirements.lock: run tools/lock"
        assert requirement.specifier.contains(pins[name], prereleases=True), (
            f"requirements.lock pins {name}=={pins[name]}, which {requirement} excludes: "
            "run tools/lock"
        )


def test_this_environment_is_the_one_the_lock_describes():
    stamp = Path(sys.prefix) / "dnekit-lock.sha256"
    if not stamp.is_file():
        pytest.skip("not an environment built by ./run (no dnekit-lock.sha256 in sys.prefix)")
    assert stamp.read_text().strip() == hashlib.sha256(LOCK.read_bytes()).hexdigest(), (
        "the environment was built from another requirements.lock"
    )
    wrong = {}
    for name, pinned in pins_here().items():
        try:
            installed = version(name)
        except PackageNotFoundError:
            installed = None
        if installed != pinned:
            wrong[name] = (pinned, installed)
    assert not wrong, wrong
