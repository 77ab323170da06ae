"""The study's experiments: each a registered `Experiment` whose variants of every specimen
are measured into rows of results/metrics.csv (`register(Experiment(...))` adds one; a
plugin's module does it on import). `dnekit.experiments` is this package's public path.
"""

from . import builtin  # noqa: F401  (registers the experiments dnekit ships)
from .measuring import METRIC_COLUMNS, measure, replicate_seed, rows_table, upright, variant_rows
from .perturbations import AFFECTED_COLUMNS
from .registry import (
    EXPERIMENTS,
    Context,
    Experiment,
    Run,
    cv_experiments,
    every_specimen,
    first_of_each_genus,
    first_of_genera,
    first_specimen,
    first_specimens,
    lookup,
    register,
    unregister,
)
from .remeshing import QUALITY_COLUMNS, TRANSFER_COLUMNS

__all__ = [
    "AFFECTED_COLUMNS",
    "EXPERIMENTS",
    "METRIC_COLUMNS",
    "QUALITY_COLUMNS",
    "TRANSFER_COLUMNS",
    "Context",
    "Experiment",
    "Run",
    "cv_experiments",
    "every_specimen",
    "first_of_each_genus",
    "first_of_genera",
    "first_specimen",
    "first_specimens",
    "lookup",
    "measure",
    "register",
    "replicate_seed",
    "rows_table",
    "unregister",
    "upright",
    "variant_rows",
]
