"""Writing result files all or nothing: a reader never sees half a file, and a failed
write leaves what was there before (a killed job, a full disk, a refused path)."""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path


def write_atomically(path: Path, payload: bytes) -> None:
    """Write `payload` to `path`, all or nothing: to a temporary file beside it, then
    renamed over it. An error names `path`, not the temporary file.

    A symbolic link is written through (its target replaced, the link kept). A character
    device or a FIFO (``/dev/stdout``, ``/dev/null``, a pipe a reader waits on) is written
    to directly, which is what a user naming one means; nothing else that is not a regular
    file is ever replaced.
    """
    write_all_atomically([(Path(path), payload)])


def write_all_atomically(outputs: list[tuple[Path, bytes]]) -> None:
    """Write several files, all or none (as far as the file system allows): every
    temporary file is written before the first is renamed into place, so a full disk or a
    refused path leaves none of them (see `write_atomically` for links and devices)."""
    staged, temporaries = [], []
    try:
        for path, payload in outputs:
            path = Path(path)
            target = Path(os.path.realpath(path)) if path.is_symlink() else path
            try:
                kind = file_kind(target)
                if kind in ("character device", "FIFO"):
                    staged.append((path, target, None, payload))
                    continue
                if kind is not None:
                    raise OSError(errno.EEXIST, f"is a {kind}, not a regular file: not replaced")
                target.parent.mkdir(parents=True, exist_ok=True)
                # The temporary name stays within the 255-byte limit for any file name.
                handle, temporary = tempfile.mkstemp(
                    dir=target.parent, suffix=".tmp", prefix=f".{target.name[:160]}."
                )
                temporaries.append(temporary)
                # mkstemp makes the file private (0600); results get the usual permissions.
                os.fchmod(handle, 0o666 & ~_umask())
                with os.fdopen(handle, "wb") as stream:
                    stream.write(payload)
                staged.append((path, target, temporary, payload))
            except OSError as error:
                raise OSError(error.errno, error.strerror, str(path)) from None
        for path, target, temporary, payload in staged:
            try:
                if temporary is None:
                    with open(target, "wb") as stream:
                        stream.write(payload)
                else:
                    os.replace(temporary, target)
                    temporaries.remove(temporary)
            except OSError as error:
                raise OSError(error.errno, error.strerror, str(path)) from None
    finally:
        for temporary in temporaries:
            _remove(temporary)


def file_kind(path: Path) -> str | None:
    """None for a regular file or nothing at all, else what is there ("directory",
    "character device", "FIFO", ...)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None
    for test, kind in (
        (stat.S_ISREG, None),
        (stat.S_ISDIR, "directory"),
        (stat.S_ISCHR, "character device"),
        (stat.S_ISFIFO, "FIFO"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISSOCK, "socket"),
    ):
        if test(mode):
            return kind
    return "special file"


def _remove(temporary) -> None:
    if temporary is not None and os.path.exists(temporary):
        os.unlink(temporary)


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current


def write_csv(path, frame) -> None:
    """A table as CSV with every float at full precision (17 significant digits, so that
    the same run gives the same bytes), atomically."""
    write_atomically(Path(path), frame.to_csv(index=False, float_format="%.17g").encode())
