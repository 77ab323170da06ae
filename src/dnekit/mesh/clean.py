"""Mesh cleaning and normalization as the original ariaDNE code does them.

Order matters for exact agreement: (a) unreferenced vertices, (b) faces of exactly zero
area by the cross product, (c) one single pass removing every vertex held by at most one
face together with the faces that hold it. Vertices that pass (c) leaves in a single face
stay, as in the reference. Exact duplicate faces, which the reference would count twice,
are removed before (b) and counted.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import EmptyMeshError
from .connectivity import by_faces
from .core import Mesh
from .geometry import (
    connected_components,
    face_cross_products,
    first_occurrences,
    unit_area_frame,
    vertex_face_counts,
)


@dataclass(frozen=True)
class CleaningReport:
    """What cleaning removed, in the order it was removed."""

    n_unreferenced_vertices: int
    n_duplicate_faces: int
    n_zero_area_faces: int
    n_isolated_vertices: int
    n_isolated_faces: int
    n_components: int


@dataclass(frozen=True)
class CleanMesh:
    """A cleaned mesh in the unit-area frame, with the way back to the file's vertices.

    ``vertices`` are centred at their mean and scaled so that the total (Heron) area is 1:
    ``vertices = (original[vertex_index] - center) * scale``.
    """

    vertices: np.ndarray
    faces: np.ndarray
    vertex_index: np.ndarray
    center: np.ndarray
    scale: float
    report: CleaningReport
    path: str | None = None

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)


def clean_mesh(mesh: Mesh, warn_components: bool = True) -> CleanMesh:
    """Clean a mesh as the reference ariaDNE does, then centre it and scale it to area 1.

    Parameters
    ----------
    mesh : Mesh
    warn_components : bool
        Warn when the cleaned mesh has several connected components.

    Raises
    ------
    EmptyMeshError
        When nothing is left, or the remaining surface has no area.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2)
    >>> clean = clean_mesh(Mesh(np.vstack([V, [[5.0, 5, 5]]]), F))
    >>> clean.report.n_unreferenced_vertices, clean.report.n_isolated_vertices
    (1, 2)
    """
    vertices, faces = mesh.vertices, mesh.faces
    n_original = len(vertices)

    referenced = np.zeros(n_original, dtype=bool)
    referenced[faces.reshape(-1)] = True
    keep = np.flatnonzero(referenced)

    first = _first_of_each_face(faces)
    n_duplicate = len(faces) - len(first)
    faces = faces[first]

    cross = face_cross_products(vertices, faces)
    nonzero = 0.5 * np.linalg.norm(cross, axis=1) != 0
    n_zero_area = int((~nonzero).sum())
    faces = faces[nonzero]

    counts = vertex_face_counts(faces, n_original)
    isolated = (counts <= 1) & referenced
    face_has_isolated = isolated[faces].any(axis=1)
    faces = faces[~face_has_isolated]
    keep = keep[~isolated[keep]]
    if len(faces) == 0:
        raise EmptyMeshError("no faces are left after cleaning", mesh.path)

    new_index = np.full(n_original, -1, dtype=np.int64)
    new_index[keep] = np.arange(len(keep))
    faces = new_index[faces]
    vertices = vertices[keep]

    n_components, _ = connected_components(faces, len(vertices))
    if n_components > 1 and warn_components:
        warnings.warn(
            f"{mesh.name}: the mesh has {n_components} connected components; under geodesic "
            "distance each vertex sees only its own component",
            stacklevel=2,
        )

    center, scale = unit_area_frame(vertices, faces)
    if not np.isfinite(scale):
        raise EmptyMeshError("the cleaned surface has zero area", mesh.path)
    report = CleaningReport(
        n_unreferenced_vertices=int(n_original - referenced.sum()),
        n_duplicate_faces=int(n_duplicate),
        n_zero_area_faces=n_zero_area,
        n_isolated_vertices=int(isolated.sum()),
        n_isolated_faces=int(face_has_isolated.sum()),
        n_components=int(n_components),
    )
    return CleanMesh(
        (vertices - center) * scale, faces, keep, center, float(scale), report, mesh.path
    )


@by_faces
def _first_of_each_face(faces: np.ndarray) -> np.ndarray:
    """The faces that are not a repeat of an earlier one (the same corners in any order),
    in order."""
    first, _ = first_occurrences(np.sort(faces, axis=1))
    return np.sort(first)
