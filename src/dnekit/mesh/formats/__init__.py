"""Reading and writing mesh files: PLY (ascii and binary), OBJ, STL and OFF, one module each
behind the loader table `READERS`.

Coordinates written as text are parsed at the full precision of the text, whatever type a
PLY header declares. The original ariaDNE MATLAB reader and MorphoTester's reader do the
same, and DNE is sensitive enough to notice the difference (docs/commands.md, "Reading PLY").
``round_to_declared=True`` instead rounds them to the declared type, as MeshLab (and so
molaR, through Rvcg), trimesh and plyfile do.

Polygons with more than three corners are fan-triangulated; ``Mesh.n_triangulated`` says how
many there were.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ...errors import InvalidCoordinatesError, MeshReadError, NoFacesError, UnsupportedFormatError
from ..core import Mesh
from ..topology import edge_problems, non_manifold_message, winding_problem
from . import obj, off, ply, stl

# File suffix -> reader(data, round_to_declared) -> (vertices, polygons, normals or None).
READERS = {".ply": ply.read, ".obj": obj.read, ".stl": stl.read, ".off": off.read}
SUPPORTED_FORMATS = tuple(READERS)


def load_mesh(path, round_to_declared: bool = False, check_winding: bool = True) -> Mesh:
    """Read a triangle mesh from a PLY, OBJ, STL or OFF file.

    Parameters
    ----------
    path : str or Path
    round_to_declared : bool
        Round text coordinates to the type the PLY header declares (MeshLab's behaviour)
        instead of reading them at the precision of the text.
    check_winding : bool
        Refuse a mesh whose faces are wound inconsistently across manifold edges, or that
        cannot be oriented at all, and warn of non-manifold edges (`dnekit.mesh.topology`); only
        `dnekit check` and `dnekit prep repair`/`orient`, which diagnose and repair them,
        read without.

    Returns
    -------
    Mesh
        float64 vertices, int64 triangles, and the vertex normals stored in the file (or None).

    Raises
    ------
    MeshReadError, UnsupportedFormatError, NoFacesError, InvalidCoordinatesError

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "tri.off")
    >>> _ = open(path, "w").write("OFF\\n3 1 0\\n0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2\\n")
    >>> load_mesh(path).faces.tolist()
    [[0, 1, 2]]
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in READERS:
        raise UnsupportedFormatError(
            f"unsupported format {suffix or '(no extension)'!r}; dnekit reads "
            + ", ".join(READERS),
            path,
        )
    data = _read_checked(path, suffix)
    reader = READERS[suffix]
    try:
        vertices, polygons, normals = reader(data, round_to_declared)
        faces, n_triangulated = _triangulate(polygons)
    except MeshReadError as error:
        raise MeshReadError(error.problem, path) from None
    except (ValueError, IndexError, UnicodeDecodeError, OverflowError) as error:
        raise MeshReadError(f"malformed {suffix[1:].upper()} file ({error})", path) from None
    return _checked_mesh(vertices, faces, normals, path, n_triangulated, check_winding)


# The bytes read before the rest: enough for any header. A body far longer than its header
# allows is refused from them and the file's size, before the rest is read.
HEAD_BYTES = 1 << 20
# File suffix -> (head, size) -> an error message, or None: what a format's header says of
# the file's size (OBJ declares nothing).
SIZE_CHECKS = {".ply": ply.size_problem, ".off": off.size_problem, ".stl": stl.size_problem}


def _read_checked(path: Path, suffix: str) -> bytes:
    """The file's bytes, once it is known to be a regular file whose size its header allows
    (a directory, FIFO or device is refused by what it is, and never opened)."""
    from ...writing import file_kind

    if not path.exists():
        raise MeshReadError("no such file", path)
    kind = file_kind(path)
    if kind is not None:
        raise MeshReadError(f"is a {kind}, not a mesh file", path)
    try:
        with open(path, "rb") as stream:
            size = os.fstat(stream.fileno()).st_size
            head = stream.read(HEAD_BYTES)
            check = SIZE_CHECKS.get(suffix)
            problem = check(head, size) if check else None
            if problem:
                raise MeshReadError(problem, path)
            return head + stream.read()
    except OSError as error:
        raise MeshReadError(f"cannot read the file ({error.strerror})", path) from error


def save_ply(path, mesh: Mesh) -> None:
    """Write a binary little-endian PLY with float64 coordinates, atomically (the file
    appears complete or not at all)."""
    ply.write(path, mesh)


# Coordinates dnekit computes with in double precision: areas (length^2) and the products
# of areas that curvature and its cancellations take (length^4) stay far from overflow and
# underflow for magnitudes up to 1e75 and extents down to 1e-75. No scan is near either.
LARGEST_COORDINATE = 1e75
SMALLEST_EXTENT = 1e-75


def _check_scale(vertices: np.ndarray, path) -> None:
    largest = float(np.abs(vertices).max()) if len(vertices) else 0.0
    if largest > LARGEST_COORDINATE:
        raise InvalidCoordinatesError(
            f"coordinates reach {largest:.3g}, beyond {LARGEST_COORDINATE:g}, where areas and "
            "curvatures overflow: rescale the mesh (to mm, say)",
            path,
        )
    extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 0.0
    if 0 < extent < SMALLEST_EXTENT:
        raise InvalidCoordinatesError(
            f"the mesh spans only {extent:.3g}, below {SMALLEST_EXTENT:g}, where areas and "
            "curvatures underflow: rescale the mesh (to mm, say)",
            path,
        )


def _checked_mesh(vertices, faces, normals, path, n_triangulated, check_winding=True) -> Mesh:
    vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    if len(faces) == 0:
        raise NoFacesError(
            f"no faces ({len(vertices)} vertices): a point cloud has no surface to measure", path
        )
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        raise InvalidCoordinatesError(
            f"{int(bad.sum())} vertices have NaN or infinite coordinates (first: vertex {first})",
            path,
        )
    _check_scale(vertices, path)
    out_of_range = faces[(faces < 0) | (faces >= len(vertices))]
    if len(out_of_range):
        raise MeshReadError(
            f"a face refers to vertex {int(out_of_range[0])} but the file has "
            f"{len(vertices)} vertices",
            path,
        )
    if check_winding:
        _check_topology(faces, path)
    if normals is not None:
        normals = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
    return Mesh(vertices, faces, normals, str(path), n_triangulated)


def _check_topology(faces: np.ndarray, path) -> None:
    """Refuse flipped faces (with how to turn them back) and a surface that cannot be
    oriented; warn, in one line, of non-manifold edges, which are measured
    (`dnekit.mesh.topology`)."""
    conflicts, non_manifold = edge_problems(faces)
    problem = winding_problem(faces, conflicts)
    if problem is not None:
        raise MeshReadError(problem, path)
    if non_manifold:
        warnings.warn(f"{path}: {non_manifold_message(non_manifold)}", stacklevel=4)


def _triangulate(polygons) -> tuple[np.ndarray, int]:
    """Fan-triangulate polygons given as an (m, k) array or a list of index sequences."""
    if isinstance(polygons, np.ndarray):
        groups = [polygons]
    else:
        by_size: dict[int, list] = {}
        for polygon in polygons:
            by_size.setdefault(len(polygon), []).append(polygon)
        groups = [np.asarray(group, dtype=np.int64) for group in by_size.values()]
    triangles, n_triangulated = [], 0
    for group in groups:
        group = np.asarray(group, dtype=np.int64)
        if group.size == 0:
            continue
        corners = group.shape[1]
        if corners < 3:
            raise MeshReadError(f"a face has {corners} corners; faces need at least 3")
        if corners > 3:
            n_triangulated += len(group)
        for k in range(1, corners - 1):
            triangles.append(group[:, [0, k, k + 1]])
    if not triangles:
        return np.empty((0, 3), dtype=np.int64), 0
    return np.concatenate(triangles), n_triangulated
