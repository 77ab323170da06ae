"""Orienting a crown for RFI and OPCR by its cervical margin.

RFI and OPCR are measured on the projection onto XY with the crown towards +Z, so a tooth
scanned in any other pose gives wrong values. `cervix_orientation` finds the pose from the
tooth itself: the plane fitted (least squares) to the cervical margin, the longest boundary
loop, with its normal pointing to the side the crown lies on, becomes the XY plane facing
+Z; the margin's long axis in that plane becomes X (its sign set by the skew of the margin
along it), so that the result does not depend on how the input was turned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..numerics.eigen import symmetric_eigen
from .core import Mesh
from .geometry import dot, longest_boundary_loop, matrix_product, norm, rotation_about_z, rows_times


@dataclass(frozen=True)
class Orientation:
    """The rotation (about the margin's centroid) that puts the crown up in XY."""

    rotation: np.ndarray
    centre: np.ndarray
    crown_normal: np.ndarray

    def apply(self, mesh: Mesh) -> Mesh:
        """The mesh turned into the occlusal frame."""
        vertices = rows_times(mesh.vertices - self.centre, self.rotation) + self.centre
        return Mesh(vertices, mesh.faces, None, mesh.path, mesh.n_triangulated)

    def text(self) -> str:
        """The rotation matrix, row by row, as plain decimals (for output tables)."""
        return " ".join(repr(float(value)) for value in self.rotation.ravel())


def cervical_margin(mesh: Mesh) -> np.ndarray:
    """Vertex indices of the longest boundary loop (the cervical margin of an open crown).

    Raises
    ------
    MeshError
        When the mesh has no boundary (a closed surface has no margin to orient by).
    """
    loop = longest_boundary_loop(mesh.faces)
    if len(loop) == 0:
        raise MeshError(
            "the mesh has no boundary: a closed surface has no cervical margin "
            "to orient by (use --orient none)",
            mesh.path,
        )
    return loop


def crown_normal(mesh: Mesh, margin: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The unit normal of the plane fitted to the margin (vertex indices; found when not
    given), pointing to the crown's side, and the margin's centroid."""
    points = mesh.vertices[cervical_margin(mesh) if margin is None else margin]
    centre = points.mean(axis=0)
    normal = principal_axes(points - centre)[2]
    if rows_times(mesh.vertices - centre, normal[None]).mean() < 0:
        normal = -normal
    return normal, centre


def principal_axes(offsets: np.ndarray) -> np.ndarray:
    """The unit principal axes of points given as offsets from their centre, as rows, by
    decreasing spread: the right singular vectors of `offsets`, from the eigenvectors of
    their scatter matrix (dnekit.numerics.eigen, whose bits do not depend on the processor, unlike
    LAPACK's SVD). Signs are arbitrary.

    Examples
    --------
    >>> offsets = np.array([[-2.0, 0, 0], [2, 0, 0], [0, -1, 0], [0, 1, 0]])
    >>> np.abs(principal_axes(offsets)).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    k = offsets.shape[1]
    scatter = np.zeros((3, 3))
    for i in range(k):
        for j in range(i, k):
            scatter[i, j] = scatter[j, i] = float((offsets[:, i] * offsets[:, j]).sum())
    _, vectors = symmetric_eigen(scatter[None])
    return vectors[0][:k, ::-1][:, :k].T


def _turn_onto_z(normal: np.ndarray) -> np.ndarray:
    """The rotation taking `normal` to +Z by the shortest turn (Rodrigues)."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(normal, z)
    sine, cosine = norm(axis), dot(normal, z)
    if sine < 1e-15:
        return np.eye(3) if cosine > 0 else np.diag([1.0, -1.0, -1.0])
    axis = axis / sine
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + sine * cross + (1 - cosine) * matrix_product(cross, cross)


def cervix_orientation(mesh: Mesh) -> Orientation:
    """The rotation that puts the cervical plane in XY, the crown towards +Z and the
    margin's long axis along X.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(6)
    >>> V[:, 2] = 0.3 * np.exp(-8 * ((V[:, 0] - 0.5) ** 2 + (V[:, 1] - 0.5) ** 2))
    >>> upside_down = Mesh(V * [1, 1, -1], F)
    >>> upright = cervix_orientation(upside_down).apply(upside_down)
    >>> bool(upright.vertices[:, 2].argmax() == V[:, 2].argmax())   # the peak is on top
    True
    """
    loop = cervical_margin(mesh)
    normal, centre = crown_normal(mesh, loop)
    tilt = _turn_onto_z(normal)
    margin = rows_times(mesh.vertices[loop] - centre, tilt)
    flat = margin[:, :2] - margin[:, :2].mean(axis=0)
    long_axis = principal_axes(flat)[0]
    along = rows_times(flat, long_axis[None])
    if (along * along * along).sum() < 0:
        long_axis = -long_axis
    angle = -math.atan2(long_axis[1], long_axis[0])
    spin = rotation_about_z(angle)
    return Orientation(rotation=matrix_product(spin, tilt), centre=centre, crown_normal=normal)


def faces_down(mesh: Mesh) -> bool:
    """Whether an open crown faces -Z as it lies (its crown side of the margin is below);
    False for a closed mesh, which has no margin to judge by."""
    margin = longest_boundary_loop(mesh.faces)
    if len(margin) == 0:
        return False
    normal, _ = crown_normal(mesh, margin)
    return bool(normal[2] < 0)
