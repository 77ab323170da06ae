"""DNE, the Dirichlet normal energy of Bunn et al. (2011), as molaR and MorphoTester compute it.

For a face (v1, v2, v3) with unit vertex normals (n1, n2, n3): b1 = v2 - v1, b2 = v3 - v1,
c1 = n2 - n1, c2 = n3 - n1, G and H their Gram matrices; the energy density is
e = trace(G^-1 H), the face area 1/2 sqrt(det G), and DNE = sum of e * area over the faces
kept. The two programs differ in which vertex normals they use, which faces they exclude
and how they find outliers; `PRESETS` holds each one's choices, every option can be set on
its own.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_faces,
    face_cross_products,
    normalize_rows,
    vertex_face_counts,
    vertex_face_sums,
)
from ..presets import check_choice

BOUNDARY_MODES = ("vertex", "leg", "none")
OUTLIER_MODES = ("pooled", "separate")
OUTLIER_BY = ("energy", "energy_area")
CONDITION_TESTS = ("rcond1", "cond2", "none")
NORMAL_MODES = ("mean_zero_single", "sum")

KAPPA_EDGES = {
    "all": ((0, 1), (1, 2), (2, 0)),
    # molaR's CurveOrientation indexes the edges so that the first edge counts twice and
    # the edge between the second and third corners never.
    "molar": ((0, 1), (0, 1), (0, 2)),
}


# Why a face contributes nothing (DNEResult.excluded).
KEPT, BOUNDARY, ILL_CONDITIONED, DEGENERATE, OUTLIER = 0, 1, 2, 3, 4


@dataclass(frozen=True)
class DNEOptions:
    """The choices that decide a DNE value (see `PRESETS`).

    Attributes
    ----------
    normals : "mean_zero_single" (molaR: normalized mean of the adjacent unit face normals,
        zero for a vertex held by a single face) or "sum" (MorphoTester: normalized sum).
    centroid_size : float or None
        Scale the mesh so that sqrt(sum |x - mean|^2) equals this first (molaR: 100).
    condition : "rcond1" (molaR: 1 / rcond(G, "1") > limit), "cond2" (MorphoTester: 2-norm
        condition number > limit) or "none".
    condition_limit : float
    boundary : "vertex" (faces with a vertex on the boundary), "leg" (faces with a boundary
        edge) or "none".
    outlier_percent : float
        Faces above the (100 - outlier_percent)th percentile (linear interpolation, as R's
        default quantile and scipy's scoreatpercentile) are outliers; 0 keeps all. Both
        programs take the percentile over every face, excluded faces counting as zeros.
    outlier_by : "energy" (e) or "energy_area" (e * area).
    outlier_mode : "pooled" (one percentile over all faces) or "separate" (within convex
        and within concave faces).
    kappa_edges : "molar" (molaR's edge indexing, see `KAPPA_EDGES`) or "all" (the mean
        over the three edges).
    """

    normals: str = "mean_zero_single"
    centroid_size: float | None = 100.0
    condition: str = "rcond1"
    condition_limit: float = 1e5
    boundary: str = "vertex"
    outlier_percent: float = 0.1
    outlier_by: str = "energy"
    outlier_mode: str = "pooled"
    kappa_edges: str = "molar"

    def __post_init__(self):
        for name, valid in (
            ("normals", NORMAL_MODES),
            ("condition", CONDITION_TESTS),
            ("boundary", BOUNDARY_MODES),
            ("outlier_by", OUTLIER_BY),
            ("outlier_mode", OUTLIER_MODES),
            ("kappa_edges", tuple(KAPPA_EDGES)),
        ):
            check_choice(name, getattr(self, name), valid)
        if not 0 <= self.outlier_percent < 100:
            raise ParameterError(f"outlier_percent must be in [0, 100), got {self.outlier_percent}")


# The DNE presets of the command line: `PRESETS`' options, and doolkit's own function.
DNE_PRESETS = ("molar", "morphotester", "doolkit")

PRESETS = {
    # molaR 6.0 DNE() defaults.
    "molar": DNEOptions(),
    # MorphoTester 1.1.1 with the options of its sample results.
    "morphotester": DNEOptions(
        normals="sum", centroid_size=None, condition="cond2", boundary="leg", kappa_edges="all"
    ),
}


@dataclass(frozen=True)
class DNEResult:
    """DNE of one mesh, with the per-face values behind it (faces as in the input)."""

    dne: float
    convex: float
    concave: float
    energy: np.ndarray
    area: np.ndarray
    kappa: np.ndarray
    excluded: np.ndarray
    options: DNEOptions

    @property
    def n_faces(self) -> int:
        return len(self.energy)

    @property
    def n_boundary_faces(self) -> int:
        return int((self.excluded == BOUNDARY).sum())

    @property
    def n_outlier_faces(self) -> int:
        return int((self.excluded == OUTLIER).sum())

    @property
    def n_ill_conditioned_faces(self) -> int:
        return int((self.excluded == ILL_CONDITIONED).sum())

    @property
    def n_degenerate_faces(self) -> int:
        return int((self.excluded == DEGENERATE).sum())


def dne_options(preset: str = "molar", **overrides) -> DNEOptions:
    """The options of a preset, with some replaced.

    Examples
    --------
    >>> dne_options("molar", boundary="leg").boundary
    'leg'
    """
    check_choice("preset", preset, PRESETS)
    return replace(PRESETS[preset], **{k: v for k, v in overrides.items() if v is not None})


def face_energy(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray):
    """Energy density e = trace(G^-1 H), area, and G's entries for every face.

    Returns (energy, area, g11, g12, g22); a face with det G = 0 gets e = nan.
    """
    v1, v2, v3 = (vertices[faces[:, k]] for k in range(3))
    n1, n2, n3 = (normals[faces[:, k]] for k in range(3))
    b1, b2, c1, c2 = v2 - v1, v3 - v1, n2 - n1, n3 - n1
    g11, g12, g22 = (b1 * b1).sum(1), (b1 * b2).sum(1), (b2 * b2).sum(1)
    h11, h12, h22 = (c1 * c1).sum(1), (c1 * c2).sum(1), (c2 * c2).sum(1)
    det = g11 * g22 - g12 * g12
    with np.errstate(invalid="ignore", divide="ignore"):
        energy = (g22 * h11 - 2 * g12 * h12 + g11 * h22) / det
    area = 0.5 * np.sqrt(np.maximum(det, 0.0))
    return energy, area, g11, g12, g22


def dne_vertex_normals(vertices: np.ndarray, faces: np.ndarray, mode: str) -> np.ndarray:
    """Unit vertex normals from the unit face normals: their normalized sum (MorphoTester)
    or mean (molaR, which leaves a vertex held by a single face with a zero normal)."""
    if mode == "sum":
        # MorphoTester leaves vectors shorter than machine epsilon as they are, so the
        # normal of a face of area below about 1e-16 counts as (almost) zero.
        unit = _normalize_above_epsilon(face_cross_products(vertices, faces))
        return _normalize_above_epsilon(vertex_face_sums(faces, unit, len(vertices)))
    unit = normalize_rows(face_cross_products(vertices, faces))
    normals = normalize_rows(vertex_face_sums(faces, unit, len(vertices)))
    normals[vertex_face_counts(faces, len(vertices)) == 1] = 0.0
    return normals


def _normalize_above_epsilon(vectors: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return vectors / np.where(length < np.spacing(1.0), 1.0, length)


def area_weighted_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Vertex normals weighted by face area, as VCGlib computes them on reading."""
    return normalize_rows(
        vertex_face_sums(faces, face_cross_products(vertices, faces), len(vertices))
    )


def face_kappa(
    vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, edges: str = "all"
) -> np.ndarray:
    """Mean over a face's edges of (dn . dx) / |dx|^2: > 0 on convex faces.

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, F = icosphere(1)
    >>> bool((face_kappa(V, F, V) > 0).all())   # a sphere with outward normals is convex
    True
    """
    total = np.zeros(len(faces))
    for a, b in KAPPA_EDGES[edges]:
        dx = vertices[faces[:, b]] - vertices[faces[:, a]]
        dn = normals[faces[:, b]] - normals[faces[:, a]]
        with np.errstate(invalid="ignore", divide="ignore"):
            total += (dn * dx).sum(1) / (dx * dx).sum(1)
    return total / 3


def dne(mesh: Mesh, options: DNEOptions | None = None, preset: str = "molar") -> DNEResult:
    """DNE of a mesh under a preset or explicit options.

    Parameters
    ----------
    mesh : Mesh
    options : DNEOptions, optional
        Overrides `preset` when given.
    preset : "molar" or "morphotester"

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> result = dne(Mesh(*icosphere(3)), preset="morphotester")
    >>> round(result.dne / (2 * 4 * np.pi), 2)  # a sphere of radius r has DNE 8 pi
    1.0
    """
    options = options or dne_options(preset)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = mesh.faces
    if options.centroid_size is not None:
        centred = vertices - vertices.mean(axis=0)
        vertices = centred * (options.centroid_size / np.sqrt((centred**2).sum()))

    normals = dne_vertex_normals(vertices, faces, options.normals)
    energy, area, g11, g12, g22 = face_energy(vertices, faces, normals)
    excluded = np.full(len(faces), KEPT, dtype=np.int8)

    corners = vertices[faces]
    repeated = (
        (corners[:, 0] == corners[:, 1]).all(1)
        | (corners[:, 1] == corners[:, 2]).all(1)
        | (corners[:, 2] == corners[:, 0]).all(1)
    )
    degenerate = repeated | ~(g11 * g22 - g12 * g12 > 0)
    excluded[degenerate] = DEGENERATE
    ill = ~degenerate & _ill_conditioned(g11, g12, g22, options)
    excluded[ill] = ILL_CONDITIONED
    boundary = boundary_faces(faces, len(vertices), options.boundary)
    excluded[boundary & (excluded == KEPT)] = BOUNDARY
    if len(faces) > 1 and boundary.all():
        warnings.warn(
            f"{mesh.name}: every face lies on the boundary, so DNE is 0; the mesh "
            "looks unwelded (each face with vertices of its own): merge duplicate "
            "vertices first",
            stacklevel=2,
        )

    kept_energy = np.where(excluded == KEPT, energy, 0.0)
    stored = mesh.normals if mesh.normals is not None else area_weighted_normals(vertices, faces)
    kappa = face_kappa(vertices, faces, stored, options.kappa_edges)
    convex_face = kappa > 0
    _mark_outliers(kept_energy, area, excluded, convex_face, options)
    kept_energy = np.where(excluded == KEPT, energy, 0.0)

    contribution = kept_energy * area
    scale = (
        1.0
        if options.centroid_size is None
        else (np.sqrt(((mesh.vertices - mesh.vertices.mean(0)) ** 2).sum()) / options.centroid_size)
    )
    return DNEResult(
        dne=float(contribution.sum()),
        convex=float(contribution[convex_face].sum()),
        concave=float(contribution[~convex_face].sum()),
        energy=np.where(excluded == KEPT, energy / scale**2, 0.0),
        area=area * scale**2,
        kappa=kappa,
        excluded=excluded,
        options=options,
    )


def _ill_conditioned(g11, g12, g22, options: DNEOptions) -> np.ndarray:
    if options.condition == "none":
        return np.zeros(len(g11), dtype=bool)
    det = g11 * g22 - g12 * g12
    with np.errstate(invalid="ignore", divide="ignore"):
        if options.condition == "rcond1":
            # 1 / rcond in the 1-norm, exactly: |G|_1 |G^-1|_1, G symmetric 2 x 2.
            norm = np.maximum(np.abs(g11) + np.abs(g12), np.abs(g12) + np.abs(g22))
            condition = norm * norm / np.abs(det)
        else:
            # 2-norm condition number: ratio of the eigenvalues of the symmetric G.
            half_trace = (g11 + g22) / 2
            spread = np.sqrt(((g11 - g22) / 2) ** 2 + g12 * g12)
            condition = (half_trace + spread) / (half_trace - spread)
    return ~(condition <= options.condition_limit)


def _mark_outliers(kept_energy, area, excluded, convex_face, options: DNEOptions) -> None:
    if options.outlier_percent == 0:
        return
    score = kept_energy * area if options.outlier_by == "energy_area" else kept_energy
    groups = (
        [np.ones(len(score), dtype=bool)]
        if options.outlier_mode == "pooled"
        else [convex_face, ~convex_face]
    )
    for group in groups:
        if not group.any():
            continue
        limit = np.percentile(score[group], 100 - options.outlier_percent)
        excluded[group & (excluded == KEPT) & (score > limit)] = OUTLIER


# doolkit 1.42's dne(): MASS::ginv keeps a singular value above sqrt(double epsilon) times
# the largest; doolkit's default range keeps the faces below the 99.9th percentile.
GINV_TOLERANCE = float(np.sqrt(np.finfo(np.float64).eps))
DOOLKIT_RANGE = 0.999


@dataclass(frozen=True)
class DoolkitDNEResult:
    """doolkit 1.42's `dne()`: `dne` is its total, sum(energy x area) rounded to 3
    decimals as it reports it (`unrounded` before rounding); `energy` the per-face vector
    it returns (0 on the boundary and at or above the range's quantile), `area` Rvcg's
    per-face areas, `excluded` why a face counts 0 (KEPT, BOUNDARY, OUTLIER), and
    `n_pseudo_inverse_faces` the faces whose G MASS::ginv inverts only in part (slivers)."""

    dne: float
    unrounded: float
    energy: np.ndarray
    area: np.ndarray
    excluded: np.ndarray
    n_pseudo_inverse_faces: int

    @property
    def n_faces(self) -> int:
        return len(self.energy)

    @property
    def n_boundary_faces(self) -> int:
        return int((self.excluded == BOUNDARY).sum())

    @property
    def n_outlier_faces(self) -> int:
        return int((self.excluded == OUTLIER).sum())


def doolkit_face_energy(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray):
    """trace(ginv(G) H) of every face, as doolkit computes it with MASS::ginv: G's inverse
    where its smaller eigenvalue exceeds `GINV_TOLERANCE` times the larger, otherwise the
    pseudo-inverse of its larger eigenvalue alone (v^T H v / lambda, v its unit
    eigenvector; 0 for G = 0). Returns (energy, pseudo-inverted mask)."""
    v1, v2, v3 = (vertices[faces[:, k]] for k in range(3))
    n1, n2, n3 = (normals[faces[:, k]] for k in range(3))
    b1, b2, c1, c2 = v2 - v1, v3 - v1, n2 - n1, n3 - n1
    g11, g12, g22 = (b1 * b1).sum(1), (b1 * b2).sum(1), (b2 * b2).sum(1)
    h11, h12, h22 = (c1 * c1).sum(1), (c1 * c2).sum(1), (c2 * c2).sum(1)
    half_trace = (g11 + g22) / 2
    largest = half_trace + np.sqrt(((g11 - g22) / 2) ** 2 + g12 * g12)
    determinant = g11 * g22 - g12 * g12
    with np.errstate(invalid="ignore", divide="ignore"):
        smallest = np.where(largest > 0, determinant / largest, 0.0)
        full = (g22 * h11 - 2 * g12 * h12 + g11 * h22) / determinant
        # The larger eigenvalue's eigenvector, from the row that loses the least.
        first = np.where(g11 >= g22, largest - g22, g12)
        second = np.where(g11 >= g22, g12, largest - g11)
        length = np.hypot(first, second)
        first, second = first / length, second / length
        partial = (first * first * h11 + 2 * first * second * h12 + second * second * h22) / largest
    pseudo = ~(smallest > GINV_TOLERANCE * largest)
    energy = np.where(pseudo, np.where(largest > 0, partial, 0.0), full)
    return np.nan_to_num(energy, nan=0.0), pseudo


def doolkit_dne(mesh: Mesh, value_range: float = DOOLKIT_RANGE) -> DoolkitDNEResult:
    """DNE as doolkit 1.42's `dne(mesh, range, total = TRUE)` computes it, on the mesh as
    Rvcg reads it (`dnekit.mesh.rvcg.rvcg_read`).

    Vertex normals are Rvcg's (`vcg_vertex_normals`: area-weighted, single precision),
    the energy `doolkit_face_energy` (no conditioning test), faces with a vertex on the
    boundary (doolkit's dkborder) and faces at or above R's `quantile(energy, range)` set
    to 0, the total the sum of energy x Rvcg's face area rounded to 3 decimals.

    Raises
    ------
    ParameterError
        When `value_range` is not in (0, 1].
    """
    from math import fsum

    from ..mesh.rvcg import vcg_face_areas, vcg_vertex_normals
    from ..numerics.rstats import r_quantile

    if not 0 < value_range <= 1:
        raise ParameterError(f"doolkit's DNE range lies in (0, 1], got {value_range}")
    vertices, faces = mesh.vertices, mesh.faces
    with np.errstate(over="ignore", invalid="ignore"):
        normals = vcg_vertex_normals(vertices, faces)
    if not np.isfinite(normals).all():
        raise MeshError(
            "the vertex normals overflow single precision, in which doolkit (Rvcg) computes "
            "them: rescale the mesh (to mm, say)",
            mesh.path,
        )
    energy, pseudo = doolkit_face_energy(vertices, faces, normals)
    excluded = np.full(len(faces), KEPT, dtype=np.int8)
    border = boundary_faces(faces, len(vertices), "vertex")
    energy[border] = 0.0
    excluded[border] = BOUNDARY
    outlier = energy >= r_quantile(energy, value_range)
    excluded[outlier & ~border] = OUTLIER
    energy[outlier] = 0.0
    area = vcg_face_areas(vertices, faces)
    total = fsum((energy * area).tolist())
    return DoolkitDNEResult(
        dne=round(total, 3),
        unrounded=total,
        energy=energy,
        area=area,
        excluded=excluded,
        n_pseudo_inverse_faces=int(pseudo.sum()),
    )
