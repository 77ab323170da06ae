"""The registry of metrics: every topographic metric dnekit computes, in one place.

Each `Metric` says how to compute the columns of one mesh's row under the options a user
chose (the `dnekit` commands and `dnekit metrics`), which values the robustness study
tabulates for it (with the default presets), and what it needs: the crown turned
occlusal side up (`needs_orientation`), a bandwidth, coordinates read the way molaR reads
them. `dnekit metrics`, the commands generated from the registry, the study's experiments
and its tables all take their lists from `METRICS`, so a metric added here appears in all
of them.

The options are an `argparse.Namespace` (or any object with the same attributes); an
attribute a metric reads and the caller did not set takes the metric's default.

The metrics dnekit ships are registered by `dnekit.metrics.builtin` (their columns:
`dnekit.metrics.columns`) when `dnekit.metrics` is imported.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from ..mesh.core import Mesh


def number(value) -> str:
    """A number as plain decimal text, the shortest that reads back to the same float."""
    return repr(float(value))


@dataclass(frozen=True)
class Option:
    """One option of a metric: its attribute name, command-line flags, and argparse keywords.

    On the metric's own command the flags are `flags`; on `dnekit metrics`, where several
    metrics share one parser, `shared_flags` (which avoid clashes such as every metric's
    ``--preset``)."""

    dest: str
    flags: tuple[str, ...]
    keywords: dict
    shared_flags: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Metric:
    """One metric of the registry.

    Attributes
    ----------
    name : its name in ``dnekit metrics --metrics`` and in the study's tables
    summary : one line for the command's help
    columns : (mesh, options) -> the CSV columns of the mesh's row
    study : (mesh, bandwidths, distance=..., workers=...) -> {label: value}, the values
        the robustness study takes (default presets; the bandwidths and ariaDNE's distance
        only for metrics that take them); a label is the metric's name, or (name,
        bandwidth) for a metric with one value per bandwidth
    command : the name of its own ``dnekit`` command, or None
    options : its `Option`s
    needs_orientation : measured on the crown turned occlusal side up (`--orient`)
    takes_bandwidth : has one value per ariaDNE bandwidth
    per_face : has a value per face (for maps of the mesh; `dnekit view` shows ariaDNE
        and DNE only so far)
    reads_as_rvcg : (options) -> whether the mesh is read as molaR's and doolkit's reader
        (Rvcg) reads it: coordinates in single precision, duplicate vertices merged,
        degenerate and duplicate faces dropped (`dnekit.mesh.rvcg.rvcg_read`)
    study_labels : the labels of the values `study` gives (the name by default; ariaDNE's
        are ``ariadne_<bandwidth>``), in the order the study's tables list them
    open_surface_only : why the metric has no meaning on a closed surface, or None where it
        has one (see `not_applicable`)
    family : what kind of shape it measures (how the app groups the metrics): energy of the
        normal, relief, complexity, slope and curvature, size and shape
    """

    name: str
    summary: str
    columns: Callable[[Mesh, object], dict]
    study: Callable[[Mesh, tuple], dict]
    command: str | None = None
    options: tuple[Option, ...] = ()
    needs_orientation: bool = False
    takes_bandwidth: bool = False
    per_face: bool = False
    reads_as_rvcg: Callable[[object], bool] = field(default=lambda options: True)
    study_labels: tuple[str, ...] = ()
    open_surface_only: str | None = None
    family: str = "other"

    def labels(self) -> tuple[str, ...]:
        return self.study_labels or (self.name,)

    def not_applicable(self, closed: bool, orient: str = "cervix") -> str | None:
        """Why the metric cannot be measured on a mesh that is `closed` (or not) with this
        orientation (``cervix`` or ``none``), or None where it can.

        Examples
        --------
        >>> METRICS["rfi"].not_applicable(closed=True, orient="none")[:40]
        'RFI compares an open crown surface with '
        >>> METRICS["slope"].not_applicable(closed=True, orient="none") is None
        True
        """
        if not closed:
            return None
        if self.open_surface_only is not None:
            return self.open_surface_only
        if self.needs_orientation and orient == "cervix":
            return (
                "a closed surface has no cervical margin to orient by (--orient none measures "
                "it as it lies)"
            )
        return None


def defaults(metric: Metric) -> SimpleNamespace:
    """The metric's default options."""
    return SimpleNamespace(**{o.dest: o.keywords.get("default") for o in metric.options})


PRESET_HELP = "the program whose definition is followed"

METRICS: dict[str, Metric] = {}


def register(metric: Metric) -> Metric:
    """Add a metric to the registry (a test can register one of its own)."""
    if metric.name in METRICS:
        raise ValueError(f"metric {metric.name} is registered twice")
    METRICS[metric.name] = metric
    return metric


def unregister(name: str) -> None:
    METRICS.pop(name)


def label_order(labels) -> list[str]:
    """The study's metric labels in the order its tables list them: ariaDNE by bandwidth,
    then the other metrics in the registry's order (DNE first, as in the paper's tables),
    then any label the registry does not know, alphabetically.

    Examples
    --------
    >>> label_order(["slope", "dne", "ariadne_0.1", "ariadne_0.08", "zz"])
    ['ariadne_0.08', 'ariadne_0.1', 'dne', 'slope', 'zz']
    """
    labels = list(dict.fromkeys(labels))
    known = [
        label
        for metric in METRICS.values()
        if metric.name != "ariadne"
        for label in metric.labels()
    ]

    def key(label):
        if label.startswith("ariadne_"):
            try:
                return (0, float(label.removeprefix("ariadne_")), "")
            except ValueError:
                return (0, float("inf"), label)
        if label in known:
            return (1, known.index(label), "")
        return (2, 0, label)

    return sorted(labels, key=key)


def study_values(
    mesh: Mesh,
    oriented: Mesh | None,
    bandwidths,
    names=None,
    distance: str = "geodesic",
    workers: int = 1,
) -> list[tuple[str, float, float]]:
    """(metric, bandwidth, value) of every registered metric (or those named) with the
    default presets: orientation-dependent ones on `oriented` (the crown turned occlusal
    side up; skipped when None), ariaDNE at each bandwidth. The label of a metric with
    one value is its name. A metric with no bandwidth that is undefined on the mesh (it
    raises a DnekitError) gives NaN, with a warning; ariaDNE's errors are the mesh's."""
    from ..errors import DnekitError

    values = []
    for name in names or METRICS:
        metric = METRICS[name]
        if metric.needs_orientation and oriented is None:
            continue
        target = oriented if metric.needs_orientation else mesh
        try:
            measured = metric.study(target, bandwidths, distance=distance, workers=workers)
        except DnekitError as error:
            if metric.takes_bandwidth:
                raise
            # One metric undefined on one mesh (gamma of a crown without a steep face)
            # leaves that value out, said, not the specimen's other metrics.
            warnings.warn(f"{name} is undefined here, left out (NaN): {error}", stacklevel=2)
            measured = {label: np.nan for label in metric.labels()}
        for label, value in measured.items():
            label, bandwidth = label if isinstance(label, tuple) else (label, np.nan)
            values.append((label, bandwidth, float(value)))
    return values
