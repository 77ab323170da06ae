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
robustness ranking, with no other change."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import pandas as pd

from ...errors import ParameterError
from ...mesh.core import Mesh

if TYPE_CHECKING:  # the correspondence module (scipy) loads only where it is used
    from ...prep.correspondence import CrownMap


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
    # (check row of `dnekit.inspection.check`, settings) -> why this specimen cannot be
    # used, or None: what the study's check of every specimen asks before any job
    # (`dnekit.study.sheet_check`).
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
