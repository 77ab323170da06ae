"""Re-meshing by correspondence: a donor's triangles carried onto a target surface.

The paper made new mesh representations of each tooth by taking the points and triangles of
every other tooth of its sample onto it through pairwise correspondence maps (Boyer et al.
2011). This module does the same with a simple, documented correspondence between two open
crowns:

1. each crown (a surface with the topology of a disk, its cervical margin the longest
   boundary loop) is mapped to the unit disk by a harmonic map (libigl), its boundary on
   the circle by arc length; a map that folds a triangle falls back to Tutte's uniform
   weights, which cannot fold;
2. the donor's disk is turned, and mirrored for mirror-image teeth, to the rotation that
   best matches the two surfaces: the one whose correspondence leaves the smallest misfit
   after an orthogonal Procrustes fit (rotation or reflection, scale, translation) of the
   donor's vertices to the target points they land on;
3. every donor vertex is located in the target's disk and placed on the target surface by
   barycentric interpolation (libigl's point location); a donor vertex that falls just
   outside the target's polygonal disk goes to the nearest point of it.

The result has the donor's connectivity and vertex count, every vertex on the target
surface, and triangles as uneven as the correspondence makes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from .errors import MeshError
from .geometry import (
    boundary_edges,
    connected_components,
    face_areas,
    face_cross_products,
    face_normals,
)
from .mesh import Mesh

# The coarse search over rotations of the donor's disk, then a finer one around the best.
COARSE_STEP_DEGREES = 5.0
FINE_STEP_DEGREES = 0.25
# Donor vertices used to score a rotation (evenly spaced in the donor's vertex order).
SCORING_VERTICES = 1500


@dataclass(frozen=True)
class Transfer:
    """A donor's triangulation carried onto a target.

    Attributes
    ----------
    mesh : the re-meshed target (donor faces, vertices on the target surface)
    angle_degrees, reflected : the turn (and mirror) of the donor's disk that was chosen
    misfit : the Procrustes misfit of that choice, 0 (perfect) .. 1
    n_folded_faces : transferred faces whose normal points against the target's surface
    n_snapped_vertices : interior donor vertices that fell outside the target's disk and were
        moved to its nearest point (the donor's rim always lands on the target's rim)
    """

    mesh: Mesh
    angle_degrees: float
    reflected: bool
    misfit: float
    n_folded_faces: int
    n_snapped_vertices: int


def _compact(mesh: Mesh, role: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces with faces of zero area (they have no angles for the harmonic
    map) and then unreferenced vertices dropped, checked to be one open piece."""
    faces = mesh.faces[np.linalg.norm(face_cross_products(mesh.vertices, mesh.faces),
                                      axis=1) > 0]
    if len(faces) == 0:
        raise MeshError(f"the {role} mesh has no faces of non-zero area", mesh.path)
    used = np.unique(faces)
    index = np.full(mesh.n_vertices, -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    vertices, faces = mesh.vertices[used], index[faces]
    n_components, _ = connected_components(faces, len(vertices))
    if n_components > 1:
        raise MeshError(f"correspondence re-meshing needs one connected surface; the {role} "
                        f"mesh has {n_components} components", mesh.path)
    if len(boundary_edges(faces)) == 0:
        raise MeshError(f"correspondence re-meshing needs an open crown with a boundary "
                        f"(the cervical margin); the {role} mesh is a closed surface", mesh.path)
    return vertices, faces


def _signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (uv[faces[:, k]] for k in range(3))
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                  - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _tutte(vertices, faces, boundary, circle) -> np.ndarray:
    """Tutte's embedding: every interior vertex at the mean of its neighbours."""
    n = len(vertices)
    pairs = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    adjacency = sp.coo_matrix((np.ones(2 * len(pairs)),
                               (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]])),
                              shape=(n, n)).tocsr()
    adjacency.data[:] = 1.0
    laplacian = sp.diags(np.asarray(adjacency.sum(axis=1)).ravel()) - adjacency
    interior = np.setdiff1d(np.arange(n), boundary)
    uv = np.zeros((n, 2))
    uv[boundary] = circle
    rhs = -laplacian[interior][:, boundary] @ circle
    uv[interior] = spsolve(laplacian[interior][:, interior].tocsc(), rhs).reshape(-1, 2)
    return uv


def disk_map(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Harmonic map of a disk-like surface to the unit disk, (n, 2).

    The longest boundary loop goes to the unit circle (by arc length); other loops (small
    holes) stay free. Where the cotangent-weighted map folds a triangle, Tutte's uniform
    weights are used instead.

    Examples
    --------
    >>> from dnekit.shapes import grid
    >>> V, F = grid(4)
    >>> uv = disk_map(V, F)
    >>> bool(np.abs(np.linalg.norm(uv, axis=1)).max() <= 1 + 1e-12)
    True
    """
    import igl

    boundary = igl.boundary_loop(np.ascontiguousarray(faces, dtype=np.int64))
    circle = igl.map_vertices_to_circle(np.asfortranarray(vertices),
                                        np.ascontiguousarray(boundary, dtype=np.int32))
    circle = np.ascontiguousarray(circle)
    uv = igl.harmonic(np.ascontiguousarray(vertices), np.ascontiguousarray(faces, np.int64),
                      boundary, circle, 1)
    areas = _signed_areas(uv, faces)
    if not (np.all(areas > 0) or np.all(areas < 0)):
        uv = _tutte(vertices, faces, boundary, circle)
    return np.ascontiguousarray(uv)


class _DiskLocator:
    """Point location in a target's disk map (libigl's AABB tree, built once)."""

    def __init__(self, uv: np.ndarray, faces: np.ndarray):
        import igl

        self.flat = np.ascontiguousarray(np.column_stack([uv, np.zeros(len(uv))]))
        self.faces = np.ascontiguousarray(faces, dtype=np.int64)
        self.tree = igl.AABB()
        self.tree.init(self.flat, self.faces)

    def __call__(self, points_uv: np.ndarray):
        """For each 2-D point: the face it lies in (or nearest to), its barycentric
        coordinates there, and whether it lay outside the disk."""
        import igl

        queries = np.ascontiguousarray(np.column_stack([points_uv, np.zeros(len(points_uv))]))
        squared, face, closest = self.tree.squared_distance(self.flat, self.faces, queries)
        corners = [np.ascontiguousarray(self.flat[self.faces[face, k]]) for k in range(3)]
        weights = igl.barycentric_coordinates(np.ascontiguousarray(closest), *corners)
        weights = np.clip(weights, 0.0, None)
        weights /= weights.sum(axis=1, keepdims=True)
        return face, weights, squared > 1e-24


def _turned(uv: np.ndarray, degrees: float, reflected: bool) -> np.ndarray:
    u = uv[:, 0]
    v = -uv[:, 1] if reflected else uv[:, 1]
    turn = np.radians(degrees)
    return np.column_stack([u * np.cos(turn) - v * np.sin(turn),
                            u * np.sin(turn) + v * np.cos(turn)])


def _unit_frame(points: np.ndarray, reference_area: float) -> np.ndarray:
    return (points - points.mean(axis=0)) / np.sqrt(reference_area)


def _misfit(source: np.ndarray, target: np.ndarray) -> float:
    """Orthogonal Procrustes misfit (rotation or reflection, scale, translation), 0..1."""
    x = source - source.mean(axis=0)
    y = target - target.mean(axis=0)
    singular = np.linalg.svd(x.T @ y, compute_uv=False)
    return float(1 - singular.sum() ** 2 / ((x * x).sum() * (y * y).sum()))


def transfer(donor: Mesh, target: Mesh) -> Transfer:
    """Carry the donor's triangulation onto the target's surface (see the module text).

    Raises
    ------
    MeshError
        When either mesh is closed or has several components.

    Examples
    --------
    >>> from dnekit.shapes import grid
    >>> V, F = grid(6); V[:, 2] = 0.2 * np.sin(3 * V[:, 0])
    >>> W, G = grid(5); W[:, 2] = 0.2 * np.sin(3 * W[:, 0])
    >>> moved = transfer(Mesh(W, G), Mesh(V, F))
    >>> moved.mesh.n_faces == len(G), moved.n_folded_faces
    (True, 0)
    """
    donor_vertices, donor_faces = _compact(donor, "donor")
    target_vertices, target_faces = _compact(target, "target")
    donor_uv = disk_map(donor_vertices, donor_faces)
    target_uv = disk_map(target_vertices, target_faces)

    donor_unit = _unit_frame(donor_vertices, face_areas(donor_vertices, donor_faces).sum())
    target_unit = _unit_frame(target_vertices, face_areas(target_vertices, target_faces).sum())
    sample = np.unique(np.linspace(0, len(donor_vertices) - 1,
                                   min(SCORING_VERTICES, len(donor_vertices))).astype(np.int64))

    locate = _DiskLocator(target_uv, target_faces)

    def score(degrees: float, reflected: bool) -> float:
        face, weights, _ = locate(_turned(donor_uv[sample], degrees, reflected))
        landed = np.einsum("ij,ijk->ik", weights, target_unit[target_faces[face]])
        return _misfit(donor_unit[sample], landed)

    candidates = [(score(angle, reflected), angle, reflected) for reflected in (False, True)
                  for angle in np.arange(0.0, 360.0, COARSE_STEP_DEGREES)]
    _, best_angle, reflected = min(candidates)
    fine = np.arange(best_angle - COARSE_STEP_DEGREES, best_angle + COARSE_STEP_DEGREES
                     + FINE_STEP_DEGREES / 2, FINE_STEP_DEGREES)
    misfit, angle = min((score(a, reflected), float(a % 360)) for a in fine)

    face, weights, outside = locate(_turned(donor_uv, angle, reflected))
    vertices = np.einsum("ij,ijk->ik", weights, target_vertices[target_faces[face]])
    # The donor's rim lies on the circle, just outside the target's inscribed polygon:
    # only interior donor vertices that land outside are worth counting.
    on_rim = np.zeros(len(donor_vertices), dtype=bool)
    on_rim[boundary_edges(donor_faces).reshape(-1)] = True
    # Keep the target's winding: mirroring the disk, or disks of opposite orientation,
    # reverse the donor's triangles as they land.
    donor_orientation = np.sign(_signed_areas(_turned(donor_uv, angle, reflected),
                                              donor_faces).sum())
    target_orientation = np.sign(_signed_areas(target_uv, target_faces).sum())
    faces = donor_faces if donor_orientation == target_orientation else donor_faces[:, ::-1]
    faces = np.ascontiguousarray(faces)

    # A transferred face is folded when it faces against the target triangle under its
    # centre.
    centre_uv = _turned(donor_uv, angle, reflected)[donor_faces].mean(axis=1)
    under, _, _ = locate(centre_uv)
    facing = (face_normals(vertices, faces)
              * face_normals(target_vertices, target_faces)[under]).sum(axis=1)
    return Transfer(mesh=Mesh(vertices, faces, None, target.path), angle_degrees=angle,
                    reflected=bool(reflected), misfit=misfit,
                    n_folded_faces=int((facing < 0).sum()),
                    n_snapped_vertices=int((outside & ~on_rim).sum()))
