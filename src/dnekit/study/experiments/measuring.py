"""What every experiment shares: a specimen's variant measured by every registered metric
(`measure`), its long rows (`variant_rows`, `METRIC_COLUMNS`), and the seed of each
replicate (`replicate_seed`: the configuration's seed, the specimen id, the replicate)."""

from __future__ import annotations

import hashlib
import warnings
from collections.abc import Sequence

import pandas as pd

from ...mesh.core import Mesh
from ...mesh.geometry import boundary_edges
from ...metrics.registry import METRICS, study_values
from ...presets import ORIENTATIONS, check_choice

METRIC_COLUMNS = (
    "specimen_id",
    "experiment",
    "variant",
    "replicate",
    "metric",
    "bandwidth",
    "value",
)


def replicate_seed(seed: int, specimen_id: str, replicate: int) -> int:
    """A seed that depends only on the configuration's seed, the specimen and the replicate
    (stable across runs and machines, unlike Python's hash()).

    Examples
    --------
    >>> replicate_seed(1, "a", 2) == replicate_seed(1, "a", 2) != replicate_seed(1, "a", 3)
    True
    """
    digest = hashlib.sha256(f"{seed}/{specimen_id}/{replicate}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


def upright(mesh: Mesh, orient: str) -> Mesh:
    """The crown as the orientation-dependent metrics measure it: turned by its cervical
    margin (``cervix``, `dnekit.mesh.orient`) or as it lies (``none``)."""
    from ...mesh.orient import cervix_orientation

    check_choice("orient", orient, ORIENTATIONS)
    return cervix_orientation(mesh).apply(mesh) if orient == "cervix" else mesh


def measure(
    mesh: Mesh, bandwidths: Sequence[float], distance: str, workers: int = 1, orient: str = "cervix"
) -> list[tuple[str, float, float]]:
    """(metric, bandwidth, value) of every metric of the registry (`dnekit.metrics`) with
    its default preset: ariaDNE at each bandwidth, the others with no bandwidth (NaN), the
    orientation-dependent ones on the crown turned `upright`.

    The metrics that do not apply to a closed surface (`Metric.not_applicable`: with the
    cervix orientation, every orientation-dependent one) are left out, with a warning.
    """
    closed = len(boundary_edges(mesh.faces)) == 0
    reasons = {name: metric.not_applicable(closed, orient) for name, metric in METRICS.items()}
    left_out = [name for name, reason in reasons.items() if reason is not None]
    if left_out:
        warnings.warn(
            f"{mesh.name}: a closed surface: {', '.join(left_out)} are left out "
            f"({'; '.join(sorted({reasons[name] for name in left_out}))})",
            stacklevel=2,
        )
    # A closed surface has no margin to turn it by; with orient none it is measured as it lies.
    oriented = None if closed and orient == "cervix" else upright(mesh, orient)
    names = [name for name in METRICS if name not in left_out]
    return study_values(mesh, oriented, bandwidths, names, distance=distance, workers=workers)


def variant_rows(specimen_id, experiment, variant, replicate, measured) -> list[dict]:
    """Long-format rows for one measured mesh variant."""
    return [
        {
            "specimen_id": specimen_id,
            "experiment": experiment,
            "variant": variant,
            "replicate": replicate,
            "metric": metric,
            "bandwidth": bandwidth,
            "value": value,
        }
        for metric, bandwidth, value in measured
    ]


def rows_table(rows: list[dict]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=METRIC_COLUMNS)
