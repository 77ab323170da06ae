"""Decimation to a number of triangles: MeshLab's quadric edge collapse, fast-simplification's,
and the two staged (fast, then quadric) for raw scans."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..presets import (
    DECIMATION_METHODS,
    STAGED_INTERMEDIATE_FACTOR,
    check_choice,
)
from .meshlab import apply_filter, mesh_of, meshset_of


def decimate(
    mesh: Mesh, n_faces: int, method: str = "quadric", intermediate_factor: float | None = None
) -> Mesh:
    """Simplify a mesh to `n_faces` triangles.

    `quadric` is MeshLab's quadric edge collapse, preserving boundary, topology and
    normals, with optimal placement and planar simplification; `fast` is
    fast-simplification's quadric decimation; `staged` (for raw scans) is `fast` down to
    `intermediate_factor` times the target (default STAGED_INTERMEDIATE_FACTOR) and then
    `quadric` to the target, or `quadric` alone where the mesh is not that much larger.

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> decimate(Mesh(*icosphere(4)), 1000).n_faces
    1000
    """
    check_choice("decimation method", method, DECIMATION_METHODS)
    if not 4 <= n_faces < mesh.n_faces:
        raise ParameterError(
            f"{mesh.name}: target of {n_faces} faces must be at least 4 and "
            f"below the current {mesh.n_faces}"
        )
    if method == "staged":
        factor = STAGED_INTERMEDIATE_FACTOR if intermediate_factor is None else intermediate_factor
        if not (factor > 1 and math.isfinite(factor)):
            raise ParameterError(f"intermediate factor must be above 1, got {factor}")
        intermediate = int(round(factor * n_faces))
        if mesh.n_faces > intermediate:
            # The border kept as MeshLab's quadric keeps it (preserveboundary below).
            mesh = _fast_simplification(mesh, intermediate, preserve_border=True)
        return decimate(mesh, n_faces, "quadric") if mesh.n_faces > n_faces else mesh
    if method == "fast":
        return _fast_simplification(mesh, n_faces)
    meshset = meshset_of(mesh)
    apply_filter(
        meshset,
        mesh,
        "meshing_decimation_quadric_edge_collapse",
        targetfacenum=n_faces,
        preserveboundary=True,
        boundaryweight=1.0,
        preservenormal=True,
        preservetopology=True,
        optimalplacement=True,
        planarquadric=True,
        autoclean=True,
    )
    apply_filter(meshset, mesh, "meshing_remove_unreferenced_vertices")
    return mesh_of(meshset, mesh)


def preparation_method(n_faces: int, staged_above_faces: int | None) -> str:
    """The decimation the workflow's prepare rule uses for a specimen of `n_faces` faces
    (config `prepare.staged_above_faces`; None: the quadric alone, as in the paper).

    Examples
    --------
    >>> preparation_method(2_000_000, 500_000), preparation_method(60_000, 500_000)
    ('staged', 'quadric')
    >>> preparation_method(2_000_000, None)
    'quadric'
    """
    if staged_above_faces is not None and n_faces > staged_above_faces:
        return "staged"
    return "quadric"


# fast-simplification's own default aggressiveness (lower is slower; bench_staged.py --agg
# measures whether it brings the staged decimation closer to the quadric's).
FAST_SIMPLIFICATION_AGG = 7.0


def _fast_simplification(
    mesh: Mesh, n_faces: int, preserve_border: bool = False, agg: float = FAST_SIMPLIFICATION_AGG
) -> Mesh:
    """fast-simplification's decimation, `agg` its aggressiveness."""
    import fast_simplification

    # fast-simplification works in float32: vertices are taken about their centre, so the
    # rounding is that of the mesh's size, not of its position.
    centre = (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0)) / 2
    vertices, faces = fast_simplification.simplify(
        (mesh.vertices - centre).astype(np.float32),
        mesh.faces.astype(np.int32),
        target_reduction=1 - n_faces / mesh.n_faces,
        preserve_border=preserve_border,
        agg=agg,
    )
    return Mesh(vertices.astype(np.float64) + centre, faces.astype(np.int64), None, mesh.path)
