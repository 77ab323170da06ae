"""Slope, inclination and angularity: how steep the faces of a crown are.

The mesh is expected with its occlusal plane in XY and the crown towards +Z. The two
programs users compare with measure the steepness of a face differently:

- molaR 6.0 `Slope()`: the angle between the unit face normal and +Z, acos(n_z), rounded to
  a whole degree, averaged over the faces weighted by their areas (0 to 180: an overhang
  facing down counts more than 90).
- doolkit 1.42 `slope()`: the angle between the face and the horizontal plane, 0 to 90
  whichever way the face points; the crown's value is the plain mean over the faces (as in
  doolkit's README). `inclin()` keeps the side: 90 + that angle's complement for faces
  facing up, 90 - it for faces facing down (0 to 180, 180 for a face facing straight up).
  `angularity()` is the slope of the surface whose heights are the slopes at the vertices.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..mesh.core import Mesh
from ..mesh.geometry import face_cross_products, unit_extent
from ..numerics import libm
from ..presets import check_choice

SLOPE_PRESETS = ("molar", "doolkit")


@dataclass(frozen=True)
class SlopeResult:
    """The crown's slope (degrees), whether the surface is likely inverted, and each face's
    slope (NaN for a face of zero area, which has no direction)."""

    slope: float
    inverted: bool
    face_slopes: np.ndarray


def _unit_face_normals(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (NaN rows for faces of zero area) and face areas relative to the
    mesh's extent (taken in a frame of unit extent, so that no unit overflows)."""
    cross = face_cross_products(unit_extent(mesh.vertices)[0], mesh.faces)
    length = np.linalg.norm(cross, axis=1)
    if not np.isfinite(length).all():
        raise MeshError(
            "face normals are not finite (the coordinates span more than double "
            "precision holds); rescale the mesh",
            mesh.path,
        )
    if not (length > 0).any():
        raise MeshError("every face has zero area: no face has a slope", mesh.path)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = cross / length[:, None]
    unit[length == 0] = np.nan
    return unit, 0.5 * length


def horizontal_angle(normals: np.ndarray) -> np.ndarray:
    """Degrees between each normal and the horizontal plane, 0 to 90 (doolkit's
    acos(|n_xy| / |n|)); NaN for a zero normal."""
    horizontal = np.hypot(normals[:, 0], normals[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.minimum(horizontal / np.linalg.norm(normals, axis=1), 1.0)
    return np.degrees(libm.arccos(ratio))


def is_inverted(normals: np.ndarray, areas: np.ndarray) -> bool:
    """Whether the surface faces down on average: the area-weighted mean of acos(n_z)
    exceeds 90 degrees. This is the test molaR's `Slope()` made while its face slopes were
    asin(n_z) ('Surface is likely Inverted' when their mean is below 0); molaR 6.0's slopes
    are acos(n_z), 0 to 180, so its own test can no longer fire."""
    usable = areas > 0
    angle = np.degrees(libm.arccos(np.clip(normals[usable, 2], -1.0, 1.0)))
    return bool((angle * areas[usable]).sum() / areas[usable].sum() > 90)


def slope(mesh: Mesh, preset: str = "molar") -> SlopeResult:
    """Mean face slope of a crown, in degrees.

    Parameters
    ----------
    mesh : Mesh, occlusal plane in XY, crown towards +Z
    preset : "molar" (molaR 6.0: round(acos(n_z)) weighted by face area) or "doolkit"
        (doolkit 1.42: the plain mean of each face's angle with the horizontal plane)

    Notes
    -----
    Faces of zero area have no direction; they weigh nothing in molaR's mean and are left
    out of doolkit's.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(4)
    >>> V[:, 2] = V[:, 0]                      # a plane tilted by 45 degrees
    >>> round(slope(Mesh(V, F), "molar").slope, 9), round(slope(Mesh(V, F), "doolkit").slope, 9)
    (45.0, 45.0)
    """
    check_choice("preset", preset, SLOPE_PRESETS)
    normals, areas = _unit_face_normals(mesh)
    usable = areas > 0
    if preset == "molar":
        face_slopes = np.round(np.degrees(libm.arccos(np.clip(normals[:, 2], -1.0, 1.0))))
        value = float((face_slopes[usable] * areas[usable]).sum() / areas[usable].sum())
    else:
        face_slopes = 90.0 - horizontal_angle(normals)
        value = float(face_slopes[usable].mean())
    return SlopeResult(slope=value, inverted=is_inverted(normals, areas), face_slopes=face_slopes)


def face_inclinations(mesh: Mesh) -> np.ndarray:
    """doolkit's `inclin()` of every face: 0 (facing straight down) to 180 (straight up),
    90 for a vertical face; NaN for a face of zero area."""
    normals, _ = _unit_face_normals(mesh)
    angle = horizontal_angle(normals)
    return np.where(normals[:, 2] < 0, 90.0 - angle, 90.0 + angle)


def inclination(mesh: Mesh) -> float:
    """Mean inclination of the faces (doolkit 1.42 `inclin()`, averaged as its README
    averages slope), in degrees.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)
    >>> round(inclination(Mesh(V, F)), 9)      # a flat sheet facing up
    180.0
    """
    values = face_inclinations(mesh)
    return float(np.nanmean(values))


def face_angularity(mesh: Mesh) -> np.ndarray:
    """doolkit's `angularity()` of every face: the slope (doolkit's) of the mesh whose
    vertex heights are replaced by the slope at each vertex, from the vertex normals Rvcg
    computes on import, which doolkit uses (area-weighted, in single precision:
    `dnekit.mesh.rvcg.vcg_vertex_normals`; with them the mean agrees with doolkit's to 1e-11).

    The new heights are degrees while X and Y keep the file's units, so angularity depends
    on the mesh's scale: that is doolkit's definition.
    """
    from ..mesh.rvcg import vcg_vertex_normals

    vertex_normals = vcg_vertex_normals(mesh.vertices, mesh.faces)
    heights = 90.0 - horizontal_angle(vertex_normals)
    # A vertex whose faces' single-precision normals cancel (or all have zero area) has no
    # normal and so no slope: the faces around it have no angularity (NaN, as doolkit's),
    # the others are as they are.
    undefined = ~np.isfinite(heights)
    if undefined.any():
        around = undefined[mesh.faces].any(axis=1)
        warnings.warn(
            f"{mesh.name}: {int(undefined.sum())} of {mesh.n_vertices} vertices have no "
            f"normal in single precision (their faces' normals cancel): the angularity of "
            f"the {int(around.sum())} faces around them is undefined and left out of the mean",
            stacklevel=2,
        )
        # A stand-in height from within the others' range, which leaves the frame of
        # unit extent, and so every other face's slope, bit for bit as it was.
        stand_in = heights[~undefined].min() if (~undefined).any() else 0.0
        heights = np.where(undefined, stand_in, heights)
    relief = np.column_stack([mesh.vertices[:, :2], heights])
    slopes = slope(Mesh(relief, mesh.faces, path=mesh.path), "doolkit").face_slopes
    if undefined.any():
        slopes[around] = np.nan
    return slopes


def angularity(mesh: Mesh) -> float:
    """Mean angularity of the faces (doolkit 1.42), in degrees; see `face_angularity`.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(4)
    >>> V[:, 2] = 0.5 * V[:, 0]                # every vertex of a plane has the same slope
    >>> round(angularity(Mesh(V, F)), 9)
    0.0
    """
    return float(np.nanmean(face_angularity(mesh)))
