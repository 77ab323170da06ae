"""OFF (Object File Format)."""

from __future__ import annotations

import numpy as np

from ..errors import MeshReadError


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
