"""OFF (Object File Format)."""

from __future__ import annotations

import numpy as np

from ...errors import MeshReadError


def read(data: bytes, round_to_declared: bool):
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
    table = np.array(
        [line.split()[: 6 if has_normals else 3] for line in body[:n_vertices]], dtype=np.float64
    ).reshape(n_vertices, -1)
    polygons = []
    for line in body[n_vertices : n_vertices + n_faces]:
        words = line.split()
        corners = int(words[0])
        polygons.append([int(w) for w in words[1 : 1 + corners]])
    normals = table[:, 3:6] if has_normals else None
    return table[:, :3], polygons, normals


def size_problem(head: bytes, size: int) -> str | None:
    """Why a file of `size` bytes cannot be the OFF its first bytes declare (far longer than
    its vertex and face counts allow: at most 16 values a vertex line, 65,535 corners and
    four colour values a face, 64 bytes a value), or None."""
    words = []
    for line in head[:65536].decode("utf-8", errors="replace").splitlines():
        words += line.split("#", 1)[0].split()
        if len(words) >= 3:
            break
    if not words or not words[0].endswith("OFF"):
        return None
    try:
        n_vertices, n_faces = int(words[1]), int(words[2])
    except (IndexError, ValueError):
        return None
    largest = 65536 + 64 * (16 * n_vertices + (1 + 65_535 + 4) * n_faces)
    if size > largest:
        return (
            f"the file is {size:,} bytes, more than its {n_vertices:,} vertices and "
            f"{n_faces:,} faces can take ({largest:,} bytes at most): padded or corrupt"
        )
    return None
