"""The files a session of `dnekit app` was given: received by the server itself, counted as
they arrive, named by the server.

Shiny's file input uploads in three steps: the page announces the files (their names and the
sizes it declares), posts each file's bytes, and says it is done; the server then hands the
input the files' names and where it stored them (``datapath``). Here one `SessionUploads`
takes the place of Shiny's upload manager for a session, so that

- bytes are stored only under the session's own folder, and only as many as the limits allow:
  a file declared larger than ``--max-file-mb`` (or than what is left of the session's cap) is
  read and dropped, its neighbours in the same selection kept; a file that passes the limit
  while it arrives, whatever it declared, is stopped (413) and its bytes are deleted at once;
- a ``datapath`` is trusted only if this manager received that very file in full: a value
  the page forged (the path of another file on the machine) is refused (`take`);
- each file gets a name of the server's (`stored_name`): the last part of the name the
  browser gave, refused if it is empty, a control character or longer than a file system
  allows, and kept apart from a file of the same name already added (``tooth (2).ply``).
"""

from __future__ import annotations

import copy
import os
import unicodedata
from dataclasses import dataclass
from pathlib import Path

NAME_MAX_BYTES = 255  # what Linux, macOS and Windows allow a file's name


class Refused(Exception):
    """A file the session does not take, with its one-line reason."""


def folder_bytes(folder: Path) -> int:
    """The bytes of every file under `folder`."""
    total = 0
    for base, _, files in os.walk(folder):
        for name in files:
            try:
                total += os.lstat(os.path.join(base, name)).st_size
            except OSError:  # removed meanwhile
                pass
    return total


def clean_name(given: object) -> str:
    """The file's own name from what the browser gave: its last part (a browser gives no
    folders; a forged value may), or Refused with the reason."""
    if not isinstance(given, str):
        raise Refused("a file without a name")
    name = given.replace("\\", "/").rsplit("/", 1)[-1]
    if any(unicodedata.category(c) == "Cc" for c in name):
        raise Refused(f"{clean_or_given(name)}: a file name with a control character")
    if name in ("", ".", "..") or not name.strip():
        raise Refused(f"{clean_or_given(given) or '(empty)'}: not a file name")
    if len(name.encode("utf-8", "surrogatepass")) > NAME_MAX_BYTES:
        raise Refused(f"{name[:40]}...: a file name longer than {NAME_MAX_BYTES} bytes")
    try:
        name.encode("utf-8")
    except UnicodeEncodeError:
        raise Refused(f"{clean_or_given(name)!a}: a file name that is not Unicode text") from None
    return name


def _fitted(stem: str, tail: str) -> str:
    """`stem + tail`, the stem shortened (by whole characters) to fit NAME_MAX_BYTES."""
    while len((stem + tail).encode("utf-8")) > NAME_MAX_BYTES:
        stem = stem[:-1]
    return stem + tail


def stored_name(name: str, taken: set[str]) -> str:
    """`name`, or where a file of that name was added already the first of
    ``stem (2).suffix``, ``stem (3).suffix``, ... that is free."""
    if name not in taken:
        return name
    stem, dot, suffix = name.rpartition(".")
    if not dot or not stem:
        stem, suffix = name, ""
    else:
        suffix = "." + suffix
    for k in range(2, len(taken) + 3):
        candidate = _fitted(stem, f" ({k}){suffix}")
        if candidate not in taken:
            return candidate
    raise AssertionError("unreachable: more candidates than names taken")


@dataclass(frozen=True)
class Received:
    """A file this session received in full: where it lies and the name it was given."""

    name: str
    path: Path
    size: int


class UploadOperation:
    """One selection of files, as Shiny's upload manager expects it (file_begin, write_chunk,
    file_end, finish), with its bytes received by `SessionUploads.receive`."""

    def __init__(self, manager: SessionUploads, job_id: str, folder: Path, file_infos: list):
        self.manager, self.job_id, self.folder = manager, job_id, folder
        self.infos = [{**info, "datapath": ""} for info in copy.deepcopy(list(file_infos))]
        self.done = 0

    # Shiny's interface (its own request handler is not used: the guard routes the bodies
    # to `SessionUploads.receive`).
    def file_begin(self) -> None:
        raise Refused("uploads are received by the app's guard")

    def write_chunk(self, chunk: bytes) -> None:
        raise Refused("uploads are received by the app's guard")

    def file_end(self) -> None:
        pass

    def __enter__(self):
        self.file_begin()

    def __exit__(self, *_):
        self.file_end()

    def finish(self) -> list:
        if self.done != len(self.infos):
            raise Refused(f"upload {self.job_id}: not every file was sent")
        self.manager.on_job_finished(self.job_id)
        return self.infos


class SessionUploads:
    """Shiny's upload manager for one session, with its limits: at most `max_file_bytes()`
    a file and `max_session_bytes` in the whole session folder."""

    def __init__(self, session_folder: Path, max_file_bytes, max_session_bytes: float):
        self.session_folder = session_folder
        self.folder = session_folder / "incoming"
        self.max_file_bytes, self.max_session_bytes = max_file_bytes, max_session_bytes
        self._operations: dict[str, UploadOperation] = {}
        self._received: dict[str, Received] = {}
        self._refused: dict[str, str] = {}  # datapath of a dropped file: its reason
        self.notices: list[str] = []  # refusals of files that never reached the input
        self.on_start = None  # called when a selection's upload begins
        self._counter = 0

    # Shiny's FileUploadManager interface.
    def create_upload_operation(self, file_infos: list) -> str:
        import secrets

        if not isinstance(file_infos, list | tuple) or not all(
            isinstance(i, dict) for i in file_infos
        ):
            raise Refused("not a list of files")
        job_id = secrets.token_hex(12)
        folder = self.folder / job_id
        folder.mkdir(parents=True)
        self._operations[job_id] = UploadOperation(self, job_id, folder, file_infos)
        if self.on_start is not None:
            self.on_start()
        return job_id

    def get_upload_operation(self, job_id: str) -> UploadOperation | None:
        return self._operations.get(job_id)

    def on_job_finished(self, job_id: str) -> None:
        self._operations.pop(job_id, None)

    def rm_upload_dir(self) -> None:
        import shutil

        shutil.rmtree(self.folder, ignore_errors=True)

    # Ours.
    def busy(self) -> bool:
        """A selection still arriving, or a refusal not yet shown."""
        return bool(self._operations or self.notices)

    def _limit(self, declared) -> tuple[int, str | None]:
        """The bytes the next file may have, and the reason it is dropped unread if its
        declared size is already beyond them."""
        per_file = int(self.max_file_bytes())
        left = int(self.max_session_bytes - folder_bytes(self.session_folder))
        allowed = max(0, min(per_file, left))
        size = declared if isinstance(declared, int) and declared >= 0 else 0
        if size > per_file:
            return allowed, f"larger than {per_file / 1e6:g} MB"
        if size > left:
            return allowed, (
                f"the session holds {self.max_session_bytes / 1e6:g} MB at most "
                f"({max(left, 0) / 1e6:.3g} MB left)"
            )
        return allowed, None

    async def receive(self, job_id: str, receive) -> tuple[int, str] | None:
        """The body of one file of upload `job_id`, from the ASGI `receive`: stored, dropped
        (declared too large) or stopped at the limit (413, its bytes deleted at once)."""
        operation = self._operations.get(job_id)
        if operation is None or operation.done >= len(operation.infos):
            return 400, "no such upload"
        index = operation.done
        info = operation.infos[index]
        allowed, dropped = self._limit(info.get("size"))
        self._counter += 1
        path = operation.folder / f"{self._counter}"
        info["datapath"] = str(path)
        count, stream = 0, None
        try:
            if not dropped:
                stream = open(path, "xb")
            while True:
                message = await receive()
                if message["type"] == "http.disconnect":
                    raise ConnectionError
                chunk = message.get("body", b"")
                count += len(chunk)
                if stream is not None:
                    if count > allowed:
                        reason = self._stopped(info, allowed)
                        self.notices.append(reason)
                        raise Refused(reason)
                    stream.write(chunk)
                if not message.get("more_body", False):
                    break
        except (Refused, ConnectionError, OSError) as error:
            # Nothing of a stopped file is kept, and the selection is over.
            if stream is not None:
                stream.close()
            path.unlink(missing_ok=True)
            self._operations.pop(job_id, None)
            if isinstance(error, Refused):
                return 413, str(error)
            if isinstance(error, ConnectionError):
                return None
            reason = f"{clean_or_given(info.get('name'))}: could not be stored ({error.strerror})"
            self.notices.append(reason)
            return 507, reason
        if stream is not None:
            stream.close()
            self._received[str(path)] = Received(str(info.get("name")), path, count)
        else:
            self._refused[str(path)] = f"{clean_or_given(info.get('name'))}: {dropped}"
        operation.done += 1
        return 200, "OK"

    def _stopped(self, info: dict, allowed: int) -> str:
        name = clean_or_given(info.get("name"))
        return f"{name}: stopped at {allowed / 1e6:.3g} MB, beyond the limit (its bytes deleted)"

    def take(self, info: dict) -> Received:
        """The file an input's value names, if this session received it in full (it is
        then the caller's to move), or Refused with the reason."""
        datapath = info.get("datapath") if isinstance(info, dict) else None
        if not isinstance(datapath, str):
            raise Refused("not a file of this session")
        if datapath in self._refused:
            raise Refused(self._refused.pop(datapath))
        received = self._received.pop(datapath, None)
        if received is None or not received.path.is_file():
            name = clean_or_given(info.get("name"))
            raise Refused(f"{name}: not a file this app received (refused)")
        return received


def clean_or_given(name) -> str:
    """A name fit for a message, whatever the page sent."""
    text = name if isinstance(name, str) else "(no name)"
    text = "".join(c if unicodedata.category(c) != "Cc" else "?" for c in text)
    return text if len(text) <= 80 else text[:77] + "..."
