"""The experiments dnekit ships, registered in the order the study runs them, each with the
run of the shared signature ``run(mesh, specimen_id, settings, context) -> {output: table}``
and what it asks of a specimen and of the settings."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd

from .measuring import rows_table
from .perturbations import (
    boundary_energy,
    diet,
    eps_profile,
    noise,
    protocols,
    smoothing,
    smoothing_series,
    triangle_count,
)
from .registry import (
    Experiment,
    first_of_each_genus,
    first_of_genera,
    first_specimen,
    first_specimens,
    register,
)
from .remeshing import TRANSFER_COLUMNS, correspondence_remeshing, remeshing, remeshing_quality

if TYPE_CHECKING:  # the correspondence module (scipy) loads only where it is used
    pass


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
    from ...prep.protocols import PROTOCOLS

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
