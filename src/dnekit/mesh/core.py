"""The mesh type: plain arrays plus where they came from."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh as arrays.

    Parameters
    ----------
    vertices : (n, 3) float64 array
    faces : (m, 3) int64 array of vertex indices
    normals : (n, 3) float64 array or None
        Vertex normals stored in the file, when it has them.
    path : str or None
        The file the mesh was read from, used in error messages.
    n_triangulated : int
        How many polygons with more than three corners were fan-triangulated on reading.

    Examples
    --------
    >>> import numpy as np
    >>> m = Mesh(np.eye(3), np.array([[0, 1, 2]]))
    >>> m.n_vertices, m.n_faces
    (3, 1)
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    path: str | None = None
    n_triangulated: int = 0

    def __post_init__(self):
        object.__setattr__(self, "vertices", np.asarray(self.vertices, dtype=np.float64))
        object.__setattr__(self, "faces", np.asarray(self.faces, dtype=np.int64).reshape(-1, 3))
        if self.normals is not None:
            object.__setattr__(self, "normals", np.asarray(self.normals, dtype=np.float64))

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def name(self) -> str:
        return self.path if self.path is not None else "<array mesh>"
