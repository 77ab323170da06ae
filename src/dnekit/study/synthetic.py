"""Synthetic specimens: the paper's Delaunay sin-surfaces and synthetic molar crowns.

Everything made here is synthetic and labelled so: file names start with ``synthetic_``,
and the sample sheet's ``source`` column says ``synthetic``. The synthetic genera mirror the
design of the paper's platyrrhine sample (two folivores, two frugivores, two hard-object
feeders, one insectivore) but are not models of those genera.
"""

from __future__ import annotations

import csv
import io
import math
import shutil
import tempfile
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..mesh.formats import ply
from ..mesh.geometry import drop_unreferenced, rotation_about_z, rows_times, vertex_normals
from ..numerics import libm
from ..presets import check_choice
from ..writing import write_all_atomically

# The four main cusps on the unit disc of the footprint, and a fifth (distal) one.
CUSP_POSITIONS = ((0.42, 0.42), (0.42, -0.42), (-0.42, 0.42), (-0.42, -0.42), (-0.62, 0.0))
# Crests join these cusp pairs (mesial, distal, buccal and lingual edges of the crown).
CREST_PAIRS = ((0, 1), (2, 3), (0, 2), (1, 3))
# Where the side wall starts, as a share of the footprint radius.
WALL_START = 0.74


SIN_CONSTRUCTIONS = ("literal", "trimmed")
# The trimmed construction draws points this far beyond each side of the unit square.
SIN_MARGIN = 0.1


def sin_surface(n_points: int = 2000, seed: int = 0, construction: str = "literal") -> Mesh:
    """The paper's test surface z = 0.3 sin(2x) sin(2y) on 0 <= x, y <= 1, triangulated by
    Delaunay, faces wound towards +Z.

    ``literal`` is the paper's construction: `n_points` uniform points of the unit square
    and their Delaunay triangulation. Its convex hull is lined with long slivers that stand
    almost vertical once lifted onto the surface (docs/paper.md, "Delaunay sin-surfaces").
    ``trimmed`` avoids them: the same `n_points` in the square plus points of the same
    density in a margin of `SIN_MARGIN` around it, triangulated together, and only the
    triangles with all three corners in the square kept; so every triangle is an interior
    Delaunay triangle and the mesh's edge runs along the square (ragged, with no slivers).

    Examples
    --------
    >>> surface = sin_surface(500, seed=1)
    >>> surface.n_vertices, bool(surface.n_faces > 900)
    (500, True)
    >>> trimmed = sin_surface(500, seed=1, construction="trimmed")
    >>> bool(trimmed.vertices[:, :2].min() >= 0 and trimmed.vertices[:, :2].max() <= 1)
    True
    """
    if n_points < 3:
        raise ParameterError(f"a sin-surface needs at least 3 points, got {n_points}")
    check_choice("sin-surface construction", construction, SIN_CONSTRUCTIONS)
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0.0, 1.0, (n_points, 2))
    if construction == "trimmed":
        side = 1 + 2 * SIN_MARGIN
        pool = rng.uniform(
            -SIN_MARGIN, 1 + SIN_MARGIN, (int(np.ceil(n_points * (side**2 - 1) * 1.5)), 2)
        )
        outside = pool[((pool < 0) | (pool > 1)).any(axis=1)]
        margin = outside[: int(round(n_points * (side**2 - 1)))]
        triangles = Delaunay(np.vstack([xy, margin])).simplices.astype(np.int64)
        triangles = triangles[(triangles < n_points).all(axis=1)]
        xy, triangles, _ = drop_unreferenced(xy, triangles)
        faces = _upward(xy, triangles)
    else:
        faces = _upward(xy, Delaunay(xy).simplices.astype(np.int64))
    z = 0.3 * libm.sin(2 * xy[:, 0]) * libm.sin(2 * xy[:, 1])
    name = "synthetic_sin_surface" + ("" if construction == "literal" else f"_{construction}")
    return Mesh(np.column_stack([xy, z]), faces, path=name)


def _upward(xy: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (xy[faces[:, k]] for k in range(3))
    clockwise = (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    ) < 0
    faces = faces.copy()
    faces[clockwise] = faces[clockwise][:, ::-1]
    return faces


@dataclass(frozen=True)
class MolarParameters:
    """Shape of a synthetic molar crown (lengths in mm).

    Attributes
    ----------
    length : mesiodistal length of the footprint (an ellipse)
    width_ratio : buccolingual width over length
    crown_height : height of the occlusal basin rim above the cervical margin
    cusp_height : height of the cusps above the rim
    cusp_width : cusp radius as a share of the footprint radius
    cusp_sharpness : exponent p of exp(-(d / width)^p): near 1 pointed, 2 and up blunt
    n_cusps : 4 or 5
    basin_depth : depth of the central basin
    crest_height : height of the crests joining neighbouring cusps, as a share of the lower
        cusp's height (0 for none)
    crest_width : the crests' half-width (a Gaussian's), as a share of the footprint radius
    crenulation_amplitude : amplitude of fine ridges in the basin (0 for none)
    crenulation_waves : ridges across the footprint
    """

    length: float = 4.0
    width_ratio: float = 0.85
    crown_height: float = 1.4
    cusp_height: float = 0.6
    cusp_width: float = 0.38
    cusp_sharpness: float = 2.0
    n_cusps: int = 4
    basin_depth: float = 0.25
    crest_height: float = 0.2
    # Crests much narrower than a third of the footprint radius are knife-edges a few
    # triangles wide at 10,000 faces, which MorphoTester's fairing sharpens (it raised DNE
    # of the sharp-cusped genera by up to 18 %) where on real teeth it lowers DNE.
    crest_width: float = 0.32
    crenulation_amplitude: float = 0.0
    crenulation_waves: float = 14.0

    def __post_init__(self):
        if self.n_cusps not in (4, 5):
            raise ParameterError(f"n_cusps must be 4 or 5, got {self.n_cusps}")
        for name in (
            "length",
            "width_ratio",
            "crown_height",
            "cusp_width",
            "cusp_sharpness",
            "crest_width",
            "crenulation_waves",
        ):
            if not getattr(self, name) > 0:
                raise ParameterError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("cusp_height", "basin_depth", "crest_height", "crenulation_amplitude"):
            if getattr(self, name) < 0:
                raise ParameterError(f"{name} must not be negative, got {getattr(self, name)}")


def _crown_height(u, v, params: MolarParameters, cusps) -> np.ndarray:
    """Height of the occlusal surface above the cervical plane at footprint point (u, v)."""
    scale = params.length / 2
    height = np.full_like(u, params.crown_height)
    peaks = []
    for cu, cv in cusps:
        distance = np.hypot(u - cu, v - cv) / params.cusp_width
        # A small offset keeps the apex smooth however sharp the cusp.
        peaks.append(libm.exp(-libm.power(distance**2 + 0.01, params.cusp_sharpness / 2)))
        height = height + params.cusp_height * peaks[-1]
    for i, j in CREST_PAIRS:
        (ui, vi), (uj, vj) = cusps[i], cusps[j]
        along = np.clip(
            ((u - ui) * (uj - ui) + (v - vi) * (vj - vi)) / ((uj - ui) ** 2 + (vj - vi) ** 2), 0, 1
        )
        off = np.hypot(u - (ui + along * (uj - ui)), v - (vi + along * (vj - vi)))
        height = height + (
            params.crest_height * params.cusp_height * libm.exp(-((off / params.crest_width) ** 2))
        )
    radius = np.hypot(u, v)
    basin = libm.exp(-((radius / 0.4) ** 2))
    height = height - params.basin_depth * basin
    if params.crenulation_amplitude > 0:
        waves = params.crenulation_waves * np.pi
        ridges = libm.sin(waves * u) * libm.sin(waves * 0.8 * v + 0.3 * libm.sin(waves * 0.3 * u))
        height = height + params.crenulation_amplitude * ridges * basin
    return height * (scale / 2.0)


def _wall(rho: np.ndarray) -> np.ndarray:
    """1 on the occlusal table, falling to 0 at the cervical margin (1 - t^3: it joins the
    table smoothly and meets the margin steeply, with a finite slope that keeps the rings
    of vertices apart)."""
    t = np.clip((rho - WALL_START) / (1 - WALL_START), 0, 1)
    return 1 - t * t * t


@dataclass(frozen=True)
class Roughness:
    """Scan-like small-scale roughness: a seeded Gaussian random field of standard deviation
    `amplitude` and correlation length `correlation_length` (both in mm), added along the
    vertex normals. Real scans carry such texture (enamel microrelief, reconstruction
    noise), and smoothing removes it; a crown without it has nothing for smoothing to take.
    """

    amplitude: float = 0.0
    correlation_length: float = 0.1

    def __post_init__(self):
        if not (np.isfinite(self.amplitude) and self.amplitude >= 0):
            raise ParameterError(f"roughness amplitude must not be negative, got {self.amplitude}")
        if not (np.isfinite(self.correlation_length) and self.correlation_length > 0):
            raise ParameterError(
                f"roughness correlation length must be positive, got {self.correlation_length}"
            )


# Default roughness of the synthetic sample (docs/methods.md, "Synthetic specimens": chosen so that
# HC Laplacian and implicit fairing lower DNE as they do on real teeth).
DEFAULT_ROUGHNESS = Roughness(amplitude=0.011, correlation_length=0.12)
# Random Fourier modes of the roughness field: enough for a field indistinguishable from
# a Gaussian one at this scale.
ROUGHNESS_MODES = 256


def roughness_field(
    points: np.ndarray, roughness: Roughness, rng: np.random.Generator
) -> np.ndarray:
    """A Gaussian random field with squared-exponential covariance, sampled at `points`
    (random Fourier features: sqrt(2 / K) sum_k cos(w_k . x + phase_k), w_k ~ N(0, I / l^2)).

    Examples
    --------
    >>> x = np.random.default_rng(0).uniform(0, 50, (4000, 3))
    >>> field = roughness_field(x, Roughness(0.01, 0.1), np.random.default_rng(1))
    >>> bool(0.008 < field.std() < 0.012)
    True
    """
    frequencies = rng.normal(0.0, 1.0 / roughness.correlation_length, (ROUGHNESS_MODES, 3))
    phases = rng.uniform(0.0, 2 * np.pi, ROUGHNESS_MODES)
    waves = libm.cos(rows_times(points, frequencies) + phases)
    return roughness.amplitude * np.sqrt(2.0 / ROUGHNESS_MODES) * waves.sum(axis=1)


def synthetic_molar(
    params: MolarParameters,
    n_faces: int = 60_000,
    seed: int = 0,
    place: bool = True,
    roughness: Roughness | None = None,
) -> Mesh:
    """An open crown surface like a segmented enamel cap.

    The footprint is an ellipse; the occlusal surface carries the cusps, crests, basin and
    crenulations of `params`; the side wall falls to the cervical margin, which is the open
    boundary. Vertices lie on rings of equal spacing along the crown's profile, so the
    triangles are near-uniform in 3D; there are at least `n_faces` of them (about 1 %
    more). With `place`, the crown is turned about Z by a random angle and moved by a
    random translation (seeded): ariaDNE and DNE do not depend on either, and the
    occlusal plane stays in XY so that RFI and OPCR remain meaningful. `roughness` (none by
    default) adds a seeded scan-like texture along the vertex normals (`Roughness`).

    Raises
    ------
    ParameterError
        When `n_faces` is too small to resolve the shape (an edge must be at most a quarter
        of the crenulation wavelength and of the cusp radius).
    """
    rng = np.random.default_rng(seed)
    scale = params.length / 2
    finest = params.cusp_width * scale
    if params.crenulation_amplitude > 0:
        finest = min(finest, 2 * scale / params.crenulation_waves)
    cusps = CUSP_POSITIONS[: params.n_cusps]

    # Profile of the mean crown along the normalized radius: arc length sets the rings.
    rho = np.linspace(0, 1, 4001)
    mean_radius = scale * (1 + params.width_ratio) / 2
    profile = _wall(rho) * params.crown_height * (scale / 2.0)
    arc = np.r_[0, np.cumsum(np.hypot(np.diff(rho) * mean_radius, np.diff(profile)))]
    swept = np.trapezoid(2 * np.pi * mean_radius * rho, arc)
    # A little denser than n_faces / 2 vertices: the rim has fewer faces per vertex.
    spacing = np.sqrt(swept / (1.01 * n_faces / 2))
    if spacing > finest / 4:
        needed = int(np.ceil(2 * swept / (finest / 4) ** 2))
        raise ParameterError(
            f"{n_faces} faces cannot resolve this crown: it needs at least "
            f"{needed} (an edge of at most {finest / 4:.3g} mm)"
        )
    rings = np.interp(
        np.arange(1, int(round(arc[-1] / spacing)) + 1) * arc[-1] / round(arc[-1] / spacing),
        arc,
        rho,
    )
    u, v = [np.zeros(1)], [np.zeros(1)]
    for ring in rings:
        count = max(6, int(round(2 * np.pi * mean_radius * ring / spacing)))
        angle = rng.uniform(0, 2 * np.pi) + np.arange(count) * 2 * np.pi / count
        u.append(ring * libm.cos(angle))
        v.append(ring * libm.sin(angle))
    u, v = np.concatenate(u), np.concatenate(v)
    # Triangulate in "unrolled" polar coordinates (arc length along the profile, angle):
    # there the rings are evenly spaced on the steep wall too, so Delaunay's triangles are
    # near-equilateral on the crown itself, not only in the XY plane.
    radius = np.interp(np.hypot(u, v), rho, arc)
    theta = libm.arctan2(v, u)
    unrolled = np.column_stack([radius * libm.cos(theta), radius * libm.sin(theta)])
    faces = _upward(unrolled, Delaunay(unrolled).simplices.astype(np.int64))
    z = _wall(np.hypot(u, v)) * _crown_height(u, v, params, cusps)
    vertices = np.column_stack([scale * u, scale * params.width_ratio * v, z])
    if roughness is not None and roughness.amplitude > 0:
        field = roughness_field(vertices, roughness, rng)
        vertices = vertices + field[:, None] * vertex_normals(vertices, faces)
    if place:
        turn = rng.uniform(0, 2 * np.pi)
        rotation = rotation_about_z(turn)
        vertices = rows_times(vertices, rotation) + rng.uniform(-10, 10, 3)
    return Mesh(vertices, faces, path="synthetic_molar")


# Seven synthetic genera mirroring the paper's diet design.
GENERA = {
    "synthetic_alouatta": (
        "folivore",
        MolarParameters(
            cusp_height=0.95,
            cusp_width=0.36,
            cusp_sharpness=1.3,
            basin_depth=0.45,
            crest_height=0.6,
            n_cusps=4,
        ),
    ),
    "synthetic_brachyteles": (
        "folivore",
        MolarParameters(
            cusp_height=1.0,
            cusp_width=0.36,
            cusp_sharpness=1.4,
            basin_depth=0.4,
            crest_height=0.55,
            n_cusps=5,
        ),
    ),
    "synthetic_ateles": (
        "frugivore",
        MolarParameters(
            cusp_height=0.45,
            cusp_width=0.46,
            cusp_sharpness=2.4,
            basin_depth=0.15,
            crest_height=0.1,
            n_cusps=4,
        ),
    ),
    "synthetic_callicebus": (
        "frugivore",
        MolarParameters(
            cusp_height=0.55,
            cusp_width=0.44,
            cusp_sharpness=2.2,
            basin_depth=0.18,
            crest_height=0.12,
            n_cusps=4,
        ),
    ),
    "synthetic_chiropotes": (
        "hard-object",
        MolarParameters(
            cusp_height=0.3,
            cusp_width=0.5,
            cusp_sharpness=3.0,
            basin_depth=0.1,
            crest_height=0.05,
            n_cusps=4,
            crenulation_amplitude=0.07,
            crenulation_waves=7.0,
        ),
    ),
    "synthetic_pithecia": (
        "hard-object",
        MolarParameters(
            cusp_height=0.32,
            cusp_width=0.5,
            cusp_sharpness=2.6,
            basin_depth=0.1,
            crest_height=0.25,
            n_cusps=4,
        ),
    ),
    "synthetic_saimiri": (
        "insectivore",
        MolarParameters(
            length=3.0,
            cusp_height=0.85,
            cusp_width=0.34,
            cusp_sharpness=1.6,
            basin_depth=0.5,
            crest_height=0.3,
            n_cusps=4,
        ),
    ),
}

# Individual variation: each shape parameter varies by this log-normal spread.
INDIVIDUAL_SPREAD = 0.07
_VARYING = (
    "length",
    "width_ratio",
    "crown_height",
    "cusp_height",
    "cusp_width",
    "cusp_sharpness",
    "basin_depth",
    "crest_height",
    "crenulation_amplitude",
)


def individual(params: MolarParameters, rng: np.random.Generator) -> MolarParameters:
    """One individual drawn around a genus's parameters."""
    changes = {
        name: getattr(params, name) * math.exp(rng.normal(0, INDIVIDUAL_SPREAD))
        for name in _VARYING
    }
    return replace(params, **changes)


SAMPLE_COLUMNS = ("specimen_id", "path", "genus", "diet", "source")


def synthetic_sample(
    out_dir,
    seed: int,
    individuals: int = 10,
    n_faces: int = 60_000,
    roughness: Roughness = DEFAULT_ROUGHNESS,
) -> Path:
    """Write the synthetic sample (7 genera x `individuals` molars) as binary PLY files and
    a sample sheet ``synthetic_specimens.tsv``; return the sheet's path. Every molar gets
    its own seeded `roughness` (`DEFAULT_ROUGHNESS` unless told otherwise).

    The sheet has the columns specimen_id, path (relative to the sheet), genus, diet,
    source (= synthetic), and one column per shape parameter.
    """
    if individuals < 1:
        raise ParameterError(f"individuals must be at least 1, got {individuals}")
    out_dir = Path(out_dir)
    created = _writable_folder(out_dir)  # before the work, not after it
    try:
        return _write_sample(out_dir, seed, individuals, n_faces, roughness)
    except BaseException:
        if created:  # leave no empty folder behind either
            shutil.rmtree(out_dir, ignore_errors=True)
        raise


def _writable_folder(folder: Path) -> bool:
    """Make sure files can be written in `folder` (making it if need be); whether it was
    made here."""
    from ..writing import file_kind

    kind = file_kind(folder)
    if kind not in (None, "directory"):
        raise ParameterError(f"{folder}: is a {kind}, not a folder to write the sample in")
    if folder.exists() and not folder.is_dir():
        raise ParameterError(f"{folder}: is a file, not a folder to write the sample in")
    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        if created:
            shutil.rmtree(folder, ignore_errors=True)
        raise ParameterError(
            f"{folder}: cannot write the sample there ({error.strerror})"
        ) from None
    return created


def _write_sample(out_dir, seed, individuals, n_faces, roughness) -> Path:
    rows, meshes = [], {}
    # Every molar is made before any is written: a molar that cannot be made at this face
    # count stops the whole sample, with its name, and leaves no part of it behind.
    for genus_number, (genus, (diet, params)) in enumerate(GENERA.items()):
        for number in range(1, individuals + 1):
            rng = np.random.default_rng([seed, genus_number, number])
            shape = individual(params, rng)
            specimen = f"{genus}_{number:02d}"
            try:
                meshes[specimen] = synthetic_molar(
                    shape, n_faces, seed=int(rng.integers(2**31)), roughness=roughness
                )
            except ParameterError as error:
                raise ParameterError(f"synthetic molar {specimen}: {error}") from None
            rows.append(
                {
                    "specimen_id": specimen,
                    "path": f"{specimen}.ply",
                    "genus": genus,
                    "diet": diet,
                    "source": "synthetic",
                    **asdict(shape),
                }
            )
    buffer = io.StringIO()
    writer = csv.DictWriter(
        buffer,
        fieldnames=list(SAMPLE_COLUMNS) + [f.name for f in fields(MolarParameters)],
        delimiter="\t",
        lineterminator="\n",
    )
    writer.writeheader()
    writer.writerows(rows)
    sheet = out_dir / "synthetic_specimens.tsv"
    # Every molar and the sheet, all or none (a full disk leaves no part of the sample).
    write_all_atomically(
        [(out_dir / f"{specimen}.ply", ply.encode(mesh)) for specimen, mesh in meshes.items()]
        + [(sheet, buffer.getvalue().encode())]
    )
    return sheet
