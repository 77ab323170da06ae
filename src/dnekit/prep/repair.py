"""Repairing what can be repaired in a mesh's connectivity (`dnekit prep repair`).

In this order, so that each step sees a mesh the previous ones made clean:

1. duplicate faces (the same three corners in any order; the first is kept) and degenerate
   faces (zero area, a repeated corner among them) removed;
2. faces wound against their sheet turned back (`dnekit.mesh.topology.coherent_orientation`,
   each sheet keeping the winding most of its faces have); a surface that cannot be
   oriented (a Möbius strip) is refused, since no winding of it is right;
3. non-manifold edges split, each sheet getting its own copy of the edge's vertices, then
   non-manifold vertices split, each fan getting its own copy: MeshLab's filters, which
   keep every face;
4. unreferenced vertices removed.

Vertices and faces keep their order (new copies of split vertices come last), so a mesh
whose damage was only flipped or repeated faces comes back as the mesh before the damage,
and its metrics with it (tested).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..errors import MeshError
from ..mesh.core import Mesh
from ..mesh.geometry import face_cross_products, first_occurrences
from ..mesh.topology import NOT_ORIENTABLE, coherent_orientation, non_manifold_vertices, topology


@dataclass(frozen=True)
class RepairReport:
    """What `repair` changed, each count in the order of the steps."""

    duplicate_faces: int
    degenerate_faces: int
    turned_faces: int
    split_edges: int
    split_vertices: int
    added_vertices: int
    unreferenced_vertices: int

    def changes(self) -> list[str]:
        """One phrase per change made, for the command's report (empty: nothing to do)."""
        words = {
            "duplicate_faces": ("duplicate face removed", "duplicate faces removed"),
            "degenerate_faces": ("degenerate face removed", "degenerate faces removed"),
            "turned_faces": ("flipped face turned back", "flipped faces turned back"),
            "split_edges": ("non-manifold edge split", "non-manifold edges split"),
            "split_vertices": ("non-manifold vertex split", "non-manifold vertices split"),
            "added_vertices": ("vertex added by the splits", "vertices added by the splits"),
            "unreferenced_vertices": (
                "unreferenced vertex removed",
                "unreferenced vertices removed",
            ),
        }
        phrases = []
        for field in fields(self):
            count = getattr(self, field.name)
            if count:
                one, many = words[field.name]
                phrases.append(f"{count:,} {one if count == 1 else many}")
        return phrases


def _meshset(vertices: np.ndarray, faces: np.ndarray):
    import pymeshlab

    meshset = pymeshlab.MeshSet()
    meshset.add_mesh(
        pymeshlab.Mesh(
            vertex_matrix=np.ascontiguousarray(vertices, dtype=np.float64),
            face_matrix=np.ascontiguousarray(faces, dtype=np.int32),
        )
    )
    return meshset


def _arrays(meshset) -> tuple[np.ndarray, np.ndarray]:
    current = meshset.current_mesh()
    return (
        np.asarray(current.vertex_matrix(), dtype=np.float64),
        np.asarray(current.face_matrix(), dtype=np.int64),
    )


def repair(mesh: Mesh) -> tuple[Mesh, RepairReport]:
    """The mesh with its connectivity repaired (see the module's text), and what changed.

    Raises
    ------
    MeshError
        When the surface cannot be oriented.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)
    >>> damaged = np.vstack([F, F[:2]])          # two faces repeated
    >>> damaged[::4] = damaged[::4, ::-1]        # and some flipped
    >>> repaired, report = repair(Mesh(V, damaged))
    >>> bool((repaired.faces == F).all()), report.changes()
    (True, ['2 duplicate faces removed', '5 flipped faces turned back'])
    """
    vertices, faces = mesh.vertices, mesh.faces
    n_vertices, n_faces = len(vertices), len(faces)
    # The first of each set of repeated faces is kept, in order (MeshLab's filter keeps
    # another one and reorders the faces).
    first, _ = first_occurrences(np.sort(faces, axis=1))
    faces = faces[np.sort(first)]
    after_duplicates = len(faces)
    faces = faces[np.abs(face_cross_products(vertices, faces)).sum(axis=1) > 0]
    removed_degenerate = after_duplicates - len(faces)

    referenced = len(np.unique(faces))
    turn, orientable = coherent_orientation(faces)
    if not orientable:
        raise MeshError(NOT_ORIENTABLE, mesh.path)
    faces = faces.copy()
    faces[turn] = faces[turn][:, ::-1]

    split_edges = topology(faces).non_manifold_edges
    # Counted before MeshLab's edge split, which splits such fans elsewhere too.
    fans = non_manifold_vertices(faces)
    meshset = _meshset(vertices, faces)
    if split_edges:
        meshset.apply_filter("meshing_repair_non_manifold_edges", method="Split Vertices")
    vertices, faces = _arrays(meshset)
    left_fans = non_manifold_vertices(faces)
    split_vertices = len(np.union1d(fans, left_fans))
    if len(left_fans):
        meshset.apply_filter("meshing_repair_non_manifold_vertices", vertdispratio=0.0)
        vertices, faces = _arrays(meshset)
    meshset.apply_filter("meshing_remove_unreferenced_vertices")
    vertices, faces = _arrays(meshset)
    left = topology(faces)
    if left.non_manifold_edges or left.non_manifold_vertices or left.inconsistent_edges:
        raise MeshError(
            f"repair left {left.non_manifold_edges} non-manifold edges, "
            f"{left.non_manifold_vertices} non-manifold vertices and "
            f"{left.inconsistent_edges} flipped faces: this mesh needs re-meshing",
            mesh.path,
        )
    report = RepairReport(
        duplicate_faces=n_faces - after_duplicates,
        degenerate_faces=removed_degenerate,
        turned_faces=int(turn.sum()),
        split_edges=split_edges,
        split_vertices=split_vertices,
        added_vertices=len(vertices) - referenced,
        unreferenced_vertices=n_vertices - referenced,
    )
    return Mesh(vertices, faces, None, mesh.path, mesh.n_triangulated), report
