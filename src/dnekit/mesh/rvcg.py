"""What molaR's mesh reader (Rvcg, on VCGlib) does to a file before any metric sees it.

molaR's presets must start from the same mesh: coordinates rounded to single precision
(`dnekit.mesh.formats.load_mesh(..., round_to_declared=True)`, and Rvcg keeps even a
double-precision file's coordinates in single precision), then Rvcg's cleaning on reading:
vertices at the same position merged into the first of them, faces that then repeat a
vertex dropped, faces with the same three vertices as an earlier one dropped, unreferenced vertices
dropped, everything else in its order (tests/data: the Cercocebus molar
of MorphoTester's sample goes from 9,900 to 9,898 faces).
"""

from __future__ import annotations

import numpy as np

from ..errors import MeshError
from .core import Mesh
from .geometry import first_occurrences


def single_precision(vertices: np.ndarray) -> np.ndarray:
    """Coordinates rounded to single precision, as VCGlib holds them (back in float64)."""
    with np.errstate(over="ignore"):
        return vertices.astype(np.float32).astype(np.float64)


# Below this extent single precision keeps too few digits of a crown's shape (float32's
# smallest normal number is 1.2e-38): molaR's and doolkit's values are then noise.
SMALLEST_SINGLE_EXTENT = 1e-30


def _check_single_precision(mesh: Mesh, rounded: np.ndarray) -> None:
    """Refuse coordinates that single precision, which Rvcg (and so molaR and doolkit) holds
    them in, cannot represent."""
    if not np.isfinite(rounded).all():
        raise MeshError(
            "coordinates beyond single precision (3.4e38), which Rvcg and so molaR and "
            "doolkit use: rescale the mesh (to mm, say)",
            mesh.path,
        )
    if np.ptp(rounded, axis=0).max() < SMALLEST_SINGLE_EXTENT:
        raise MeshError(
            f"the mesh spans less than {SMALLEST_SINGLE_EXTENT:g}, too small for single "
            "precision, which Rvcg and so molaR and doolkit use: rescale the mesh (to mm, "
            "say)",
            mesh.path,
        )


def vcg_face_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each face's area as Rvcg's `vcgArea(mesh, perface = TRUE)` gives it: VCGlib's
    DoubleArea in single precision (the cross product of two edges and its length, each
    step rounded to float), halved in double precision.

    Examples
    --------
    >>> vcg_face_areas(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    array([0.5])
    """
    corners = np.asarray(vertices, dtype=np.float32)[faces]
    first = corners[:, 1] - corners[:, 0]
    second = corners[:, 2] - corners[:, 0]
    x = first[:, 1] * second[:, 2] - first[:, 2] * second[:, 1]
    y = first[:, 2] * second[:, 0] - first[:, 0] * second[:, 2]
    z = first[:, 0] * second[:, 1] - first[:, 1] * second[:, 0]
    return np.sqrt(x * x + y * y + z * z).astype(np.float64) * 0.5


def vcg_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Rvcg's `vcgArea(mesh)`: `vcg_face_areas` summed in face order, in double precision
    (doolkit's 3D area; equal to its values bit for bit on its own surfaces)."""
    areas = vcg_face_areas(vertices, faces)
    return float(np.cumsum(areas)[-1]) if len(areas) else 0.0


def vcg_vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Rvcg's `vcgUpdateNormals(mesh, type = 0)`: VCGlib's PerVertex (each face's
    unnormalized normal, the cross product of its edges from the first corner, added to its
    corners in face order) and NormalizePerVertex, every step in single precision (back in
    float64). A vertex of no face keeps a zero normal.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2]])
    >>> vcg_vertex_normals(V, np.array([[0, 1, 2]]))[0].tolist()
    [0.0, 0.0, 1.0]
    """
    from ..kernels.scatter import add_at

    corners = np.asarray(vertices, dtype=np.float32)[faces]
    first = corners[:, 1] - corners[:, 0]
    second = corners[:, 2] - corners[:, 0]
    normal = np.empty((len(faces), 3), dtype=np.float32)
    normal[:, 0] = first[:, 1] * second[:, 2] - first[:, 2] * second[:, 1]
    normal[:, 1] = first[:, 2] * second[:, 0] - first[:, 0] * second[:, 2]
    normal[:, 2] = first[:, 0] * second[:, 1] - first[:, 1] * second[:, 0]
    sums = np.zeros((len(vertices), 3), dtype=np.float32)
    # Added element by element in the order given: face order, as VCGlib does.
    add_at(sums, faces.ravel(), np.repeat(normal, 3, axis=0))
    length = np.sqrt(sums[:, 0] * sums[:, 0] + sums[:, 1] * sums[:, 1] + sums[:, 2] * sums[:, 2])
    positive = length > 0
    sums[positive] /= length[positive, None]
    return sums.astype(np.float64)


def rvcg_read(mesh: Mesh) -> Mesh:
    """The mesh as Rvcg hands it to molaR (see the module's docstring).

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [5, 5, 5]])
    >>> F = np.array([[0, 1, 2], [0, 3, 2], [1, 3, 2], [2, 1, 0]])
    >>> cleaned = rvcg_read(Mesh(V, F))
    >>> cleaned.faces.tolist(), len(cleaned.vertices)
    ([[0, 1, 2]], 3)
    """
    return rvcg_read_indexed(mesh)[0]


def rvcg_read_indexed(mesh: Mesh) -> tuple[Mesh, np.ndarray, np.ndarray]:
    """`rvcg_read`, with the input's number of each vertex and each face it keeps (so that
    per-face values of the mesh as read can be drawn on the mesh as given).

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]])
    >>> _, vertices, faces = rvcg_read_indexed(Mesh(V, np.array([[0, 3, 2], [0, 1, 2]])))
    >>> vertices.tolist(), faces.tolist()
    ([0, 1, 2], [0])
    """
    vertices = single_precision(mesh.vertices)
    _check_single_precision(mesh, vertices)
    # Merge every vertex into the first one at its position.
    first, inverse = first_occurrences(vertices)
    survivor = first[inverse]
    faces = survivor[mesh.faces]
    distinct = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])
    )
    faces = faces[distinct]
    kept, _ = first_occurrences(np.sort(faces, axis=1))
    faces = faces[np.sort(kept)]
    face_index = np.flatnonzero(distinct)[np.sort(kept)]
    used = np.zeros(len(vertices), dtype=bool)
    used[faces.ravel()] = True
    renumber = np.cumsum(used) - 1
    normals = None if mesh.normals is None else single_precision(mesh.normals[used])
    read = Mesh(vertices[used], renumber[faces], normals, mesh.path, mesh.n_triangulated)
    return read, np.flatnonzero(used), face_index
