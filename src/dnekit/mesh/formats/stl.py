"""STL, ascii and binary: corners shared by triangles are merged exactly."""

from __future__ import annotations

import re

import numpy as np

from ...errors import MeshReadError


def _looks_like_text(data: bytes) -> bool:
    """ASCII STL is text; a binary STL may still begin with 'solid' in its header."""
    return b"\x00" not in data[:4096] and b"facet" in data[:4096]


def read(data: bytes, round_to_declared: bool):
    is_binary = len(data) >= 84 and len(data) == 84 + 50 * int(np.frombuffer(data, "<u4", 1, 80)[0])
    if is_binary:
        record = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
        triangles = np.frombuffer(data, dtype=record, offset=84)["corners"].astype(np.float64)
    elif data.lstrip().startswith(b"solid") and _looks_like_text(data):
        numbers = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        triangles = np.array(numbers, dtype=np.float64).reshape(-1, 3, 3)
    elif len(data) >= 84:
        declared = int(np.frombuffer(data, "<u4", 1, 80)[0])
        raise MeshReadError(
            f"binary STL of {len(data)} bytes, but its header declares "
            f"{declared} triangles ({84 + 50 * declared} bytes): truncated "
            "or padded"
        )
    else:
        raise MeshReadError(
            "neither binary STL (size does not match its triangle count) "
            "nor ascii STL (no 'solid' keyword)"
        )
    # STL stores each triangle's corners separately; shared corners are merged exactly.
    corners = triangles.reshape(-1, 3)
    unique, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return unique[order], rank[inverse.reshape(-1)].reshape(-1, 3), None


def size_problem(head: bytes, size: int) -> str | None:
    """Why a file of `size` bytes can be neither a binary STL (its size must be 84 bytes and
    50 a triangle) nor an ascii one, from its first bytes, or None."""
    if head.lstrip().startswith(b"solid") and _looks_like_text(head):
        return None
    if size >= 84:
        declared = int(np.frombuffer(head, "<u4", 1, 80)[0])
        if size != 84 + 50 * declared:
            return (
                f"binary STL of {size:,} bytes, but its header declares {declared:,} "
                f"triangles ({84 + 50 * declared:,} bytes): truncated or padded"
            )
    return None
