"""The worker processes of `dnekit app`, shared by every session: nothing heavy runs in the
server's own process.

Every step that reads a mesh (the check of an added file, the measurement, the 3D view, the
maps) is a job in one pool of at most `limit` processes for the whole app, whatever the number
of tabs: pebble's `ProcessPool`, whose jobs can each be cancelled, the worker of a running
one being stopped and replaced. A job belongs to an owner (a session), so that a closed tab's
jobs stop and the others' go on. The workers give way to the server's process (`nice`), which
so answers every tab at once while they compute.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from concurrent.futures import Future


def _background() -> None:
    """A worker gives way to the server, and loads the metrics' modules at its start rather
    than at its first job."""
    os.nice(10)
    # What the first check, measurement and Show would otherwise import while the user waits.
    from ..inspection import layers, maps, view  # noqa: F401


def _stopped(pool, wait: float = 5.0) -> None:
    pool.stop()
    pool.join(timeout=wait)


def default_limit() -> int:
    from ..commands.options import available_cores

    return max(1, available_cores())


class Workers:
    """At most `limit` worker processes for every session together."""

    def __init__(self, limit: int):
        self.limit = limit
        self._pool = None
        self._owned: dict[str, set[Future]] = {}
        self._lock = threading.Lock()

    def _started(self):
        from pebble import ProcessPool

        if self._pool is None or not self._pool.active:
            self._pool = ProcessPool(
                max_workers=self.limit,
                initializer=_background,
                context=multiprocessing.get_context("spawn"),
            )
        return self._pool

    def submit(self, owner: str, function: Callable, *args) -> Future:
        """Run `function(*args)` in a worker for `owner` (a session's id)."""
        with self._lock:
            future = self._started().schedule(function, args=args)
            self._owned.setdefault(owner, set()).add(future)
        future.add_done_callback(lambda done: self._forget(owner, done))
        return future

    def _forget(self, owner: str, future: Future) -> None:
        with self._lock:
            self._owned.get(owner, set()).discard(future)

    def cancel(self, futures) -> None:
        """Stop these jobs: queued ones never start, running ones lose their worker."""
        for future in list(futures):
            future.cancel()

    def cancel_owner(self, owner: str) -> None:
        with self._lock:
            futures = list(self._owned.pop(owner, ()))
        self.cancel(futures)

    def attach(self, owner: str) -> None:
        """A session opened: the workers are started (and load the metrics) while its
        user adds files, so that the first job does not wait for them."""
        with self._lock:
            self._owned.setdefault(owner, set())
            self._started().schedule(int)  # a job of nothing, to start the workers

    def detach(self, owner: str) -> None:
        """A session ended: its jobs stop; with no session left the workers are let go
        (an app left open with no tab holds no memory for nothing)."""
        self.cancel_owner(owner)
        with self._lock:
            if self._pool is not None and not self._owned:
                pool, self._pool = self._pool, None
            else:
                return
        # Stopped beside the server's loop, which goes on answering the other tabs.
        threading.Thread(target=_stopped, args=(pool,), daemon=True).start()

    def stop(self) -> None:
        """Every worker stopped now (the app is ending)."""
        with self._lock:
            pool, self._pool = self._pool, None
            self._owned.clear()
        if pool is not None:
            _stopped(pool, wait=1.0)
        # Any worker still alive (one being replaced as the pool stopped) goes too.
        for child in multiprocessing.active_children():
            child.kill()
            child.join(timeout=1)
