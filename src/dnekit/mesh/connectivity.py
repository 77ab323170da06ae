"""Results that depend on a mesh's faces alone, kept for the next call with the same faces.

One variant of a study is measured by every metric, and several of them ask for its
boundary edges, its face adjacency or its edge list; the noisy copies of a specimen, and a
crown turned upright, have the faces of the mesh they come from. Such a function, decorated
with `by_faces`, is computed once per distinct faces array (by content: the SHA-1 of its
bytes, its shape and dtype) and its answer is copied out on each call, so a caller may
change what it gets. Only meshes of up to MAX_CACHED_FACES faces are kept (a raw scan is
measured once; its answers would hold hundreds of megabytes), and only the last
CACHED_MESHES distinct faces arrays of each function.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import threading
from collections import OrderedDict

import numpy as np

MAX_CACHED_FACES = 200_000
CACHED_MESHES = 4


def faces_key(faces: np.ndarray) -> tuple:
    """What identifies a faces array's content: shape, dtype and the SHA-1 of its bytes.

    Examples
    --------
    >>> F = np.array([[0, 1, 2], [2, 1, 3]])
    >>> faces_key(F) == faces_key(F.copy()), faces_key(F) == faces_key(F[:, ::-1])
    (True, False)
    """
    contiguous = np.ascontiguousarray(faces)
    digest = hashlib.sha1(contiguous.view(np.uint8).reshape(-1)).digest()
    return contiguous.shape, contiguous.dtype.str, digest


def _copied(value):
    """A copy of an answer that its caller may change: arrays copied, tuples and frozen
    dataclasses of arrays rebuilt with copies; numbers and strings as they are."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return tuple(_copied(item) for item in value)
    if hasattr(value, "_fields"):  # a namedtuple
        return type(value)(*(_copied(item) for item in value))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        changes = {
            field.name: _copied(getattr(value, field.name)) for field in dataclasses.fields(value)
        }
        return dataclasses.replace(value, **changes)
    return value


def by_faces(function):
    """Keep `function(faces, *options, **named)`'s answers by the faces' content (see the
    module's text); the options must be hashable (numbers, strings, None).

    Examples
    --------
    >>> calls = []
    >>> @by_faces
    ... def n_corners(faces):
    ...     calls.append(1)
    ...     return np.unique(faces)
    >>> F = np.array([[0, 1, 2], [2, 1, 3]])
    >>> n_corners(F).tolist(), n_corners(F.copy()).tolist(), len(calls)
    ([0, 1, 2, 3], [0, 1, 2, 3], 1)
    """
    answers: OrderedDict = OrderedDict()
    lock = threading.Lock()

    @functools.wraps(function)
    def kept(faces, *options, **named):
        if len(faces) > MAX_CACHED_FACES:
            return function(faces, *options, **named)
        key = (faces_key(faces), options, tuple(sorted(named.items())))
        with lock:
            answer = answers.get(key)
            if answer is not None:
                answers.move_to_end(key)
        if answer is None:
            answer = function(faces, *options, **named)
            with lock:
                answers[key] = answer
                while len(answers) > CACHED_MESHES:
                    answers.popitem(last=False)
        return _copied(answer)

    kept.forget = answers.clear
    return kept
