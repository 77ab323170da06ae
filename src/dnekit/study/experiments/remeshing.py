"""Re-meshing experiments: the paper's re-meshing (decimation to a count, then re-meshed), the
correspondence transfers of measured values, and the re-meshing quality sweep."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ...mesh.core import Mesh
from ...mesh.geometry import norm
from ...prep.hausdorff import SampledSurface, hausdorff_distance
from ...prep.remeshing import remesh
from .measuring import measure, replicate_seed, variant_rows

if TYPE_CHECKING:  # the correspondence module (scipy) loads only where it is used
    from ...prep.correspondence import CrownMap, Transfer


def remeshing(
    mesh: Mesh,
    specimen_id: str,
    replicates: int,
    seed: int,
    method: str,
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> list[dict]:
    """Measure `replicates` seeded re-meshings of the same surface (`isotropic` or
    `poisson`; see `correspondence_remeshing` for the paper's method)."""
    rows = []
    for replicate in range(replicates):
        variant = remesh(mesh, replicate_seed(seed, specimen_id, replicate), method)
        rows += variant_rows(
            specimen_id,
            "remeshing",
            method,
            replicate,
            measure(variant, bandwidths, distance, workers=workers, orient=orient),
        )
    return rows


TRANSFER_COLUMNS = (
    "specimen_id",
    "donor_id",
    "n_vertices",
    "n_faces",
    "angle_degrees",
    "reflected",
    "misfit",
    "hausdorff_over_diagonal",
    "n_folded_faces",
    "n_snapped_vertices",
)


def measured_transfers(
    mesh: Mesh,
    specimen_id: str,
    experiment: str,
    transfers: Iterable[tuple[str, int, Transfer, dict]],
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> tuple[list[dict], list[dict]]:
    """The rows of a specimen's own mesh (variant ``self``) and of each transfer onto it,
    given as (variant, replicate, transfer, description), in that order; and each
    description with the transfer's symmetric Hausdorff distance over the specimen's
    bounding-box diagonal added (``hausdorff_over_diagonal``)."""
    rows = variant_rows(
        specimen_id,
        experiment,
        "self",
        0,
        measure(mesh, bandwidths, distance, workers=workers, orient=orient),
    )
    diagonal = norm(np.ptp(mesh.vertices, axis=0))
    surface = SampledSurface(mesh)  # its samples and tree, once for all transfers
    described = []
    for variant, replicate, moved, description in transfers:
        rows += variant_rows(
            specimen_id,
            experiment,
            variant,
            replicate,
            measure(moved.mesh, bandwidths, distance, workers=workers, orient=orient),
        )
        distance_over_diagonal = hausdorff_distance(surface, moved.mesh) / diagonal
        described.append({**description, "hausdorff_over_diagonal": distance_over_diagonal})
    return rows, described


def correspondence_remeshing(
    mesh: Mesh,
    specimen_id: str,
    donors: dict[str, Mesh | CrownMap],
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> tuple[list[dict], pd.DataFrame]:
    """The paper's re-meshing: the specimen's own mesh (variant ``self``) and one mesh per
    donor, the donor's triangles carried onto this specimen's surface (a donor given as its
    mesh, or as its crown map, made once for all the specimens it is carried onto).

    Returns the metric rows and one row per donor describing the transfer (turn, mirror,
    misfit, symmetric Hausdorff distance over the bounding-box diagonal, folded faces).
    """
    from ...prep.correspondence import crown_map, transfer

    target = crown_map(mesh, "target")  # its map and point location, once for all donors

    def transfers():
        for replicate, donor_id in enumerate(sorted(donors), start=1):
            moved = transfer(donors[donor_id], target)
            yield (
                donor_id,
                replicate,
                moved,
                {
                    "specimen_id": specimen_id,
                    "donor_id": donor_id,
                    "n_vertices": moved.mesh.n_vertices,
                    "n_faces": moved.mesh.n_faces,
                    "angle_degrees": moved.angle_degrees,
                    "reflected": moved.reflected,
                    "misfit": moved.misfit,
                    "n_folded_faces": moved.n_folded_faces,
                    "n_snapped_vertices": moved.n_snapped_vertices,
                },
            )

    rows, described = measured_transfers(
        mesh, specimen_id, "remeshing", transfers(), bandwidths, distance, workers, orient
    )
    return rows, pd.DataFrame(described, columns=TRANSFER_COLUMNS)


QUALITY_COLUMNS = (
    "specimen_id",
    "donor_id",
    "map",
    "fold_level",
    "n_faces",
    "n_injected_folds",
    "n_folded_faces",
    "fold_fraction",
    "hausdorff_over_diagonal",
)


def quality_variant(map_method: str, fold_level: float) -> str:
    """The metric rows' variant of one map and fold level ('stretch@0.01').

    Examples
    --------
    >>> quality_variant("harmonic", 0.003)
    'harmonic@0.003'
    """
    return f"{map_method}@{fold_level:g}"


def remeshing_quality(
    mesh: Mesh,
    specimen_id: str,
    donors: dict[str, Mesh],
    maps: Sequence[str],
    fold_levels: Sequence[float],
    seed: int,
    bandwidths: Sequence[float],
    distance: str,
    workers: int = 1,
    orient: str = "cervix",
) -> tuple[list[dict], pd.DataFrame]:
    """The paper's re-meshing (`correspondence_remeshing`) degraded step by step: for each
    disk map (``stretch``, today's; ``harmonic``) and fold level, every donor's triangles
    carried onto the specimen with that fraction of them turned over in the map
    (`dnekit.prep.correspondence.inject_folds`, seeded by specimen, donor, map and level) before
    they land. Variant ``self`` is the specimen's own mesh (once); a transfer's variant is
    `quality_variant`, its replicate the donor's place, as in the re-meshing experiment, so
    that ``stretch@0`` is that experiment's transfers exactly.

    Returns the metric rows and one row per transfer: its map, level, the folds injected
    and measured (faces whose normal points against the surface under them) and the
    symmetric Hausdorff distance over the bounding-box diagonal.
    """
    from ...prep.correspondence import best_turn, crown_map, transfer

    def transfers():
        for map_method in maps:
            target = crown_map(mesh, "target", map_method)
            for replicate, donor_id in enumerate(sorted(donors), start=1):
                donor = crown_map(donors[donor_id], "donor", map_method)
                turn = best_turn(donor, target)  # one search for every level
                for level in fold_levels:
                    folds = int(round(level * len(donor.faces)))
                    seed_of = replicate_seed(seed, f"{specimen_id}/{donor_id}/{map_method}", folds)
                    moved = transfer(donor, target, folds=folds, seed=seed_of, turn=turn)
                    yield (
                        quality_variant(map_method, level),
                        replicate,
                        moved,
                        {
                            "specimen_id": specimen_id,
                            "donor_id": donor_id,
                            "map": map_method,
                            "fold_level": level,
                            "n_faces": moved.mesh.n_faces,
                            "n_injected_folds": moved.n_injected_folds,
                            "n_folded_faces": moved.n_folded_faces,
                            "fold_fraction": moved.n_folded_faces / moved.mesh.n_faces,
                        },
                    )

    rows, described = measured_transfers(
        mesh, specimen_id, "remeshing_quality", transfers(), bandwidths, distance, workers, orient
    )
    return rows, pd.DataFrame(described, columns=QUALITY_COLUMNS)
