"""Debian packages that a test needs, installed by the test itself where they are missing
(these machines reach Debian's archive and run as root; elsewhere the test says why not)."""

from __future__ import annotations

import os
import shutil
import subprocess


class Unavailable(RuntimeError):
    """The packages are missing and cannot be installed here (no root, no apt); the reason."""


def ensure_installed(packages: list[str], programs: list[str]) -> None:
    """Install `packages` with apt where one of `programs` is missing."""
    if all(shutil.which(program) for program in programs):
        return
    what = " ".join(packages)
    if os.geteuid() != 0:
        raise Unavailable(f"{what} is not installed and installing it needs root")
    if shutil.which("apt-get") is None:
        raise Unavailable(f"{what} is not installed and this machine has no apt-get")
    environment = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    install = ["apt-get", "install", "-y", "-q", "--no-install-recommends", *packages]
    done = subprocess.run(install, capture_output=True, text=True, env=environment)
    if done.returncode != 0:
        # A fresh machine may have no package lists yet.
        subprocess.run(["apt-get", "update", "-q"], capture_output=True, env=environment)
        done = subprocess.run(install, capture_output=True, text=True, env=environment)
    if done.returncode != 0 or not all(shutil.which(program) for program in programs):
        raise Unavailable(f"apt-get could not install {what}: {done.stderr.strip()[-500:]}")
