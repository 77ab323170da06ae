"""The experiments of the ariaDNE robustness study, and their registry.

Each experiment takes one specimen's mesh and returns long-format rows (one per mesh
variant, metric and bandwidth): the workflow runs one job per specimen and experiment and
concatenates the rows into results/metrics.csv. Every random draw is seeded from the
configuration's seed, the specimen id and the replicate number (`replicate_seed`).

`EXPERIMENTS` lists them for the workflow (one rule each), the tables and the figures: an
experiment registered there (`register`, with `run` of the shared signature
``run(mesh, specimen_id, settings, context) -> {output name: table}``) gets its rule, its
rows in results/metrics.csv and, if it is a coefficient-of-variation perturbation
(``cv=True``), its column of Table 1, its supplementary CV table and its place in the
robustness ranking, with no other change.
"""

from __future__ import annotations

import hashlib
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .ariadne import ariadne
from .dne import dne
from .errors import ParameterError
from .geometry import boundary_edges, boundary_vertices, norm
from .mesh import Mesh
from .metrics import METRICS, study_values
from .prep import SampledSurface, add_uniform_noise, decimate, hausdorff_distance, remesh, smooth
from .presets import ORIENTATIONS, check_choice

if TYPE_CHECKING:  # the correspondence module (scipy) loads only where it is used
    from .correspondence import CrownMap, Transfer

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
    margin (``cervix``, `dnekit.orient`) or as it lies (``none``)."""
    from .orient import cervix_orientation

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
    from .correspondence import crown_map, transfer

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
    (`dnekit.correspondence.inject_folds`, seeded by specimen, donor, map and level) before
    they land. Variant ``self`` is the specimen's own mesh (once); a transfer's variant is
    `quality_variant`, its replicate the donor's place, as in the re-meshing experiment, so
    that ``stretch@0`` is that experiment's transfers exactly.

    Returns the metric rows and one row per transfer: its map, level, the folds injected
    and measured (faces whose normal points against the surface under them) and the
    symmetric Hausdorff distance over the bounding-box diagonal.
    """
    from .correspondence import best_turn, crown_map, transfer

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
    from .energies import face_energies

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
    """The raw mesh prepared by each registered protocol (`dnekit.protocols`; variant: the
    protocol's name) and measured with every metric at its default preset: only the
    preparation differs between the variants, never how they are measured."""
    from .protocols import apply_protocol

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
    """The sin-surface experiments for one construction (`dnekit.synthetic.sin_surface`):
    `surfaces` re-triangulated surfaces (experiment ``remeshing``) and `noisy_copies` of the
    first one with U[-amplitude, amplitude] noise in the surface's own units (``noise``).

    The seeds do not depend on the construction, so both constructions share the points in
    the unit square. Also returns, per mesh and bandwidth, the largest vertex curvature and
    how many vertices exceed `SLIVER_CURVATURE`.
    """
    from .synthetic import sin_surface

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


# --- The registry --------------------------------------------------------------------------


@dataclass(frozen=True)
class Context:
    """What every experiment job is given besides its mesh and its own settings: the study's
    distance, orientation, seed and bandwidths (config.yaml's top level), the threads it may
    use, and the donor meshes of an experiment with ``uses_donors`` (their crown maps, from
    `correspondence.read_donor_map`, with ``donor_maps``)."""

    distance: str = "geodesic"
    orient: str = "cervix"
    seed: int = 0
    bandwidths: tuple[float, ...] = (0.08,)
    workers: int = 1
    donors: dict[str, Mesh | CrownMap] = field(default_factory=dict)


def every_specimen(specimens: pd.DataFrame, settings: dict) -> list[str]:
    return specimens.specimen_id.tolist()


def first_of_each_genus(specimens: pd.DataFrame, settings: dict) -> list[str]:
    """One specimen per genus, the first listed (the paper's Table 2: one molar per genus)."""
    return specimens.groupby("genus", sort=True).specimen_id.first().tolist()


def first_specimen(specimens: pd.DataFrame, settings: dict) -> list[str]:
    return specimens.specimen_id.iloc[:1].tolist()


def first_of_genera(specimens: pd.DataFrame, settings: dict) -> list[str]:
    """The first specimen of each of the first ``settings["genera"]`` genera (None: every
    genus), in the sheet's order, so that a specimen added at the end of the sheet changes
    none of them."""
    firsts = specimens.drop_duplicates("genus").specimen_id.tolist()
    return firsts[: settings.get("genera")]


def first_specimens(specimens: pd.DataFrame, settings: dict) -> list[str]:
    """The first ``settings["specimens"]`` specimens of the sheet."""
    return specimens.specimen_id.iloc[: settings["specimens"]].tolist()


Run = Callable[[Mesh, str, dict, Context], dict[str, pd.DataFrame]]


@dataclass(frozen=True)
class Experiment:
    """One experiment of the study, as the workflow, the tables and the figures see it.

    `run(mesh, specimen_id, settings, context)` returns one table per name of `outputs`;
    its first output ("rows") holds `METRIC_COLUMNS` rows when `metric_rows` (they go into
    results/metrics.csv). `settings` is ``config["experiments"][config_key]``.
    """

    name: str
    run: Run
    label: str  # how tables, figures and the report name it
    config_key: str | None = None  # its settings in config.yaml (None: `name`)
    cv: bool = False  # a perturbation compared by coefficient of variation
    reads: str = "prepared"  # "prepared" (cleaned, decimated) or "raw" mesh
    outputs: tuple[str, ...] = ("rows",)
    metric_rows: bool = True
    specimens: Callable[[pd.DataFrame, dict], list[str]] = every_specimen
    uses_donors: bool = False  # given other specimens' prepared meshes (re-meshing)
    # Given the donors' crown maps in place of their meshes (`correspondence.read_donor_map`):
    # rule prepare makes each specimen's once, for every specimen it is carried onto.
    donor_maps: bool = False
    runtime_minutes: int = 60  # a cluster job's time limit
    # (check row of `dnekit.check`, settings) -> why this specimen cannot be used, or None:
    # what the study's check of every specimen asks before any job (`dnekit.sheet_check`).
    requires: Callable[[dict, dict], str | None] | None = None
    # settings -> what is wrong with them, or None: asked before any job of the study.
    settings_problem: Callable[[dict], str | None] | None = None

    @property
    def settings_key(self) -> str:
        return self.config_key or self.name

    def runs_on(self, specimens: pd.DataFrame, settings: dict) -> list[str]:
        """The specimens its jobs run on: `specimens`'s choice, none where the settings
        say ``run: false`` (an experiment a profile leaves to another)."""
        if settings.get("run", True) is False:
            return []
        return self.specimens(specimens, settings)


EXPERIMENTS: dict[str, Experiment] = {}


def register(experiment: Experiment) -> Experiment:
    """Add an experiment to the registry (a plugin or a test can register one of its own)."""
    if experiment.name in EXPERIMENTS:
        raise ValueError(f"experiment {experiment.name} is registered twice")
    if experiment.reads not in ("prepared", "raw"):
        raise ValueError(f"experiment {experiment.name}: reads must be prepared or raw")
    if not experiment.outputs or experiment.outputs[0] != "rows":
        raise ValueError(f"experiment {experiment.name}: its first output must be 'rows'")
    EXPERIMENTS[experiment.name] = experiment
    return experiment


def unregister(name: str) -> None:
    EXPERIMENTS.pop(name)


def lookup(name: str) -> Experiment:
    """The registered experiment `name`; an unknown name is an error, never a default."""
    try:
        return EXPERIMENTS[name]
    except KeyError:
        raise ParameterError(
            f"no experiment {name!r} is registered (known: {', '.join(EXPERIMENTS)})"
        ) from None


def cv_experiments() -> list[str]:
    """The coefficient-of-variation perturbations, in the registry's order (Table 1's)."""
    return [name for name, experiment in EXPERIMENTS.items() if experiment.cv]


def rows_table(rows: list[dict]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=METRIC_COLUMNS)


def _rows(experiment, *arguments) -> dict[str, pd.DataFrame]:
    """An experiment's rows as its one output."""
    return {"rows": rows_table(experiment(*arguments))}


def _triangle_count(mesh, specimen_id, settings, context):
    return _rows(
        triangle_count,
        mesh,
        specimen_id,
        settings["levels"],
        settings["bandwidths"],
        context.distance,
        context.workers,
        context.orient,
    )


def _remeshing(mesh, specimen_id, settings, context):
    if settings["method"] == "correspondence":
        rows, transfers = correspondence_remeshing(
            mesh,
            specimen_id,
            context.donors,
            settings["bandwidths"],
            context.distance,
            context.workers,
            context.orient,
        )
    else:
        rows = remeshing(
            mesh,
            specimen_id,
            settings["replicates"],
            context.seed,
            settings["method"],
            settings["bandwidths"],
            context.distance,
            context.workers,
            context.orient,
        )
        transfers = pd.DataFrame(columns=TRANSFER_COLUMNS)
    return {"rows": rows_table(rows), "transfers": transfers}


def _noise(mesh, specimen_id, settings, context):
    return _rows(
        noise,
        mesh,
        specimen_id,
        settings["replicates"],
        context.seed,
        settings["amplitude"],
        settings["frame"],
        settings["bandwidths"],
        context.distance,
        context.workers,
        context.orient,
    )


def _smoothing(mesh, specimen_id, settings, context):
    return _rows(
        smoothing,
        mesh,
        specimen_id,
        settings["protocols"],
        settings["bandwidth"],
        context.distance,
        context.workers,
        context.orient,
    )


def _smoothing_series(mesh, specimen_id, settings, context):
    return _rows(
        smoothing_series,
        mesh,
        specimen_id,
        settings,
        settings["iterations"],
        settings["bandwidth"],
        context.distance,
        context.workers,
        context.orient,
    )


def _boundary_energy(mesh, specimen_id, settings, context):
    return {
        "rows": boundary_energy(
            mesh, specimen_id, settings["bandwidth"], context.distance, context.workers
        )
    }


def _diet(mesh, specimen_id, settings, context):
    return _rows(
        diet,
        mesh,
        specimen_id,
        context.bandwidths,
        context.distance,
        context.workers,
        context.orient,
    )


def _eps_profile(mesh, specimen_id, settings, context):
    return _rows(
        eps_profile, mesh, specimen_id, settings["bandwidths"], context.distance, context.workers
    )


def _remeshing_quality(mesh, specimen_id, settings, context):
    rows, transfers = remeshing_quality(
        mesh,
        specimen_id,
        context.donors,
        settings["maps"],
        settings["fold_levels"],
        context.seed,
        settings["bandwidths"],
        context.distance,
        context.workers,
        context.orient,
    )
    return {"rows": rows_table(rows), "transfers": transfers}


def _protocols(mesh, specimen_id, settings, context):
    return _rows(
        protocols,
        mesh,
        specimen_id,
        settings["names"],
        settings["bandwidths"],
        context.distance,
        context.workers,
        context.orient,
    )


def _protocol_settings_problem(settings: dict) -> str | None:
    """Registered protocol names, the reference among them."""
    from .protocols import PROTOCOLS

    unknown = [name for name in settings["names"] if name not in PROTOCOLS]
    if unknown:
        return (
            f"experiments.protocols.names: unknown protocol(s) {', '.join(unknown)}; "
            f"registered: {', '.join(PROTOCOLS)} (dnekit prep protocol --list)"
        )
    if settings["reference"] not in settings["names"]:
        return (
            f"experiments.protocols.reference: {settings['reference']!r} is not among "
            f"names ({', '.join(settings['names'])})"
        )
    return None


def _enough_faces(check: dict, settings: dict) -> str | None:
    """Two triangle-count levels at or below the mesh's faces (see `triangle_count`)."""
    levels = settings["levels"]
    if sum(level <= int(check["faces"]) for level in levels) < 2:
        return (
            f"{int(check['faces']):,} faces leave fewer than two of the triangle-count "
            f"levels {list(levels)} at or below them"
        )
    return None


def _one_open_piece(check: dict, settings: dict) -> str | None:
    """Correspondence re-meshing maps the crown onto a disk: one piece with a margin."""
    if settings.get("method") != "correspondence":
        return None
    if int(check["closed"]):
        return "correspondence re-meshing needs an open crown with a cervical margin; it is closed"
    if int(check["components"]) > 1:
        return (
            f"correspondence re-meshing needs one connected surface; it has "
            f"{int(check['components'])} components"
        )
    return None


register(
    Experiment(
        "triangle_count",
        _triangle_count,
        "triangle count",
        cv=True,
        reads="raw",
        requires=_enough_faces,
    )
)
register(
    Experiment(
        "remeshing",
        _remeshing,
        "re-meshing",
        cv=True,
        outputs=("rows", "transfers"),
        uses_donors=True,
        donor_maps=True,
        runtime_minutes=240,
        requires=_one_open_piece,
    )
)
register(Experiment("noise", _noise, "noise", cv=True, runtime_minutes=120))
register(Experiment("smoothing", _smoothing, "smoothing", specimens=first_of_each_genus))
register(
    Experiment("smoothing_series", _smoothing_series, "smoothing series", specimens=first_specimen)
)
register(
    Experiment(
        "boundary_energy",
        _boundary_energy,
        "boundary faces",
        config_key="boundary",
        metric_rows=False,
        specimens=first_specimens,
        runtime_minutes=30,
    )
)
register(Experiment("diet", _diet, "diet", runtime_minutes=120))
register(Experiment("eps_profile", _eps_profile, "bandwidth profile", runtime_minutes=120))
register(
    Experiment(
        "remeshing_quality",
        _remeshing_quality,
        "re-meshing quality",
        outputs=("rows", "transfers"),
        specimens=first_of_genera,
        uses_donors=True,
        runtime_minutes=240,
        requires=lambda check, settings: _one_open_piece(check, {"method": "correspondence"}),
    )
)
register(
    Experiment(
        "protocols",
        _protocols,
        "preparation protocols",
        reads="raw",
        runtime_minutes=240,
        settings_problem=_protocol_settings_problem,
    )
)
