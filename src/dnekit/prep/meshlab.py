"""MeshLab's filters through pymeshlab, for every preparation step that uses one: a
filter that fails raises `PrepError` naming the filter, the mesh and MeshLab's message."""

from __future__ import annotations

import numpy as np

from ..errors import MeshError
from ..mesh.core import Mesh


class PrepError(MeshError):
    """A MeshLab filter failed or gave an unusable result."""


def meshset_of(mesh: Mesh):
    import pymeshlab

    meshset = pymeshlab.MeshSet()
    meshset.add_mesh(
        pymeshlab.Mesh(
            vertex_matrix=np.ascontiguousarray(mesh.vertices),
            face_matrix=np.ascontiguousarray(mesh.faces, dtype=np.int32),
        )
    )
    return meshset


def apply_filter(meshset, mesh: Mesh, filter_name: str, **parameters) -> None:
    import pymeshlab

    try:
        meshset.apply_filter(filter_name, **parameters)
    except pymeshlab.PyMeshLabException as error:
        raise PrepError(f"MeshLab filter {filter_name} failed: {error}", mesh.path) from None


def mesh_of(meshset, like: Mesh) -> Mesh:
    current = meshset.current_mesh()
    return Mesh(
        current.vertex_matrix().astype(np.float64),
        current.face_matrix().astype(np.int64),
        None,
        like.path,
    )
