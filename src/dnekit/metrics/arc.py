"""ARC, area-relative curvature (Guy et al. 2013), as molaR 6.0 and doolkit 1.42 compute it.

Both programs take Rvcg's `vcgCurve()$meanitmax`: VCGlib's discrete mean curvature of
each vertex (Meyer et al. 2003: the cotangent Laplacian over the mixed Voronoi area,
signed by the vertex normal), then, for each face, the value of largest magnitude among its
three vertices. Dividing by 2.4481 / sqrt(A), A the surface's area, makes it scale-free.
They differ in what follows (`arc`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_faces,
    face_cross_products,
    molar_centroid_size,
    normalize_rows,
    vertex_face_sums,
)
from ..numerics import libm
from ..presets import check_choice

ARC_PRESETS = ("molar", "doolkit")
ARC_BOUNDARY = ("vertex", "leg", "none")
# VCGlib's arithmetic (single precision, as both programs get it from Rvcg) or dnekit's
# double-precision computation of the same formulas.
ARC_PRECISIONS = ("single", "double")
# The mean curvature of a hemisphere of area A is 2.4481 / sqrt(A) by the programs'
# constant (sqrt(2 pi) = 2.5066 exactly; both use 2.4481).
HEMISPHERE_CURVATURE = 2.4481
# VCGlib keeps a vertex's mixed area in single precision and zeroes the curvature of a
# vertex whose area is not above float's epsilon.
VCG_AREA_EPSILON = float(np.finfo(np.float32).eps)


@dataclass(frozen=True)
class ARCResult:
    """Mean ARC over the faces, over those >= 0 and over those < 0 (NaN where there are
    none), and each face's value after the program's boundary and outlier handling."""

    arc: float
    arc_positive: float
    arc_negative: float
    face_values: np.ndarray


def _vcg_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """VCGlib's Angle(a, b): acos of the clamped cosine, -1 when either vector is zero."""
    product = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.clip((a * b).sum(axis=1) / product, -1.0, 1.0)
    return np.where(product == 0, -1.0, libm.arccos(cosine))


def vcg_mean_curvature(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """VCGlib's `UpdateCurvature::MeanAndGaussian` mean curvature of every vertex.

    Each face adds its cotangent-weighted edge vectors to its corners' Laplacian and a
    share of its area to their mixed Voronoi areas (a third each way for acute faces, half
    to the obtuse corner otherwise); a vertex's curvature is the length of its Laplacian
    over its area, positive where the Laplacian points along the area-weighted vertex
    normal. Computed in double precision from the coordinates given (VCGlib's own
    arithmetic is single precision; with the coordinates rounded to single precision first,
    as Rvcg does, the means agree with molaR's to the 7 digits it prints).

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, F = icosphere(4)
    >>> H = vcg_mean_curvature(2.0 * V, F)     # a sphere of radius 2: H = 1/2
    >>> bool(np.allclose(H, 0.5, rtol=1e-2))
    True
    """
    return _vcg_curvature_and_area(vertices, faces)[0]


def _vcg_curvature_and_area(
    vertices: np.ndarray, faces: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """`vcg_mean_curvature` and each vertex's mixed Voronoi area."""
    p0, p1, p2 = (vertices[faces[:, k]] for k in range(3))
    e01, e12, e20 = p1 - p0, p2 - p1, p0 - p2
    angle0 = np.abs(_vcg_angle(e01, p2 - p0))
    angle1 = np.abs(_vcg_angle(p0 - p1, e12))
    angle2 = np.pi - (angle0 + angle1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cot0, cot1, cot2 = 1 / libm.tan(angle0), 1 / libm.tan(angle1), 1 / libm.tan(angle2)
    s01, s12, s20 = ((e * e).sum(axis=1) for e in (e01, e12, e20))
    double_area = np.linalg.norm(np.cross(e01, p2 - p0), axis=1)
    acute = (angle0 < np.pi / 2) & (angle1 < np.pi / 2) & (angle2 < np.pi / 2)
    obtuse = np.select([angle0 >= np.pi / 2, angle1 >= np.pi / 2], [0, 1], 2)
    shares = np.where(
        acute[:, None],
        np.column_stack(
            [
                (s20 * cot1 + s01 * cot2) / 8,
                (s01 * cot2 + s12 * cot0) / 8,
                (s12 * cot0 + s20 * cot1) / 8,
            ]
        ),
        (double_area / 8)[:, None] * np.where(np.arange(3) == obtuse[:, None], 2.0, 1.0),
    )
    n = len(vertices)
    area = np.bincount(faces.ravel(), weights=shares.ravel(), minlength=n)

    laplacian = np.stack(
        [
            (e20 * cot1[:, None] - e01 * cot2[:, None]) / 4,
            (e01 * cot2[:, None] - e12 * cot0[:, None]) / 4,
            (e12 * cot0[:, None] - e20 * cot1[:, None]) / 4,
        ],
        axis=1,
    )
    # VCGlib skips a face with a zero angle at its first or second corner (it tests the
    # second twice and never the third).
    laplacian[(angle0 == 0) | (angle1 == 0)] = 0.0
    # Each corner adds its own vector to its own vertex.
    contribution = np.zeros((n, 3))
    for axis in range(3):
        contribution[:, axis] = np.bincount(
            faces.ravel(), weights=laplacian[:, :, axis].ravel(), minlength=n
        )
    normals = normalize_rows(vertex_face_sums(faces, face_cross_products(vertices, faces), n))
    sign = np.where((contribution * normals).sum(axis=1) > 0, 1.0, -1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        curvature = sign * np.linalg.norm(contribution / area[:, None], axis=1)
    curvature[area <= VCG_AREA_EPSILON] = 0.0
    return curvature, area


def _vcg_angles_single(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """VCGlib's Angle() of float32 edge vectors: lengths, dot product and cosine in single
    precision, the arc cosine by the C library in double precision (the build R's packages
    get), rounded to float; -1 when either vector is zero."""

    def dot(u, v):
        return (u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1]) + u[:, 2] * v[:, 2]

    product = np.sqrt(dot(first, first)) * np.sqrt(dot(second, second))
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.clip(dot(first, second) / product, np.float32(-1), np.float32(1))
    angle = libm.arccos(cosine.astype(np.float64)).astype(np.float32)
    return np.where(product == 0, np.float32(-1), angle)


def vcg_mean_curvature_single(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """`vcg_mean_curvature` in VCGlib's own arithmetic, as Rvcg runs it for molaR and
    doolkit: coordinates, edges, angles, squared lengths, the cotangent-weighted Laplacian
    and the mixed areas in single precision, in MeanAndGaussian's order of operations (each
    area share summed in double from float terms and rounded once, each cotangent rounded
    to float before it scales a float edge, the sums per vertex in face order), the
    vertex normals Rvcg's (`dnekit.mesh.rvcg.vcg_vertex_normals`). On a sliver triangle this
    differs from the double-precision result in the third digit, as doolkit's ARC does
    from a double computation; elsewhere the two agree to about 1e-7.

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, F = icosphere(4)
    >>> single, double = vcg_mean_curvature_single(2 * V, F), vcg_mean_curvature(2 * V, F)
    >>> bool(np.allclose(single, 0.5, rtol=1e-2)), bool(np.allclose(single, double, rtol=1e-4))
    (True, True)
    """
    return _vcg_curvature_and_area_single(vertices, faces)[0]


def _vcg_curvature_and_area_single(vertices: np.ndarray, faces: np.ndarray):
    """`vcg_mean_curvature_single` and each vertex's mixed area (single precision)."""
    from ..kernels.scatter import add_at
    from ..mesh.rvcg import vcg_vertex_normals

    f32 = np.float32
    points = np.asarray(vertices, dtype=f32)
    p0, p1, p2 = (points[faces[:, k]] for k in range(3))
    e01, e12, e20 = p1 - p0, p2 - p1, p0 - p2
    angle0 = np.abs(_vcg_angles_single(e01, p2 - p0))
    angle1 = np.abs(_vcg_angles_single(p0 - p1, e12))
    # M_PI - (angle0 + angle1): the float sum, subtracted in double, stored as float.
    angle2 = (np.pi - (angle0 + angle1).astype(np.float64)).astype(f32)
    with np.errstate(divide="ignore", invalid="ignore"):
        cot0, cot1, cot2 = (1.0 / libm.tan(a.astype(np.float64)) for a in (angle0, angle1, angle2))

    def squared(u):
        return ((u[:, 0] * u[:, 0] + u[:, 1] * u[:, 1]) + u[:, 2] * u[:, 2]).astype(np.float64)

    s01, s12, s20 = squared(e01), squared(e12), squared(e20)
    first, second = e01, p2 - p0
    cross = np.column_stack(
        [
            first[:, 1] * second[:, 2] - first[:, 2] * second[:, 1],
            first[:, 2] * second[:, 0] - first[:, 0] * second[:, 2],
            first[:, 0] * second[:, 1] - first[:, 1] * second[:, 0],
        ]
    )
    double_area = np.sqrt(
        (cross[:, 0] * cross[:, 0] + cross[:, 1] * cross[:, 1]) + cross[:, 2] * cross[:, 2]
    ).astype(np.float64)
    half_pi = np.pi / 2
    acute = (angle0 < half_pi) & (angle1 < half_pi) & (angle2 < half_pi)
    obtuse = np.select([angle0 >= half_pi, angle1 >= half_pi], [0, 1], 2)
    with np.errstate(invalid="ignore"):
        acute_shares = np.column_stack(
            [
                (s20 * cot1 + s01 * cot2) / 8.0,
                (s01 * cot2 + s12 * cot0) / 8.0,
                (s12 * cot0 + s20 * cot1) / 8.0,
            ]
        )
    # An obtuse face's shares (a quarter or an eighth of a float) are floats exactly.
    obtuse_shares = (double_area / 8.0)[:, None] * np.where(
        np.arange(3) == obtuse[:, None], 2.0, 1.0
    )
    shares = np.where(acute[:, None], acute_shares, obtuse_shares).astype(f32)
    n = len(vertices)
    area = np.zeros(n, dtype=f32)
    # One element at a time in the order given: VCGlib's face order.
    add_at(area, faces.ravel(), shares.ravel())

    c0, c1, c2 = (c.astype(f32)[:, None] for c in (cot0, cot1, cot2))
    with np.errstate(invalid="ignore"):
        laplacian = np.stack(
            [
                (e20 * c1 - e01 * c2) / f32(4),
                (e01 * c2 - e12 * c0) / f32(4),
                (e12 * c0 - e20 * c1) / f32(4),
            ],
            axis=1,
        )
    # VCGlib skips a face with a zero angle at its first or second corner.
    laplacian[(angle0 == 0) | (angle1 == 0)] = 0
    contribution = np.zeros((n, 3), dtype=f32)
    add_at(contribution, faces.ravel(), laplacian.reshape(-1, 3))
    normals = vcg_vertex_normals(vertices, faces).astype(f32)
    along = (
        contribution[:, 0] * normals[:, 0] + contribution[:, 1] * normals[:, 1]
    ) + contribution[:, 2] * normals[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = contribution / area[:, None]
        length = np.sqrt(
            (mean[:, 0] * mean[:, 0] + mean[:, 1] * mean[:, 1]) + mean[:, 2] * mean[:, 2]
        )
    curvature = np.where(along > 0, length, -length).astype(np.float64)
    curvature[area <= np.finfo(f32).eps] = 0.0
    return curvature, area.astype(np.float64)


def face_max_magnitude(vertex_values: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """For every face, the value of its corners with the largest magnitude (the first
    corner's on a tie), as Rvcg's `meanitmax` takes it.

    Examples
    --------
    >>> face_max_magnitude(np.array([1.0, -3.0, 2.0]), np.array([[0, 1, 2], [0, 2, 0]]))
    array([-3.,  2.])
    """
    corners = vertex_values[faces]
    chosen = corners[:, 0].copy()
    for k in (1, 2):
        larger = np.abs(chosen) < np.abs(corners[:, k])
        chosen[larger] = corners[larger, k]
    return chosen


def _total_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    return 0.5 * float(np.linalg.norm(face_cross_products(vertices, faces), axis=1).sum())


def _vcg_coordinates(mesh, preset: str) -> np.ndarray:
    """The coordinates VCGlib works on: scaled to centroid size 100 by molaR's preset, then
    in single precision, as Rvcg hands them over."""
    vertices = mesh.vertices
    if preset == "molar":
        size = molar_centroid_size(vertices)
        if not (np.isfinite(size) and size > 0):
            raise MeshError("the mesh has no extent: ARC cannot scale it", mesh.path)
        vertices = vertices / size * 100
    with np.errstate(over="ignore"):
        return vertices.astype(np.float32).astype(np.float64)


def _warn_of_tiny_areas(mesh, used, vertex_area, preset: str) -> None:
    """Say where vertices have a Voronoi area below single precision's epsilon (their
    curvature then counts as 0, as in the programs)."""
    tiny = int((used & (vertex_area <= VCG_AREA_EPSILON)).sum())
    if not tiny:
        return
    program = (
        "molaR, which scales it by its centroid size"
        if preset == "molar"
        else ("doolkit, which takes it in the file's units")
    )
    warnings.warn(
        f"{mesh.name}: {tiny} of {mesh.n_vertices} vertices have a Voronoi area "
        f"below single precision's epsilon in the frame of {program}: their "
        "curvature counts as 0, as in that program, and ARC comes out too small "
        "(move the mesh near the origin, or give it larger units)",
        stacklevel=3,  # the caller of arc()
    )


def _scaled_and_trimmed(values, preset: str, area: float, low: float, high: float, quantile):
    """Face values relative to a hemisphere's curvature of the same area, trimmed to the
    value range: molaR sets those outside its quantiles to 0, doolkit clamps them."""
    if preset == "molar":
        values = values / (HEMISPHERE_CURVATURE / np.sqrt(area))
        lowest, highest = quantile(values, low), quantile(values, high)
        values[(values < lowest) | (values > highest)] = 0.0
    else:
        if low >= 0 and high <= 1:
            highest = quantile(values, high)
            values = np.minimum(values, highest)
            values = np.maximum(values, quantile(values, low))
        values = values / (HEMISPHERE_CURVATURE / np.sqrt(area))
        if low < 0:
            values = np.maximum(values, low)
        if high > 1:
            values = np.minimum(values, high)
    return values


def _area_and_quantile(vertices, faces, precision: str):
    """The surface's area and the quantile function, as the programs compute them in single
    precision (Rvcg's area, R's type 7 quantile) or in double."""
    if precision == "single":
        from ..mesh.rvcg import vcg_area
        from ..numerics.rstats import r_quantile

        return vcg_area(vertices, faces), r_quantile
    return _total_area(vertices, faces), np.quantile


def arc(
    mesh: Mesh,
    preset: str = "molar",
    boundary: str = "vertex",
    value_range: tuple[float, float] = (0.01, 0.99),
    precision: str = "single",
) -> ARCResult:
    """Area-relative curvature of a surface.

    Parameters
    ----------
    mesh : Mesh
    preset : "molar" or "doolkit"
        molaR 6.0 `ARC()`: the mesh scaled by molaR's centroid size (`molar_centroid_size`,
        which depends on where the mesh lies) to 100, boundary faces (see `boundary`) and
        faces outside the `value_range` quantiles set to 0, then the mean over all faces.
        doolkit 1.42 `arc()`: the mesh as it is, faces with a vertex on the boundary set to
        0, values beyond the quantiles clamped to them (or, for a range outside [0, 1], to
        the range itself), then the mean.
    boundary : "vertex", "leg" or "none"; molaR's BoundaryDiscard (doolkit: always vertex)
    value_range : (low, high) quantiles (molaR's Range, doolkit's range)
    precision : "single" (VCGlib's arithmetic, `vcg_mean_curvature_single`, Rvcg's
        single-precision area and R's quantiles: the programs' own values, to about 1e-7
        also on sliver triangles) or "double" (the same formulas in double precision,
        `vcg_mean_curvature`, from the coordinates rounded to single precision)

    Notes
    -----
    Both programs reach VCGlib through Rvcg, which holds the coordinates in single
    precision; so does this function in either precision.

    Raises
    ------
    MeshError
        When the surface has no area.
    """
    check_choice("preset", preset, ARC_PRESETS)
    check_choice("boundary", boundary, ARC_BOUNDARY)
    check_choice("precision", precision, ARC_PRECISIONS)
    low, high = value_range
    if not low <= high:
        raise ParameterError(f"ARC range must be (low, high) with low <= high, got {value_range}")
    if preset == "molar" and not (0 <= low and high <= 1):
        raise ParameterError(f"molaR's ARC range lies within [0, 1], got {value_range}")
    vertices = _vcg_coordinates(mesh, preset)
    area, quantile = _area_and_quantile(vertices, mesh.faces, precision)
    if not (np.isfinite(area) and area > 0):
        raise MeshError(
            "the surface has no area, or coordinates beyond single precision "
            "(which Rvcg, and so molaR and doolkit, use): ARC is undefined; "
            "rescale the mesh",
            mesh.path,
        )
    if precision == "single":
        curvature, vertex_area = _vcg_curvature_and_area_single(vertices, mesh.faces)
    else:
        curvature, vertex_area = _vcg_curvature_and_area(vertices, mesh.faces)
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[mesh.faces.ravel()] = True
    _warn_of_tiny_areas(mesh, used, vertex_area, preset)
    values = face_max_magnitude(curvature, mesh.faces)
    values[
        boundary_faces(mesh.faces, mesh.n_vertices, boundary if preset == "molar" else "vertex")
    ] = 0.0
    values = _scaled_and_trimmed(values, preset, area, low, high, quantile)
    positive, negative = values[values >= 0], values[values < 0]
    return ARCResult(
        arc=float(values.mean()),
        arc_positive=float(positive.mean()) if len(positive) else float("nan"),
        arc_negative=float(negative.mean()) if len(negative) else float("nan"),
        face_values=values,
    )
