"""Checks of a command's parsed arguments before any work: outputs that would overwrite an
input or cannot be written, per-vertex tables that would meet the output or an input, and
bandwidths that are not positive or are given twice."""

from __future__ import annotations

import math
import os
from pathlib import Path

from ..errors import ParameterError
from ..metrics.registry import number as _number
from .batch import per_vertex_names


def check_arguments(args) -> None:
    """Refuse, before any work, outputs that would overwrite an input or cannot be written,
    and duplicated bandwidths."""
    several = (*getattr(args, "meshes", []), *getattr(args, "inputs", []))
    inputs = [Path(p) for p in (*several, *getattr(args, "surfaces", []))]
    for single in ("input", "mesh", "edj"):
        if getattr(args, single, None) is not None:
            inputs.append(getattr(args, single))
    # synth molars writes a folder; prep's OUT is positional.
    label = "OUT" if hasattr(args, "input") else "--output"
    outputs = (
        [] if getattr(args, "kind", None) == "molars" else [(label, getattr(args, "output", None))]
    )
    record = getattr(args, "record", None)
    if record is not None:
        output = getattr(args, "output", None)
        if output is not None and os.path.abspath(output) == os.path.abspath(record):
            raise ParameterError(f"{record}: --record is also the --output table")
        outputs.append(("--record", record))
    # The other files a command writes beside its output (prep cut --other, thickness's
    # per-face and per-vertex tables): each refused like the output, and all distinct.
    for option, name in (("--other", "other"), ("--per-face", "face_table"),
                         ("--per-vertex", "vertex_table")):  # fmt: skip
        if getattr(args, name, None) is not None:
            outputs.append((option, getattr(args, name)))
    written = [(o, t) for o, t in outputs if t is not None and str(t) != "-"]
    for k, (option, target) in enumerate(written):
        for other_option, other in written[k + 1 :]:
            if os.path.abspath(target) == os.path.abspath(other):
                raise ParameterError(f"{target}: {option} is also {other_option}")
    for option, target in outputs:
        if target is None or (option == "--output" and str(target) == "-"):
            continue
        target = Path(target)
        for source in inputs:
            if _same_file(source, target):
                raise ParameterError(f"{target}: {option} would overwrite the input {source}")
        if target.is_dir():
            raise ParameterError(f"{target}: {option} is a directory, not a file")
        _check_writable_parent(target, option)
    per_vertex = getattr(args, "per_vertex", None)
    if per_vertex is not None:
        if per_vertex.exists() and not per_vertex.is_dir():
            raise ParameterError(f"{per_vertex}: --per-vertex must be a directory")
        _check_writable_parent(per_vertex / "x", "--per-vertex")
        output = getattr(args, "output", None)
        for mesh, name in per_vertex_names(args.meshes).items():
            planned = per_vertex / name
            if (
                output is not None
                and str(output) != "-"
                and (
                    os.path.abspath(planned) == os.path.abspath(output)
                    or _same_file(planned, Path(output))
                )
            ):
                raise ParameterError(
                    f"{output}: --output is also the per-vertex table of "
                    f"{mesh} in --per-vertex {per_vertex}"
                )
            for source in inputs:
                if _same_file(source, planned):
                    raise ParameterError(
                        f"{planned}: the per-vertex table of {mesh} would "
                        f"overwrite the input {source}"
                    )
    bandwidths = getattr(args, "bandwidth", None) or []
    bandwidths = bandwidths if isinstance(bandwidths, list) else [bandwidths]
    for bandwidth in bandwidths:
        if not math.isfinite(bandwidth) or bandwidth <= 0:
            raise ParameterError(
                f"--bandwidth: a bandwidth must be a positive number, got {bandwidth}"
            )
    repeated = sorted({b for b in bandwidths if bandwidths.count(b) > 1})
    if repeated:
        raise ParameterError(f"--bandwidth {_number(repeated[0])} is given twice")


def _same_file(first: Path, second: Path) -> bool:
    """Whether two paths name one file (through '..', symbolic or hard links)."""
    try:
        return second.exists() and first.exists() and os.path.samefile(first, second)
    except OSError:
        return False


def _check_writable_parent(target: Path, option: str) -> None:
    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError(f"{target}: {option} lies under {ancestor}, which is a file")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ParameterError(f"{target}: {option} cannot be written ({ancestor} is not writable)")
