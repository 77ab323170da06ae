"""`dnekit check`: what a mesh file is, before anything is measured on it.

One row a file (`CHECK_COLUMNS`, then ``applies_<metric>`` for every metric of the
registry): whether it can be measured and, if not, the one reason the commands would give;
its warnings; its size, pieces and boundary; its topology as `dnekit.mesh.topology` counts it;
what molaR's and doolkit's reading (Rvcg) would drop; which way the crown faces by its
cervical margin; its extent and a guess of its unit; and for each metric whether it applies,
or why not. A file that cannot be read gets a row with the reason, never a stop.

Only NumPy is imported on the way (no scipy, no numba): a 10,000-face tooth is checked in
well under half a second as a whole command (docs/performance.md).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import DnekitError
from ..mesh.core import Mesh

CHECK_COLUMNS = (
    "file",
    "measurable",
    "problem",
    "warnings",
    "vertices",
    "faces",
    "components",
    "boundary_loops",
    "closed",
    "non_manifold_edges",
    "non_manifold_vertices",
    "inconsistent_edges",
    "orientable",
    "duplicate_faces",
    "degenerate_faces",
    "unreferenced_vertices",
    "rvcg_dropped_faces",
    "facing",
    "size_x",
    "size_y",
    "size_z",
    "unit_guess",
)

# Between the warnings of one row (they hold semicolons of their own).
WARNING_SEPARATOR = " | "
# Largest extent -> the unit a tooth, bone or shell of 0.3 mm to 30 cm is likely given in.
UNIT_GUESSES = ((300.0, "µm"), (0.3, "mm"), (0.03, "cm"), (3e-4, "m"))


def unit_guess(extent: float) -> str:
    """The likely unit of an object of 0.3 mm to 30 cm whose largest extent is `extent`
    ("" outside every range: no guess).

    Examples
    --------
    >>> unit_guess(11.5), unit_guess(11500.0), unit_guess(0.0115), unit_guess(1e-9)
    ('mm', 'µm', 'm', '')
    """
    for low, unit in UNIT_GUESSES:
        if low <= extent < low * 1000:
            return unit
    return ""


def metric_columns() -> list[str]:
    """The ``applies_<metric>`` columns, in the registry's order."""
    from ..metrics.registry import METRICS

    return [f"applies_{name}" for name in METRICS]


def check_file(path) -> dict:
    """The check row of one file (see the module's text); never raises for a bad file."""
    from ..mesh.formats import load_mesh

    row = dict.fromkeys(CHECK_COLUMNS + tuple(metric_columns()), "")
    row["file"] = str(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mesh = load_mesh(path, check_winding=False)
    except DnekitError as error:
        row.update(measurable=0, problem=getattr(error, "problem", str(error)))
        return row
    try:
        row.update(check_mesh(mesh))
    except (ValueError, IndexError, MemoryError, FloatingPointError) as error:
        # A mesh that defeats a check is one row of the table, not the end of it.
        row.update(measurable=0, problem=f"could not be checked ({type(error).__name__}: {error})")
    return row


def check_mesh(mesh: Mesh) -> dict:
    """The check columns of a mesh that could be read (everything but ``file``)."""
    from ..mesh.geometry import boundary_edges, component_labels, edges, face_cross_products
    from ..mesh.topology import non_manifold_message, topology, winding_problem
    from ..metrics.registry import METRICS, defaults

    vertices, faces = mesh.vertices, mesh.faces
    shape = topology(faces)
    referenced = np.zeros(len(vertices), dtype=bool)
    referenced[faces.ravel()] = True
    pairs = edges(faces)
    n_components, _ = component_labels(len(vertices), pairs[:, 0], pairs[:, 1])
    unreferenced = int((~referenced).sum())
    border = boundary_edges(faces)
    loops = 0
    if len(border):
        ends, inverse = np.unique(border, return_inverse=True)
        inverse = inverse.reshape(-1, 2)
        loops, _ = component_labels(len(ends), inverse[:, 0], inverse[:, 1])
    closed = len(border) == 0
    with np.errstate(invalid="ignore", over="ignore"):
        zero_area = ~(np.abs(face_cross_products(vertices, faces)).sum(axis=1) > 0)
    repeated = (
        (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 2] == faces[:, 0])
    )
    extent = np.ptp(vertices[referenced], axis=0) if referenced.any() else np.zeros(3)
    problem = winding_problem(faces, shape.inconsistent_edges)
    notes = []
    if shape.non_manifold_edges:
        notes.append(non_manifold_message(shape.non_manifold_edges))
    if shape.non_manifold_vertices:
        notes.append(
            f"{shape.non_manifold_vertices} non-manifold vertices (faces meeting at a point in "
            "separate fans): measured; `dnekit prep repair IN OUT` splits them"
        )
    if n_components - unreferenced > 1:
        notes.append(
            f"{n_components - unreferenced} connected components: under geodesic distance each "
            "vertex sees only its own, and correspondence re-meshing needs one"
        )
    rvcg_dropped, rvcg_problem = _rvcg_dropped(mesh)
    row = {
        "measurable": int(problem is None),
        "problem": problem or "",
        "vertices": len(vertices),
        "faces": len(faces),
        "components": n_components - unreferenced,
        "boundary_loops": loops,
        "closed": int(closed),
        "non_manifold_edges": shape.non_manifold_edges,
        "non_manifold_vertices": shape.non_manifold_vertices,
        "inconsistent_edges": shape.inconsistent_edges,
        "orientable": int(shape.orientable),
        "duplicate_faces": shape.duplicate_faces,
        "degenerate_faces": int((repeated | zero_area).sum()),
        "unreferenced_vertices": unreferenced,
        "rvcg_dropped_faces": rvcg_dropped,
        "facing": "" if closed or problem else _facing(mesh),
        "size_x": repr(float(extent[0])),
        "size_y": repr(float(extent[1])),
        "size_z": repr(float(extent[2])),
        "unit_guess": unit_guess(float(extent.max())),
    }
    for name, metric in METRICS.items():
        reason = "the mesh cannot be measured (see problem)" if problem else None
        reason = reason or metric.not_applicable(closed)
        if reason is None and rvcg_problem and metric.reads_as_rvcg(defaults(metric)):
            reason = rvcg_problem
        row[f"applies_{name}"] = "yes" if reason is None else f"no: {reason}"
    row["warnings"] = WARNING_SEPARATOR.join(notes)
    return row


def _rvcg_dropped(mesh: Mesh) -> tuple[int | str, str | None]:
    """How many faces Rvcg's reading drops (molaR's and doolkit's presets), or "" and the
    reason where it refuses the coordinates."""
    from ..mesh.rvcg import rvcg_read

    try:
        return mesh.n_faces - rvcg_read(mesh).n_faces, None
    except DnekitError as error:
        return "", error.problem


def _facing(mesh: Mesh) -> str:
    """ "+z" or "-z": the side of the cervical margin's plane the crown lies on."""
    from ..mesh.orient import faces_down

    return "-z" if faces_down(mesh) else "+z"


def measurable(row: dict) -> bool:
    return row["measurable"] == 1


def summary_lines(rows: list[dict]) -> list[str]:
    """A readable account of the rows, for standard error."""
    bad = [row for row in rows if not measurable(row)]
    lines = [
        f"dnekit check: {len(rows)} file{'s' if len(rows) != 1 else ''}: "
        f"{len(rows) - len(bad)} can be measured, {len(bad)} cannot"
    ]
    for row in rows:
        if not measurable(row):
            lines.append(f"  {row['file']}: cannot be measured: {row['problem']}")
            continue
        loops = row["boundary_loops"]
        shape = "closed" if row["closed"] else f"open, {loops} boundary loop{'s' * (loops != 1)}"
        unit = f" {row['unit_guess']}?" if row["unit_guess"] else ""
        size = " x ".join(f"{float(row[f'size_{axis}']):.3g}" for axis in "xyz")
        facing = f", crown facing {row['facing']}" if row["facing"] else ""
        lines.append(f"  {row['file']}: {row['faces']:,} faces, {shape}{facing}, {size}{unit}")
        if row["warnings"]:
            notes = row["warnings"].split(WARNING_SEPARATOR)
            lines.extend(f"    warning: {note}" for note in notes)
        reasons: dict[str, list[str]] = {}
        for column, value in row.items():
            if column.startswith("applies_") and value != "yes":
                reasons.setdefault(value.removeprefix("no: "), []).append(
                    column.removeprefix("applies_")
                )
        for reason, names in reasons.items():
            lines.append(f"    not applicable: {', '.join(names)}: {reason}")
    return lines
