"""The study's perturbations of one specimen: triangle count, noise, smoothing and its series,
the boundary's energy, the diet sample, published protocols, the bandwidth profile and the
synthetic sin-surfaces. Each returns the long rows of its variants."""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ...errors import ParameterError
from ...mesh.core import Mesh
from ...mesh.geometry import boundary_vertices
from ...metrics.ariadne import ariadne
from ...metrics.dne import dne
from ...prep.decimation import decimate
from ...prep.noise import add_uniform_noise
from ...prep.smoothing import smooth
from .measuring import measure, replicate_seed, variant_rows


def triangle_count(
    mesh: Mesh,
    specimen_id: str,
    levels: Sequence[int],
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """Decimate to each face count (from the full mesh each time) and measure.

    Levels above the mesh's own face count are left out with a warning (a decimation
    cannot add faces, and measuring the same mesh under several levels would shrink the
    CV); fewer than two levels left is an error.
    """
    usable = [level for level in levels if level <= mesh.n_faces]
    if len(usable) < 2:
        raise ParameterError(
            f"specimen {specimen_id} has {mesh.n_faces} faces: the triangle-count levels "
            f"{list(levels)} leave fewer than two at or below that"
        )
    if len(usable) < len(levels):
        warnings.warn(
            f"specimen {specimen_id} has {mesh.n_faces} faces: triangle-count levels "
            f"{[level for level in levels if level > mesh.n_faces]} left out",
            stacklevel=2,
        )
    rows = []
    for level in usable:
        variant = mesh if level == mesh.n_faces else decimate(mesh, level)
        rows += variant_rows(
            specimen_id,
            "triangle_count",
            f"{level}_faces",
            0,
            measure(variant, bandwidths, distance, workers=workers, orient=orient),
        )
    return rows


def noise(
    mesh: Mesh,
    specimen_id: str,
    replicates: int,
    seed: int,
    amplitude: float,
    frame: str,
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """Measure `replicates` copies with seeded uniform noise."""
    rows = []
    for replicate in range(replicates):
        variant = add_uniform_noise(
            mesh, amplitude, replicate_seed(seed, specimen_id, replicate), frame
        )
        rows += variant_rows(
            specimen_id,
            "noise",
            f"uniform_{amplitude:g}_{frame}",
            replicate,
            measure(variant, bandwidths, distance, workers=workers, orient=orient),
        )
    return rows


def smoothed(mesh: Mesh, protocol: dict) -> Mesh:
    """The mesh smoothed by a protocol {method, iterations, and optionally step and mu}."""
    return smooth(
        mesh,
        protocol["method"],
        protocol["iterations"],
        protocol.get("step"),
        protocol.get("mu", -0.53),
    )


def smoothing(
    mesh: Mesh,
    specimen_id: str,
    protocols: dict,
    bandwidth: float,
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """The raw mesh and one smoothed copy per protocol {name: {method, iterations, ...}}."""
    rows = variant_rows(
        specimen_id,
        "smoothing",
        "raw",
        0,
        measure(mesh, [bandwidth], distance, workers=workers, orient=orient),
    )
    for name, protocol in protocols.items():
        rows += variant_rows(
            specimen_id,
            "smoothing",
            name,
            0,
            measure(
                smoothed(mesh, protocol), [bandwidth], distance, workers=workers, orient=orient
            ),
        )
    return rows


def smoothing_series(
    mesh: Mesh,
    specimen_id: str,
    protocol: dict,
    iterations: Sequence[int],
    bandwidth: float,
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """The raw mesh and one copy smoothed for each iteration count (from the raw mesh), by
    a protocol {method, and optionally step and mu}."""
    rows = variant_rows(
        specimen_id,
        "smoothing_series",
        "0",
        0,
        measure(mesh, [bandwidth], distance, workers=workers, orient=orient),
    )
    for count in iterations:
        rows += variant_rows(
            specimen_id,
            "smoothing_series",
            str(count),
            0,
            measure(
                smoothed(mesh, {**protocol, "iterations": count}),
                [bandwidth],
                distance,
                workers=workers,
                orient=orient,
            ),
        )
    return rows


def boundary_energy(
    mesh: Mesh, specimen_id: str, bandwidth: float, distance: str, workers: int = 1
) -> pd.DataFrame:
    """Relative energy of every face that touches the boundary, for ariaDNE and DNE.

    A face's ariaDNE energy is the mean of its three vertices' local energies (ariaDNE is
    defined on vertices); its DNE energy is e * area with boundary discard `none` (molaR
    defaults otherwise). Each is divided by the mean over all faces of the cleaned mesh.
    """
    from ...inspection.energies import face_energies

    energies = face_energies(mesh, bandwidth, distance, workers, boundary="none")
    clean, aria, dne_face = energies.clean, energies.ariadne, energies.dne
    touching = boundary_vertices(clean.faces, clean.n_vertices)[clean.faces].any(axis=1)
    faces = np.flatnonzero(touching)
    return pd.DataFrame(
        {
            "specimen_id": specimen_id,
            "face": np.tile(faces, 2),
            "metric": np.repeat(["ariadne", "dne"], len(faces)),
            "relative_energy": np.r_[aria[faces] / aria.mean(), dne_face[faces] / dne_face.mean()],
        }
    )


def diet(
    mesh: Mesh,
    specimen_id: str,
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """Every metric of the prepared specimen (`measure`): ariaDNE at every bandwidth, the
    orientation-dependent metrics on the crown turned by its cervical margin
    (`orient="cervix"`) or as it lies (``none``)."""
    return variant_rows(
        specimen_id,
        "diet",
        "prepared",
        0,
        measure(mesh, bandwidths, distance, workers=workers, orient=orient),
    )


def protocols(
    mesh: Mesh,
    specimen_id: str,
    names: Sequence[str],
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """The raw mesh prepared by each registered protocol (`dnekit.prep.protocols`; variant: the
    protocol's name) and measured with every metric at its default preset: only the
    preparation differs between the variants, never how they are measured."""
    from ...prep.protocols import apply_protocol

    rows = []
    for name in names:
        prepared, _ = apply_protocol(mesh, name)
        rows += variant_rows(
            specimen_id,
            "protocols",
            name,
            0,
            measure(prepared, bandwidths, distance, workers=workers, orient=orient),
        )
    return rows


def eps_profile(
    mesh: Mesh, specimen_id: str, bandwidths: Sequence[float], distance: str, workers: int = 1
) -> list[dict]:
    """ariaDNE of the prepared specimen at every bandwidth of the profile, one pass."""
    return variant_rows(
        specimen_id,
        "eps_profile",
        "prepared",
        0,
        [
            ("ariadne", r.bandwidth, r.total)
            for r in ariadne(mesh, bandwidths, distance, workers=workers)
        ],
    )


# A vertex of the sin-surface with ariaDNE curvature above this is one that a hull sliver
# tilted (the surface's own curvature stays below 0.01 at the study's bandwidths).
SLIVER_CURVATURE = 0.1

AFFECTED_COLUMNS = (
    "specimen_id",
    "experiment",
    "replicate",
    "bandwidth",
    "max_curvature",
    "n_affected_vertices",
)


def sin_surfaces(
    construction: str,
    points: int,
    surfaces: int,
    noisy_copies: int,
    amplitude: float,
    seed: int,
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
) -> tuple[list[dict], pd.DataFrame]:
    """The sin-surface experiments for one construction (`dnekit.study.synthetic.sin_surface`):
    `surfaces` re-triangulated surfaces (experiment ``remeshing``) and `noisy_copies` of the
    first one with U[-amplitude, amplitude] noise in the surface's own units (``noise``).

    The seeds do not depend on the construction, so both constructions share the points in
    the unit square. Also returns, per mesh and bandwidth, the largest vertex curvature and
    how many vertices exceed `SLIVER_CURVATURE`.
    """
    from ..synthetic import sin_surface

    rows, affected = [], []

    def measured(mesh, experiment, variant, replicate):
        results = ariadne(mesh, bandwidths, distance, workers=workers)
        values = [("ariadne", r.bandwidth, r.total) for r in results]
        values.append(("dne", np.nan, dne(mesh, preset="molar").dne))
        rows.extend(variant_rows(mesh.path, experiment, variant, replicate, values))
        affected.extend(
            {
                "specimen_id": mesh.path,
                "experiment": experiment,
                "replicate": replicate,
                "bandwidth": r.bandwidth,
                "max_curvature": float(r.curvature.max()),
                "n_affected_vertices": int((r.curvature > SLIVER_CURVATURE).sum()),
            }
            for r in results
        )

    for replicate in range(surfaces):
        measured(
            sin_surface(points, replicate_seed(seed, "sin", replicate), construction),
            "remeshing",
            "delaunay",
            replicate,
        )
    base = sin_surface(points, replicate_seed(seed, "sin", 0), construction)
    for replicate in range(noisy_copies):
        noisy = add_uniform_noise(
            base, amplitude, replicate_seed(seed, "sin-noise", replicate), frame="raw"
        )
        measured(noisy, "noise", f"uniform_{amplitude:g}_raw", replicate)
    return rows, pd.DataFrame(affected, columns=AFFECTED_COLUMNS)
