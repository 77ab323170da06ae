"""Reading and writing mesh files: PLY (ascii and binary), OBJ, STL and OFF.

Coordinates written as text are parsed at the full precision of the text, whatever type a
PLY header declares. The original ariaDNE MATLAB reader and MorphoTester's reader do the
same, and DNE is sensitive enough to notice the difference (see ../shared/REFERENCE_NOTES.md).
``round_to_declared=True`` instead rounds them to the declared type, as MeshLab (and so
molaR, through Rvcg), trimesh and plyfile do.

Polygons with more than three corners are fan-triangulated; ``Mesh.n_triangulated`` says how
many there were.
"""

from __future__ import annotations

import errno
import os
import re
import stat
import tempfile
from pathlib import Path

import numpy as np

from .errors import (
    InvalidCoordinatesError,
    MeshReadError,
    NoFacesError,
    UnsupportedFormatError,
)
from .mesh import Mesh

SUPPORTED_FORMATS = (".ply", ".obj", ".stl", ".off")

_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def load_mesh(path, round_to_declared: bool = False) -> Mesh:
    """Read a triangle mesh from a PLY, OBJ, STL or OFF file.

    Parameters
    ----------
    path : str or Path
    round_to_declared : bool
        Round text coordinates to the type the PLY header declares (MeshLab's behaviour)
        instead of reading them at the precision of the text.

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
    if suffix not in SUPPORTED_FORMATS:
        raise UnsupportedFormatError(
            f"unsupported format {suffix or '(no extension)'!r}; dnekit reads "
            + ", ".join(SUPPORTED_FORMATS),
            path,
        )
    if not path.is_file():
        raise MeshReadError("no such file" if not path.exists() else "not a file", path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise MeshReadError(f"cannot read the file ({error.strerror})", path) from error
    reader = {".ply": _read_ply, ".obj": _read_obj, ".stl": _read_stl, ".off": _read_off}[suffix]
    try:
        vertices, polygons, normals = reader(data, round_to_declared)
        faces, n_triangulated = _triangulate(polygons)
    except MeshReadError as error:
        raise MeshReadError(error.problem, path) from None
    except (ValueError, IndexError, UnicodeDecodeError, OverflowError) as error:
        raise MeshReadError(f"malformed {suffix[1:].upper()} file ({error})", path) from None
    return _checked_mesh(vertices, faces, normals, path, n_triangulated)


def save_ply(path, mesh: Mesh) -> None:
    """Write a binary little-endian PLY with float64 coordinates, atomically.

    The file appears complete or not at all: it is written to a temporary file beside the
    target and renamed.
    """
    path = Path(path)
    vertices = np.ascontiguousarray(mesh.vertices, dtype="<f8")
    has_normals = mesh.normals is not None
    header = ["ply", "format binary_little_endian 1.0", "comment written by dnekit",
              f"element vertex {len(vertices)}",
              "property double x", "property double y", "property double z"]
    columns = [vertices]
    if has_normals:
        header += ["property double nx", "property double ny", "property double nz"]
        columns.append(np.asarray(mesh.normals, dtype="<f8"))
    header += [f"element face {mesh.n_faces}", "property list uchar int vertex_indices",
               "end_header"]
    vertex_block = np.ascontiguousarray(np.hstack(columns), dtype="<f8")
    face_block = np.empty(mesh.n_faces, dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face_block["n"] = 3
    face_block["v"] = mesh.faces
    write_atomically(
        path,
        ("\n".join(header) + "\n").encode("ascii") + vertex_block.tobytes() + face_block.tobytes(),
    )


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
                kind = _file_kind(target)
                if kind in ("character device", "FIFO"):
                    staged.append((path, target, None, payload))
                    continue
                if kind is not None:
                    raise OSError(errno.EEXIST,
                                  f"is a {kind}, not a regular file: not replaced")
                target.parent.mkdir(parents=True, exist_ok=True)
                # The temporary name stays within the 255-byte limit for any file name.
                handle, temporary = tempfile.mkstemp(dir=target.parent, suffix=".tmp",
                                                     prefix=f".{target.name[:160]}.")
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


def _file_kind(path: Path) -> str | None:
    """None for a regular file or nothing at all, else what is there ("directory",
    "character device", "FIFO", ...)."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return None
    for test, kind in ((stat.S_ISREG, None), (stat.S_ISDIR, "directory"),
                       (stat.S_ISCHR, "character device"), (stat.S_ISFIFO, "FIFO"),
                       (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket")):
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


def _checked_mesh(vertices, faces, normals, path, n_triangulated) -> Mesh:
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
    out_of_range = faces[(faces < 0) | (faces >= len(vertices))]
    if len(out_of_range):
        raise MeshReadError(
            f"a face refers to vertex {int(out_of_range[0])} but the file has "
            f"{len(vertices)} vertices",
            path,
        )
    if normals is not None:
        normals = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
    return Mesh(vertices, faces, normals, str(path), n_triangulated)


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


# --- PLY -------------------------------------------------------------------------------------

def _parse_ply_header(data: bytes):
    if not data.startswith(b"ply"):
        raise MeshReadError("not a PLY file (it does not start with 'ply')")
    end = re.search(rb"(?:^|\n)end_header[ \t]*\r?\n", data)
    if end is None:
        raise MeshReadError("PLY header has no end_header line")
    # Comments may be in any encoding; the keywords themselves are ASCII.
    lines = data[: end.start()].decode("latin-1").splitlines()
    file_format, elements = None, []
    for line in lines[1:]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "format":
            file_format = words[1]
        elif words[0] == "element":
            if words[1] in ("vertex", "face") and any(e["name"] == words[1] for e in elements):
                raise MeshReadError(f"PLY header declares the element {words[1]!r} twice")
            elements.append({"name": words[1], "count": int(words[2]), "properties": []})
        elif words[0] == "property":
            if not elements:
                raise MeshReadError("PLY property before any element")
            if words[1] == "list":
                prop = (words[4], _ply_type(words[2]), _ply_type(words[3]))
            else:
                prop = (words[2], None, _ply_type(words[1]))
            elements[-1]["properties"].append(prop)
    if file_format not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise MeshReadError(f"unknown PLY format {file_format!r}")
    return file_format, elements, end.end()


def _ply_type(name: str) -> str:
    if name not in _PLY_TYPES:
        raise MeshReadError(f"unknown PLY property type {name!r}")
    return _PLY_TYPES[name]


def _read_ply(data: bytes, round_to_declared: bool):
    data = data.removeprefix(b"\xef\xbb\xbf")     # a UTF-8 byte-order mark
    file_format, elements, body_start = _parse_ply_header(data)
    if file_format == "ascii":
        tables = _read_ply_ascii(data[body_start:], elements)
    else:
        order = "<" if file_format == "binary_little_endian" else ">"
        tables, used = _read_ply_binary(data[body_start:], elements, order)
        if data[body_start + used:].strip():
            raise MeshReadError(f"the file holds {len(data) - body_start - used} bytes more "
                                "than its header declares (element counts too small?)")

    vertex = tables.get("vertex")
    if vertex is None or not all(axis in vertex for axis in "xyz"):
        raise MeshReadError("PLY file has no vertex element with x, y and z")
    declared = {name: kind for name, _, kind in _element(elements, "vertex")["properties"]}

    def column(name):
        values = np.asarray(vertex[name], dtype=np.float64)
        if round_to_declared:
            values = values.astype(declared[name]).astype(np.float64)
        return values

    vertices = np.column_stack([column(axis) for axis in "xyz"])
    normals = None
    if all(axis in vertex for axis in ("nx", "ny", "nz")):
        normals = np.column_stack([column(axis) for axis in ("nx", "ny", "nz")])
    face = tables.get("face", {})
    polygons = face.get("vertex_indices", face.get("vertex_index"))
    if polygons is None:
        polygons = np.empty((0, 3), dtype=np.int64)
    return vertices, polygons, normals


def _element(elements, name):
    return next(element for element in elements if element["name"] == name)


def _read_ply_ascii(body: bytes, elements):
    tokens = body.split()
    position, tables = 0, {}
    for element in elements:
        properties, count = element["properties"], element["count"]
        width = len(properties)
        list_at = [i for i, (_, count_type, _) in enumerate(properties) if count_type]
        if not list_at:
            chunk = tokens[position: position + count * width]
            if len(chunk) < count * width:
                raise _truncated(element, len(chunk) // max(width, 1))
            values = np.array(chunk, dtype=np.float64).reshape(count, width)
            position += count * width
            tables[element["name"]] = {name: values[:, i] for i, (name, _, _) in
                                       enumerate(properties)}
            continue
        table, position = _read_ascii_list_element(tokens, position, element, list_at)
        tables[element["name"]] = table
    if position < len(tokens):
        raise MeshReadError(f"the file holds {len(tokens) - position} values more than its "
                            "header declares (element counts too small?)")
    return tables


def _read_ascii_list_element(tokens, position, element, list_at):
    properties, count = element["properties"], element["count"]
    if len(list_at) == 1 and count > 0:
        # Fast path: every row has the same number of list items as the first.
        before = list_at[0]
        if position + before >= len(tokens):
            raise _truncated(element, 0)
        items = int(tokens[position + before])
        row = len(properties) + items
        chunk = tokens[position: position + count * row]
        if len(chunk) == count * row:
            values = np.array(chunk, dtype=np.float64).reshape(count, row)
            if np.all(values[:, before] == items):
                table = {}
                for i, (name, _, kind) in enumerate(properties):
                    if i < before:
                        table[name] = values[:, i]
                    elif i == before:
                        table[name] = _list_values(values[:, before + 1: before + 1 + items],
                                                   kind, name)
                    else:
                        table[name] = values[:, i + items]
                return table, position + count * row
    # General path: rows of different lengths (mixed polygons), read one by one.
    table = {name: [] for name, _, _ in properties}
    for row_number in range(count):
        for name, count_type, kind in properties:
            if position >= len(tokens):
                raise _truncated(element, row_number)
            if count_type:
                items = int(tokens[position])
                values = tokens[position + 1: position + 1 + items]
                if len(values) < items:
                    raise _truncated(element, row_number)
                table[name].append(_list_values(np.array(values, dtype=np.float64), kind, name))
                position += 1 + items
            else:
                table[name].append(float(tokens[position]))
                position += 1
    return table, position


def _read_ply_binary(body: bytes, elements, order: str):
    position, tables = 0, {}
    for element in elements:
        properties, count = element["properties"], element["count"]
        list_at = [i for i, (_, count_type, _) in enumerate(properties) if count_type]
        if not list_at:
            dtype = np.dtype([(name, order + kind) for name, _, kind in properties])
            needed = count * dtype.itemsize
            if position + needed > len(body):
                raise _truncated(element, (len(body) - position) // max(dtype.itemsize, 1))
            values = np.frombuffer(body, dtype=dtype, count=count, offset=position)
            position += needed
            tables[element["name"]] = {name: values[name] for name, _, _ in properties}
            continue
        table, position = _read_binary_list_element(body, position, element, order)
        tables[element["name"]] = table
    return tables, position


def _list_values(values: np.ndarray, kind: str, name: str) -> np.ndarray:
    """A list property's values: integers must be integers (a face index of 0.5 is an
    error, not vertex 0); float lists (texture coordinates) stay floats."""
    if np.dtype(kind).kind in "iu":
        if not np.all(values == np.round(values)):
            bad = values[values != np.round(values)].ravel()[0]
            raise MeshReadError(f"{name} holds {bad:g}, which is not an integer")
        return values.astype(np.int64)
    return values


def _read_binary_list_element(body, position, element, order):
    properties, count = element["properties"], element["count"]
    if count == 0:
        return {name: [] for name, _, _ in properties}, position
    # Fast path: read the first row's list length and assume every row has it.
    prefix = 0
    for _, count_type, kind in properties:
        if count_type:
            break
        prefix += np.dtype(kind).itemsize
    first_list = next(p for p in properties if p[1])
    if position + prefix + np.dtype(first_list[1]).itemsize > len(body):
        raise _truncated(element, 0)
    items = int(np.frombuffer(body, order + first_list[1], 1, position + prefix)[0])
    fields = []
    for name, count_type, kind in properties:
        if count_type:
            fields.append((name + "/count", order + count_type))
            fields.append((name, order + kind, (items,)))
        else:
            fields.append((name, order + kind))
    dtype = np.dtype(fields)
    if position + count * dtype.itemsize <= len(body):
        values = np.frombuffer(body, dtype=dtype, count=count, offset=position)
        if all(np.all(values[name + "/count"] == items) for name, c, _ in properties if c):
            table = {name: values[name] for name, _, _ in properties}
            return table, position + count * dtype.itemsize
    # General path: rows of different lengths, read one by one.
    table = {name: [] for name, _, _ in properties}
    for row_number in range(count):
        for name, count_type, kind in properties:
            size = np.dtype(count_type or kind).itemsize
            if position + size > len(body):
                raise _truncated(element, row_number)
            value = np.frombuffer(body, order + (count_type or kind), 1, position)[0]
            position += size
            if count_type:
                item_size = np.dtype(kind).itemsize
                if position + int(value) * item_size > len(body):
                    raise _truncated(element, row_number)
                table[name].append(np.frombuffer(body, order + kind, int(value), position))
                position += int(value) * item_size
            else:
                table[name].append(value)
    return table, position


def _truncated(element, rows_read: int) -> MeshReadError:
    return MeshReadError(
        f"file is truncated: it ends after {rows_read} of {element['count']} "
        f"{element['name']} records"
    )


# --- OBJ, OFF, STL ---------------------------------------------------------------------------

def _read_obj(data: bytes, round_to_declared: bool):
    vertices, normals, polygons, corner_normals = [], [], [], []
    for number, line in enumerate(data.decode("utf-8", errors="replace").splitlines(), 1):
        words = line.split()
        if not words:
            continue
        if words[0] == "v":
            vertices.append([float(w) for w in words[1:4]])
        elif words[0] == "vn":
            normals.append([float(w) for w in words[1:4]])
        elif words[0] == "f":
            corners = [corner.split("/") for corner in words[1:]]
            polygons.append([_obj_index(c[0], len(vertices), number) for c in corners])
            corner_normals.append(
                [_obj_index(c[2], len(normals), number) if len(c) > 2 and c[2] else -1
                 for c in corners]
            )
    vertices = np.array(vertices, dtype=np.float64).reshape(-1, 3)
    # Only normals given one per vertex, in vertex order, are vertex normals.
    stored = None
    if len(normals) == len(vertices) and polygons and all(
        corner == vertex for polygon, corners in zip(polygons, corner_normals, strict=True)
        for vertex, corner in zip(polygon, corners, strict=True)
    ):
        stored = np.array(normals, dtype=np.float64)
    return vertices, polygons, stored


def _obj_index(token: str, count: int, line: int) -> int:
    """An OBJ index (1-based, or negative: relative to the end of the list so far) as a
    0-based index; out-of-range indices are reported as written."""
    index = int(token)
    if index == 0:
        raise MeshReadError(f"line {line}: index 0 (OBJ indices start at 1)")
    if index > count or index < -count:
        raise MeshReadError(f"line {line}: index {index} but only {count} defined so far")
    return index - 1 if index > 0 else count + index


def _read_off(data: bytes, round_to_declared: bool):
    lines = []
    for line in data.decode("utf-8", errors="replace").splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            lines.append(line)
    if not lines or not lines[0].split()[0].endswith("OFF"):
        raise MeshReadError("not an OFF file (no OFF keyword)")
    keyword, *rest = lines[0].split()
    has_normals = "N" in keyword
    counts_line = rest if rest else lines[1].split()
    body = lines[1:] if rest else lines[2:]
    n_vertices, n_faces = int(counts_line[0]), int(counts_line[1])
    if len(body) < n_vertices + n_faces:
        raise MeshReadError(
            f"file is truncated: it has {len(body)} data lines for {n_vertices} vertices "
            f"and {n_faces} faces"
        )
    table = np.array([line.split()[: 6 if has_normals else 3] for line in body[:n_vertices]],
                     dtype=np.float64).reshape(n_vertices, -1)
    polygons = []
    for line in body[n_vertices: n_vertices + n_faces]:
        words = line.split()
        corners = int(words[0])
        polygons.append([int(w) for w in words[1: 1 + corners]])
    normals = table[:, 3:6] if has_normals else None
    return table[:, :3], polygons, normals


def _looks_like_text(data: bytes) -> bool:
    """ASCII STL is text; a binary STL may still begin with 'solid' in its header."""
    return b"\x00" not in data[:4096] and b"facet" in data[:4096]


def _read_stl(data: bytes, round_to_declared: bool):
    is_binary = len(data) >= 84 and len(data) == 84 + 50 * int(
        np.frombuffer(data, "<u4", 1, 80)[0]
    )
    if is_binary:
        record = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
        triangles = np.frombuffer(data, dtype=record, offset=84)["corners"].astype(np.float64)
    elif data.lstrip().startswith(b"solid") and _looks_like_text(data):
        numbers = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        triangles = np.array(numbers, dtype=np.float64).reshape(-1, 3, 3)
    elif len(data) >= 84:
        declared = int(np.frombuffer(data, "<u4", 1, 80)[0])
        raise MeshReadError(f"binary STL of {len(data)} bytes, but its header declares "
                            f"{declared} triangles ({84 + 50 * declared} bytes): truncated "
                            "or padded")
    else:
        raise MeshReadError("neither binary STL (size does not match its triangle count) "
                            "nor ascii STL (no 'solid' keyword)")
    # STL stores each triangle's corners separately; shared corners are merged exactly.
    corners = triangles.reshape(-1, 3)
    unique, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return unique[order], rank[inverse.reshape(-1)].reshape(-1, 3), None
