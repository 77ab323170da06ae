"""Wavefront OBJ: vertices and faces (texture and normal indices ignored)."""

from __future__ import annotations

import numpy as np

from ...errors import MeshReadError


def read(data: bytes, round_to_declared: bool):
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
                [
                    _obj_index(c[2], len(normals), number) if len(c) > 2 and c[2] else -1
                    for c in corners
                ]
            )
    vertices = np.array(vertices, dtype=np.float64).reshape(-1, 3)
    # Only normals given one per vertex, in vertex order, are vertex normals.
    stored = None
    if (
        len(normals) == len(vertices)
        and polygons
        and all(
            corner == vertex
            for polygon, corners in zip(polygons, corner_normals, strict=True)
            for vertex, corner in zip(polygon, corners, strict=True)
        )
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
