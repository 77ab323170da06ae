"""A plugin as a user would write one: a metric and an experiment of one's own, registered
on import. config.yaml's `plugins: [dnekit_example_plugin]` (with this folder on
PYTHONPATH) brings both into the study; tests/test_workflow.py runs it so.

- ``crown_height``: the crown's height along z after it is turned upright (mm).
- ``scaling``: the specimen measured at its own size and scaled by each configured factor
  (every metric of dental topography is meant not to depend on size: its CV says how far
  each one does).
"""

import numpy as np
from dnekit.experiments import Experiment, measure, register, rows_table, variant_rows

from dnekit.mesh.core import Mesh
from dnekit.metrics.registry import Metric
from dnekit.metrics.registry import register as register_metric


def crown_height(mesh: Mesh) -> float:
    return float(np.ptp(mesh.vertices[:, 2]))


register_metric(
    Metric(
        "crown_height",
        "height of the crown along z",
        lambda mesh, options: {"crown_height": repr(crown_height(mesh))},
        lambda mesh, bandwidths, **_: {"crown_height": crown_height(mesh)},
        needs_orientation=True,
        family="size and shape",
    )
)


def scaling(mesh, specimen_id, settings, context):
    rows = []
    for replicate, factor in enumerate(settings.get("factors", [1.0, 2.0])):
        scaled = Mesh(mesh.vertices * factor, mesh.faces, path=mesh.path)
        rows += variant_rows(
            specimen_id,
            "scaling",
            f"x{factor:g}",
            replicate,
            measure(
                scaled,
                settings.get("bandwidths", [0.08]),
                context.distance,
                context.workers,
                context.orient,
            ),
        )
    return {"rows": rows_table(rows)}


register(Experiment("scaling", scaling, "scaling", cv=True, runtime_minutes=30))
