"""What produced a number: dnekit's version, the libraries' versions, the lock's digest and
the configuration's hash (the summary's provenance line and every run record)."""

from __future__ import annotations

import hashlib
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

__version__ = "0.1.0"


def lock_digest(prefix: str | Path = sys.prefix) -> str:
    """The SHA-256 of the requirements.lock the environment was built from (./run records
    it in the environment), or a note that it was not built from the lock."""
    stamp = Path(prefix) / "dnekit-lock.sha256"
    if stamp.is_file():
        return stamp.read_text().strip()
    return "none (this environment was not built by ./run from requirements.lock)"


PROVENANCE_PACKAGES = ("dnekit", "numpy", "scipy", "pymeshlab", "numba", "snakemake")


def versions(packages=PROVENANCE_PACKAGES) -> dict[str, str]:
    """{package: its installed version} of the packages that decide the numbers."""

    def of(package):
        try:
            return version(package)
        except PackageNotFoundError:
            return "not installed"

    return {package: of(package) for package in packages}


def provenance(config_hash: str) -> str:
    """The versions that decide the numbers, the lock and the configuration's hash."""
    return (
        "Provenance: "
        + ", ".join(f"{p} {v}" for p, v in versions().items())
        + f"; requirements.lock sha256 {lock_digest()}; config hash {config_hash}."
    )


def config_hash(config: dict) -> str:
    """A short hash of the configuration (the same config, the same hash)."""
    return hashlib.sha256(repr(sorted(config.items())).encode()).hexdigest()[:16]
