"""Enamel thickness from paired surfaces: doolkit 1.42's `oedist(oes, edj)`, the distance
from each vertex of the outer enamel surface (OES) to the enamel-dentine junction (EDJ),
averaged on each face over its three corners.

doolkit takes the distances from Morpho's `meshDist(oes, edj, sign = FALSE)`:

- by default the distance to the closest point of the EDJ (Rvcg's `vcgClostKD`, which
  looks for it among the 50 faces whose centres lie nearest, in single precision; dnekit
  finds the closest point of the whole surface, in double precision, with libigl's AABB
  tree, so the two agree wherever that closest face is among Rvcg's 50, to single
  precision);
- with `ray`, the distance along each OES vertex's normal (both ways, the nearer hit,
  Rvcg's `vcgRaySearch` with `mindist`), a vertex whose ray meets the EDJ nowhere within
  50 units (Morpho's `raytol`) taking its closest-point distance.

The vertex normals are Rvcg's (`dnekit.mesh.rvcg.vcg_vertex_normals`), as vcgImport leaves
them on the mesh doolkit reads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh

# Morpho's meshDist: a ray longer than this (in the mesh's units) counts as no hit.
RAY_TOLERANCE = 50.0


@dataclass(frozen=True, eq=False)
class Thickness:
    """Per-vertex distances of the OES (`vertex`), their mean over each face (`face`,
    doolkit's `oedist`), and each face's area (Rvcg's)."""

    vertex: np.ndarray
    face: np.ndarray
    face_area: np.ndarray

    @property
    def mean(self) -> float:
        """The plain mean over faces (of `oedist`'s vector)."""
        return float(self.face.mean())

    @property
    def median(self) -> float:
        return float(np.median(self.face))

    @property
    def maximum(self) -> float:
        return float(self.face.max())

    @property
    def weighted_area(self) -> float:
        """Sum of each face's thickness times its area: the enamel's volume under the
        surface, as the thickness map reads it (units^3)."""
        return float((self.face * self.face_area).sum())

    @property
    def area_weighted_mean(self) -> float:
        return self.weighted_area / float(self.face_area.sum())


def closest_distances(points: np.ndarray, surface: Mesh) -> np.ndarray:
    """The distance from each point to the closest point of `surface` (libigl's AABB)."""
    import igl

    squared, _, _ = igl.point_mesh_squared_distance(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(surface.vertices, dtype=np.float64),
        np.ascontiguousarray(surface.faces, dtype=np.int64),
    )
    return np.sqrt(squared)


def ray_distances(points: np.ndarray, normals: np.ndarray, surface: Mesh) -> np.ndarray:
    """The distance along each point's normal, either way, to the nearer hit on `surface`;
    NaN where neither way meets it within RAY_TOLERANCE."""
    import igl

    tree = igl.AABB()
    vertices = np.ascontiguousarray(surface.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(surface.faces, dtype=np.int64)
    tree.init(vertices, faces)
    origins = np.ascontiguousarray(points, dtype=np.float64)
    best = np.full(len(points), np.inf)
    for direction in (normals, -normals):
        direction = np.ascontiguousarray(direction, dtype=np.float64)
        hit, _, _ = tree.intersect_ray_first(vertices, faces, origins, direction)
        # libigl finds the face in single precision; the length along the ray to that
        # face's plane is taken again in double precision.
        found = hit >= 0
        corners = vertices[faces[hit[found]]]
        plane = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.einsum("ij,ij->i", plane, corners[:, 0] - origins[found]) / np.einsum(
                "ij,ij->i", plane, direction[found]
            )
        length = np.full(len(points), np.inf)
        length[found] = np.where(np.isfinite(t), np.abs(t), np.inf)
        best = np.minimum(best, length)
    return np.where(best < RAY_TOLERANCE, best, np.nan)


def thickness(oes: Mesh, edj: Mesh, ray: bool = False) -> Thickness:
    """doolkit's `oedist(oes, edj, ray)` with its vertex distances and summaries; a pair
    that cannot be one tooth's surfaces is refused first (`check_pair`).

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(4)
    >>> lifted = V + [0.0, 0.0, 0.25]
    >>> result = thickness(Mesh(lifted, F), Mesh(V, F))
    >>> round(result.mean, 12), round(result.maximum, 12)
    (0.25, 0.25)
    """
    from ..mesh.rvcg import vcg_face_areas, vcg_vertex_normals

    for mesh, what in ((oes, "outer enamel surface"), (edj, "enamel-dentine junction")):
        if len(mesh.faces) == 0:
            raise MeshError(f"the {what} has no faces", mesh.path)
        if not np.isfinite(mesh.vertices).all():
            raise MeshError(f"the {what} has coordinates that are not finite", mesh.path)
    check_pair(oes, edj)
    distances = closest_distances(oes.vertices, edj)
    if ray:
        # Rvcg's normals, made unit length in double precision: the rays' t are lengths.
        normals = vcg_vertex_normals(oes.vertices, oes.faces)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = normals / np.where(length > 0, length, 1.0)
        along = ray_distances(oes.vertices, normals, edj)
        distances = np.where(np.isnan(along), distances, along)
    face = distances[oes.faces].mean(axis=1)
    return Thickness(distances, face, vcg_face_areas(oes.vertices, oes.faces))


def check_pair(oes: Mesh, edj: Mesh) -> None:
    """Refuse a pair that cannot be one tooth's surfaces: surfaces further apart than they
    are large (in another frame or other units; an enamel-dentine junction lies within a
    crown's size of its outer surface, a flat one just below it)."""
    low = np.maximum(oes.vertices.min(axis=0), edj.vertices.min(axis=0))
    high = np.minimum(oes.vertices.max(axis=0), edj.vertices.max(axis=0))
    gap = float(np.linalg.norm(np.maximum(low - high, 0.0)))
    size = max(float(np.linalg.norm(np.ptp(m.vertices, axis=0))) for m in (oes, edj))
    if gap > size:
        raise ParameterError(
            f"{oes.name} and {edj.name} do not overlap (their bounding boxes are {gap:.4g} "
            f"apart, further than either is large, {size:.4g}): an outer enamel surface and "
            "its enamel-dentine junction share one frame and units"
        )
