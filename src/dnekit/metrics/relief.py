"""Relief measures of doolkit 1.42: elevation and its hypsometric profile, relief rate,
occlusal relief (gamma) and the shape indices of the crown.

The mesh is expected with its occlusal plane in XY and the crown towards +Z. A face's
elevation is the height of its centroid above the lowest vertex (doolkit's `elev()` after
`dkorigin()`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh
from ..presets import check_choice
from .slope import slope

RELIEF_PARTS = ("upper", "lower")
# The cumulative frequencies (percent) at which `elevation_profile` reports the curve.
PROFILE_PERCENTS = tuple(range(0, 101, 10))


def face_elevations(mesh: Mesh) -> np.ndarray:
    """Height of each face's centroid above the mesh's lowest vertex, as doolkit's `elev()`
    computes it: the heights moved to start at 0 (`dkorigin()`, in double precision), then
    Rvcg's barycentres (`vcgBary()`: the three corners summed and divided by 3 in single
    precision; equal to doolkit's values bit for bit on its own surfaces).

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(1)
    >>> V[:, 2] = [0.0, 0.0, 0.0, 3.0]
    >>> face_elevations(Mesh(V, F)).tolist()
    [1.0, 1.0]
    """
    with np.errstate(over="ignore"):
        heights = (mesh.vertices[:, 2] - mesh.vertices[:, 2].min()).astype(np.float32)
    if not np.isfinite(heights).all():
        raise MeshError(
            "heights beyond single precision (3.4e38), in which doolkit (Rvcg) computes "
            "elevations: rescale the mesh (to mm, say)",
            mesh.path,
        )
    corners = heights[mesh.faces]
    return (((corners[:, 0] + corners[:, 1]) + corners[:, 2]) / np.float32(3)).astype(np.float64)


def elevation(mesh: Mesh) -> float:
    """Mean face elevation (doolkit's `elev()` averaged over the faces)."""
    return float(face_elevations(mesh).mean())


def elevation_maximum(mesh: Mesh) -> float:
    """The highest face elevation (doolkit's `max(elev())`)."""
    return float(face_elevations(mesh).max())


@dataclass(frozen=True)
class Hypsodonty:
    """doolkit 1.42's `hypso()`: the crown's height (Z), length (Y) and width (X) extents
    and the hypsodonty index height / length, each rounded to 2 decimals in the file's
    units as doolkit reports them (the index from the unrounded extents)."""

    hypsodonty: float
    height: float
    length: float
    width: float


def hypsodonty(mesh: Mesh) -> Hypsodonty:
    """doolkit 1.42's hypsodonty index and extents (see `Hypsodonty`); the mesh with its
    occlusal plane in XY, mesio-distal along Y.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2, size=4.0)
    >>> V[:, 2] = [0, 0, 0, 0, 1, 0, 0, 0, 0]
    >>> hypsodonty(Mesh(V, F))
    Hypsodonty(hypsodonty=0.25, height=1.0, length=4.0, width=4.0)

    Raises
    ------
    MeshError
        When the crown has no length along Y.
    """
    vertices = mesh.vertices.copy()
    vertices[:, 2] -= vertices[:, 2].min()
    width, length, height = (float(v.max() - v.min()) for v in vertices.T)
    if not length > 0:
        raise MeshError(
            "the crown has no length along Y: the hypsodonty index is undefined", mesh.path
        )
    return Hypsodonty(
        hypsodonty=round(height / length, 2),
        height=round(height, 2),
        length=round(length, 2),
        width=round(width, 2),
    )


@dataclass(frozen=True)
class ElevationProfile:
    """doolkit's `dkprofile()` of the face elevations (the hypsometric profile).

    The elevations, shifted to start at 0 and scaled to percent of their range, are
    sorted against their cumulative frequency (percent). `auc` is the area under that
    curve (trapezoids, percent x percent: 5,000 for elevations spread evenly), `slope` the
    curve's mean slope around the mean elevation over a window of n / 100 faces on either
    side (rounded to 3 decimals, as doolkit reports it; NaN when the window leaves the
    curve), `curve` the percent elevation at each cumulative frequency of
    `PROFILE_PERCENTS`."""

    auc: float
    slope: float
    curve: tuple[float, ...]


def elevation_profile(mesh: Mesh) -> ElevationProfile:
    """The hypsometric profile of the face elevations (see `ElevationProfile`).

    Raises
    ------
    MeshError
        When every face lies at one height (the profile has no range).
    """
    values = face_elevations(mesh)
    spread = float(values.max() - values.min())
    if not spread > 0:
        raise MeshError(
            "every face lies at the same height: the hypsometric profile has no range", mesh.path
        )
    percent = np.sort((values - values.min()) / spread * 100)
    n = len(percent)
    cumulated = np.arange(1, n + 1) * 100 / n
    auc = float(np.trapezoid(percent, cumulated))
    centre = int(np.argmin(np.abs(percent - percent.mean())))
    window = int(round(n / 100))
    steps = np.arange(1, window + 1)
    if window == 0 or centre - window < 0 or centre + window >= n:
        profile_slope = float("nan")
    else:
        rises = percent[centre + steps] - percent[centre - steps]
        runs = cumulated[centre + steps] - cumulated[centre - steps]
        profile_slope = round(float((rises / runs).mean()), 3)
    ranks = np.clip(np.ceil(np.array(PROFILE_PERCENTS) / 100 * n).astype(int) - 1, 0, n - 1)
    return ElevationProfile(
        auc=auc, slope=profile_slope, curve=tuple(float(v) for v in percent[ranks])
    )


def relief_rate(mesh: Mesh, quantile: float = 0.5, part: str = "upper") -> float:
    """doolkit's `rrate()` of the part of the crown above (``upper``) or below
    (``lower``) a quantile of the face elevations, against the whole crown: the mean
    elevation of the part's faces above its lowest face, over the same for all faces.

    doolkit's manual crops at the median (its cusps and basins); faces exactly at the
    threshold belong to neither part. The part is a mesh of its own (`dkcrop()`), whose
    elevations doolkit takes again from its own lowest vertex, in single precision: so
    does this function.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(100)
    >>> V[:, 2] = V[:, 0]                      # an even ramp: its upper half rises half as much
    >>> round(relief_rate(Mesh(V, F)), 2)
    0.5
    """
    check_choice("part", part, RELIEF_PARTS)
    if not 0 < quantile < 1:
        raise ParameterError(f"the relief-rate quantile must lie between 0 and 1, got {quantile}")
    from ..numerics.rstats import r_quantile

    values = face_elevations(mesh)
    threshold = r_quantile(values, quantile)
    kept = values > threshold if part == "upper" else values < threshold
    whole = (values - values.min()).mean()
    if not kept.any() or not whole > 0:
        raise MeshError(
            f"no face lies {'above' if part == 'upper' else 'below'} the "
            f"{quantile:g} quantile of elevation: relief rate is undefined",
            mesh.path,
        )
    # rrate() moves both meshes by the whole crown's lowest point, elev() the part again by
    # its own lowest vertex.
    faces = mesh.faces[kept]
    heights = mesh.vertices[:, 2] - mesh.vertices[:, 2].min()
    used = np.unique(faces)
    part_mesh = Mesh(
        np.column_stack([mesh.vertices[:, :2], heights])[used],
        np.searchsorted(used, faces),
        path=mesh.path,
    )
    chosen = face_elevations(part_mesh)
    return float((chosen - chosen.min()).mean() / whole)


def gamma(mesh: Mesh) -> float:
    """Occlusal relief gamma (Guy et al. 2013) as doolkit 1.42's `rfi(method = "Guy")`
    computes it: the summed elevation of the faces flatter than 45 degrees (doolkit's
    slope) over that of the faces steeper than 45.

    doolkit multiplies each side by the mesh's total area, which cancels: the faces count
    alike whatever their areas. Faces of exactly 45 degrees, or of zero area, are on
    neither side.

    Raises
    ------
    MeshError
        When no face is steeper than 45 degrees or their elevations sum to 0.
    """
    slopes = slope(mesh, "doolkit").face_slopes
    values = face_elevations(mesh)
    steep = values[slopes > 45].sum()
    if not steep > 0:
        raise MeshError(
            "no face steeper than 45 degrees stands above the lowest point: gamma is undefined",
            mesh.path,
        )
    return float(values[slopes < 45].sum() / steep)


@dataclass(frozen=True)
class ShapeIndices:
    """doolkit's `shape.index()`: Horton's form factor A / L^2, Schumm's basin elongation
    2 sqrt(A) / (L sqrt(pi)) and Chorley's lemniscate ratio pi L^2 / (4 A), with A the
    crown's 3D surface area and L its length along Y."""

    form_factor: float
    elongation: float
    lemniscate: float
    length: float
    area: float


def shape_indices(mesh: Mesh) -> ShapeIndices:
    """doolkit 1.42's shape indices (see `ShapeIndices`).

    doolkit takes the length from `hypso()`, which rounds it to 2 decimals in the file's
    units; so does this function, so the indices of a mesh in metres or of a very small
    crown are those of doolkit, not of the exact length.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2, size=2.0)
    >>> indices = shape_indices(Mesh(V, F))    # a 2 x 2 square
    >>> indices.form_factor, round(indices.lemniscate, 6)
    (1.0, 0.785398)
    """
    from ..mesh.rvcg import vcg_area

    # doolkit's area is Rvcg's vcgArea (single precision).
    area = vcg_area(mesh.vertices, mesh.faces)
    length = round(float(np.ptp(mesh.vertices[:, 1])), 2)
    if not (length > 0 and area > 0 and np.isfinite(area)):
        raise MeshError(
            f"the crown's length along Y ({length}, rounded to 2 decimals as "
            f"doolkit does) or its area ({area}) is not positive: shape indices "
            "are undefined",
            mesh.path,
        )
    return ShapeIndices(
        form_factor=area / length**2,
        elongation=2 * np.sqrt(area) / (length * np.sqrt(np.pi)),
        lemniscate=np.pi * length**2 / (4 * area),
        length=length,
        area=area,
    )
