"""What each metric counted, face by face or vertex by vertex, for pictures of the mesh.

`mesh_layers` computes, on the mesh as the file gives it (its own vertices and faces, in the
file's units), every layer `dnekit view` draws and `dnekit map` renders:

- ariaDNE's local energy and its convex / concave split per vertex (ariaDNE cleans the
  mesh first: vertices it removes have no value);
- DNE's energy per face (e × area) and why each face it left out was left out (boundary,
  outlier, ill-conditioned, degenerate, or dropped on reading), with molaR's defaults;
- OPC's patches: each face's direction bin and whether it lies in a counted patch;
- molaR's slope and ARC per face;
- RFI's footprint outline (the exact footprint, in XY) beside the 3D and 2D areas;
- the cervical margin that ``--orient cervix`` fits its plane to, and the crown's up
  direction.

Each is computed exactly as its command computes it (the molaR presets read the mesh as
Rvcg does, `dnekit.mesh.rvcg`, and their per-face values are carried back to the file's faces),
so the counts a layer shows are the counts in that command's CSV row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..mesh.clean import clean_mesh
from ..mesh.core import Mesh
from ..mesh.rvcg import rvcg_read_indexed
from ..metrics.ariadne import ariadne
from ..metrics.dne import BOUNDARY, DEGENERATE, ILL_CONDITIONED, KEPT, OUTLIER, dne

# Why a face is left out of DNE (the codes of DNEResult.excluded), and one more: dropped
# when the file is read as Rvcg reads it (a duplicate or degenerate face).
DROPPED_ON_READING = 5
DISCARD_REASONS = {
    KEPT: "kept",
    BOUNDARY: "boundary",
    ILL_CONDITIONED: "ill-conditioned",
    DEGENERATE: "degenerate",
    OUTLIER: "outlier",
    DROPPED_ON_READING: "dropped on reading",
}
# OPC's faces outside any counted patch (or with no direction) get this code after the 8
# bins.
NOT_IN_A_PATCH = 8


@dataclass(frozen=True, eq=False)
class MeshLayers:
    """Every layer of one mesh; per-vertex arrays follow `vertices`, per-face ones `faces`
    (NaN where a metric has no value there)."""

    vertices: np.ndarray
    faces: np.ndarray
    bandwidth: float
    distance: str
    ariadne_total: float
    ariadne_convex: float
    ariadne_concave: float
    local_energy: np.ndarray  # per vertex
    signed_energy: np.ndarray  # per vertex, convex positive
    n_removed_vertices: int  # by ariaDNE's cleaning
    dne_total: float
    dne_energy: np.ndarray  # per face, e x area
    dne_discard: np.ndarray  # per face, a code of DISCARD_REASONS
    opc_total: int
    opc_per_bin: tuple[int, ...]
    opc_faces: np.ndarray  # per face, its bin 0-7 or NOT_IN_A_PATCH
    slope_total: float
    face_slopes: np.ndarray
    arc_total: float
    face_arc: np.ndarray
    area_3d: float
    area_2d: float
    rfi_total: float
    footprint: np.ndarray  # (k, 2, 2) segments of the footprint outline, in XY
    margin: np.ndarray | None  # vertex numbers of the cervical margin, in order
    margin_centre: np.ndarray | None
    crown_up: np.ndarray | None
    # doolkit's oedist per face, where a second surface (the EDJ) was given
    face_thickness: np.ndarray | None = None
    thickness_mean: float = np.nan

    def discard_counts(self) -> dict[str, int]:
        return {
            name: int((self.dne_discard == code).sum()) for code, name in DISCARD_REASONS.items()
        }


def _on_file_faces(n_faces: int, kept: np.ndarray, values: np.ndarray, fill) -> np.ndarray:
    out = np.full(n_faces, fill, dtype=np.result_type(values, type(fill)))
    out[kept] = values
    return out


def mesh_layers(
    mesh: Mesh, bandwidth: float = 0.08, distance: str = "geodesic", workers: int = 1
) -> MeshLayers:
    """Every layer of `mesh` (see the module's docstring).

    Examples
    --------
    >>> from dnekit.mesh.shapes import hemisphere
    >>> layers = mesh_layers(Mesh(*hemisphere(8, 16)), distance="euclidean")
    >>> sum(layers.discard_counts().values()) == len(layers.faces)
    True
    """
    from ..mesh.orient import cervical_margin, crown_normal
    from ..metrics.arc import arc
    from ..metrics.opc import opc_count
    from ..metrics.rfi import _signed_projected_areas, outline_edges, rfi
    from ..metrics.slope import slope

    n_vertices, n_faces = mesh.n_vertices, mesh.n_faces
    clean = clean_mesh(mesh, warn_components=False)
    (result,) = ariadne(clean, bandwidth, distance, workers=workers)
    local = np.full(n_vertices, np.nan)
    local[clean.vertex_index] = result.local_energy
    signed = np.full(n_vertices, np.nan)
    signed[clean.vertex_index] = np.where(
        result.is_convex, result.local_energy, -result.local_energy
    )

    read, _, kept = rvcg_read_indexed(mesh)  # what the molaR presets measure
    energy = dne(read, preset="molar")
    discard = _on_file_faces(n_faces, kept, energy.excluded, DROPPED_ON_READING)
    dne_face = _on_file_faces(n_faces, kept, energy.energy * energy.area, np.nan)
    counted = opc_count(read, "molar")
    opc_code = np.where(counted.counted_faces, counted.face_bins, NOT_IN_A_PATCH)
    slopes = slope(read, "molar")
    arcs = arc(read, "molar")

    margin = centre = up = None
    area_3d = area_2d = relief_index = np.nan
    footprint = np.empty((0, 2, 2))
    try:
        relief = rfi(mesh)  # the exact footprint, as `dnekit rfi` computes it by default
        area_3d, area_2d, relief_index = relief.area_3d, relief.area_2d, relief.rfi
        edges = outline_edges(mesh.faces, _signed_projected_areas(mesh.vertices, mesh.faces))
        footprint = mesh.vertices[edges][:, :, :2]
        margin = cervical_margin(mesh)
        up, centre = crown_normal(mesh, margin)
    except MeshError:
        pass  # a closed surface: no footprint to stand on, no margin to orient by
    return MeshLayers(
        vertices=mesh.vertices,
        faces=mesh.faces,
        bandwidth=bandwidth,
        distance=distance,
        ariadne_total=result.total,
        ariadne_convex=result.convex,
        ariadne_concave=result.concave,
        local_energy=local,
        signed_energy=signed,
        n_removed_vertices=int(n_vertices - clean.n_vertices),
        dne_total=energy.dne,
        dne_energy=dne_face,
        dne_discard=discard.astype(np.int8),
        opc_total=counted.opc,
        opc_per_bin=counted.per_bin,
        opc_faces=_on_file_faces(n_faces, kept, opc_code, NOT_IN_A_PATCH).astype(np.int8),
        slope_total=slopes.slope,
        face_slopes=_on_file_faces(n_faces, kept, slopes.face_slopes, np.nan),
        arc_total=arcs.arc,
        face_arc=_on_file_faces(n_faces, kept, arcs.face_values, np.nan),
        area_3d=area_3d,
        area_2d=area_2d,
        rfi_total=relief_index,
        footprint=footprint,
        margin=margin,
        margin_centre=centre,
        crown_up=up,
    )
