"""PLY, ascii and binary (either byte order): the reader, and the writer of dnekit's own
binary little-endian files with float64 coordinates."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ...errors import MeshReadError
from ...writing import write_atomically
from ..core import Mesh

_PLY_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
}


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


def read(data: bytes, round_to_declared: bool):
    data = data.removeprefix(b"\xef\xbb\xbf")  # a UTF-8 byte-order mark
    file_format, elements, body_start = _parse_ply_header(data)
    if file_format == "ascii":
        tables = _read_ply_ascii(data[body_start:], elements)
    else:
        order = "<" if file_format == "binary_little_endian" else ">"
        tables, used = _read_ply_binary(data[body_start:], elements, order)
        if data[body_start + used :].strip():
            raise MeshReadError(
                f"the file holds {len(data) - body_start - used} bytes more "
                "than its header declares (element counts too small?)"
            )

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
            chunk = tokens[position : position + count * width]
            if len(chunk) < count * width:
                raise _truncated(element, len(chunk) // max(width, 1))
            values = np.array(chunk, dtype=np.float64).reshape(count, width)
            position += count * width
            tables[element["name"]] = {
                name: values[:, i] for i, (name, _, _) in enumerate(properties)
            }
            continue
        table, position = _read_ascii_list_element(tokens, position, element, list_at)
        tables[element["name"]] = table
    if position < len(tokens):
        raise MeshReadError(
            f"the file holds {len(tokens) - position} values more than its "
            "header declares (element counts too small?)"
        )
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
        chunk = tokens[position : position + count * row]
        if len(chunk) == count * row:
            values = np.array(chunk, dtype=np.float64).reshape(count, row)
            if np.all(values[:, before] == items):
                table = {}
                for i, (name, _, kind) in enumerate(properties):
                    if i < before:
                        table[name] = values[:, i]
                    elif i == before:
                        table[name] = _list_values(
                            values[:, before + 1 : before + 1 + items], kind, name
                        )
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
                values = tokens[position + 1 : position + 1 + items]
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


def write(path, mesh: Mesh) -> None:
    """Write a binary little-endian PLY with float64 coordinates, atomically.

    The file appears complete or not at all: it is written to a temporary file beside the
    target and renamed.
    """
    write_atomically(Path(path), encode(mesh))


def encode(mesh: Mesh) -> bytes:
    """The bytes of the binary little-endian PLY that `write` writes."""
    vertices = np.ascontiguousarray(mesh.vertices, dtype="<f8")
    has_normals = mesh.normals is not None
    header = [
        "ply",
        "format binary_little_endian 1.0",
        "comment written by dnekit",
        f"element vertex {len(vertices)}",
        "property double x",
        "property double y",
        "property double z",
    ]
    columns = [vertices]
    if has_normals:
        header += ["property double nx", "property double ny", "property double nz"]
        columns.append(np.asarray(mesh.normals, dtype="<f8"))
    header += [
        f"element face {mesh.n_faces}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    vertex_block = np.ascontiguousarray(np.hstack(columns), dtype="<f8")
    face_block = np.empty(mesh.n_faces, dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face_block["n"] = 3
    face_block["v"] = mesh.faces
    return (
        ("\n".join(header) + "\n").encode("ascii") + vertex_block.tobytes() + face_block.tobytes()
    )


# What a header allows a file's size to be, checked before the body is read: a list may
# hold at most this many entries (a face of 65,535 corners), an ascii value at most this
# many bytes with its separator.
MAX_LIST_LENGTH = 65_535
ASCII_VALUE_BYTES = 64


def size_problem(head: bytes, size: int) -> str | None:
    """Why a file of `size` bytes cannot be the PLY its first bytes `head` declare (longer
    than every element the header declares can take), or None."""
    head = head.removeprefix(b"\xef\xbb\xbf")
    if not head.startswith(b"ply"):
        return None  # the reader says what is wrong
    try:
        file_format, elements, body_start = _parse_ply_header(head)
    except MeshReadError:
        if len(head) < size:  # the header runs past the first bytes: no PLY header does
            return f"PLY header has no end_header line in its first {len(head):,} bytes"
        return None
    largest = body_start + 4096  # slack for trailing blank lines
    for element in elements:
        row = 0
        for _, count_type, value_type in element["properties"]:
            if count_type is None:
                row += (
                    ASCII_VALUE_BYTES if file_format == "ascii" else np.dtype(value_type).itemsize
                )
                continue
            counts = np.iinfo(np.dtype(count_type))
            entries = min(int(counts.max), MAX_LIST_LENGTH)
            if file_format == "ascii":
                row += (1 + entries) * ASCII_VALUE_BYTES
            else:
                row += np.dtype(count_type).itemsize + entries * np.dtype(value_type).itemsize
        largest += element["count"] * row
    if size > largest:
        declared = ", ".join(f"{e['count']:,} {e['name']}" for e in elements)
        return (
            f"the file is {size:,} bytes, more than the {declared} its header declares "
            f"can take ({largest:,} bytes at most): padded or corrupt"
        )
    return None
