"""Layer 3, metrics: one module per metric family and the registry that makes each a
command, a column of `dnekit metrics` and a value of the study.

The families: ariaDNE (`ariadne`, with `gauss_transform` and `engine_costs`), DNE (`dne`),
RFI (`rfi`, with `concave_hull` and `polygons`), OPC and OPCR (`opc`), slope, inclination
and angularity (`slope`), ARC (`arc`), and doolkit's relief metrics (`relief`). The
registry (`registry`, `columns`, `builtin`) is what plugins extend: `register(Metric(...))`.
A sibling of `dnekit.prep`: neither imports the other.
"""

from . import builtin  # noqa: F401  (registers the metrics dnekit ships)
from .columns import RFI_PRESETS, RFI_RVCG_PRESETS
from .registry import (
    METRICS,
    PRESET_HELP,
    Metric,
    Option,
    defaults,
    label_order,
    number,
    register,
    study_values,
    unregister,
)

__all__ = [
    "METRICS",
    "PRESET_HELP",
    "RFI_PRESETS",
    "RFI_RVCG_PRESETS",
    "Metric",
    "Option",
    "defaults",
    "label_order",
    "number",
    "register",
    "study_values",
    "unregister",
]
