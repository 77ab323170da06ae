"""Cutting a mesh: by a plane as molaR 6.0's `plyPlaneCut()` cuts (its `meshClip()`), by a
face value as doolkit 1.42's `dkcrop()` crops, and doolkit's `dkborder()` (the faces with
a corner on the boundary).

molaR's cut: a vertex with A x + B y + C z + D >= 0 lies on side A; faces with all three
corners on one side stay whole; a face with corners on both sides is split where its two
crossing edges meet the plane, into one triangle on one side and two on the other (always
the same two, molaR's `triCondition`); faces of zero area (Rvcg's single-precision area:
a corner on the plane makes them) and the vertices no face uses are then removed
(`molaR_Clean`). A side with every face is returned as it was, uncleaned, as molaR does.
Two of molaR's failures are not copied: its 6.0 `plyPlaneCut` stops on every mesh with
normals (`cbind` of four-row and three-row normals), and its lookup of a crossing edge's
new vertex by the two vertex numbers written one after the other ("1" "23" is "12" "3")
stops where two crossing edges write the same digits; dnekit gives the cut the code
describes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh

AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True, eq=False)
class Cut:
    """Both sides of a plane cut: `above` where A x + B y + C z + D >= 0, `below` the rest;
    None for a side no face reaches."""

    above: Mesh | None
    below: Mesh | None


def parse_plane(text: str) -> tuple[float, float, float, float]:
    """A plane from `z=H` (also x=, y=) or `A,B,C,D` (A x + B y + C z + D = 0).

    Examples
    --------
    >>> parse_plane("z=1.5"), parse_plane("0,0,1,-2")
    ((0.0, 0.0, 1.0, -1.5), (0.0, 0.0, 1.0, -2.0))
    """
    text = text.strip().lower()
    try:
        if "=" in text:
            axis, value = (part.strip() for part in text.split("=", 1))
            normal = [0.0, 0.0, 0.0]
            normal[AXES[axis]] = 1.0
            height = float(value)
            plane = (*normal, -height * 1.0)
        else:
            plane = tuple(float(part) for part in text.split(","))
    except (KeyError, ValueError):
        plane = ()
    if len(plane) != 4 or not all(np.isfinite(plane)) or not any(plane[:3]):
        raise ParameterError(
            f"a plane is x=H, y=H, z=H or A,B,C,D (A x + B y + C z + D = 0, A, B, C not all "
            f"0), got {text!r}"
        )
    return tuple(float(v) for v in plane)


def axis_plane(axis: str, height: float, flip: bool = False) -> tuple[float, float, float, float]:
    """plyPlaneCut's plane through `height` across `axis` (its `cut_value`): side A is above
    it, or below with `flip` (its `flipAxis`)."""
    normal = [0.0, 0.0, 0.0]
    normal[AXES[axis.lower()]] = -1.0 if flip else 1.0
    return (*normal, -height * normal[AXES[axis.lower()]])


# For each face split (its corners' sides as the bits v1 v2 v3, 1 on side A), the triangles
# of side A and of side B, as molaR's triCondition makes them: 0-2 the corners, 3 the new
# vertex on edge v1-v2, 4 on v2-v3, 5 on v3-v1.
_SPLITS = {
    1: ([(5, 4, 2)], [(0, 4, 5), (0, 1, 4)]),
    2: ([(3, 1, 4)], [(0, 3, 4), (0, 4, 2)]),
    3: ([(3, 1, 2), (3, 2, 5)], [(0, 3, 5)]),
    4: ([(0, 3, 5)], [(3, 1, 2), (3, 2, 5)]),
    5: ([(0, 3, 4), (0, 4, 2)], [(3, 1, 4)]),
    6: ([(0, 1, 4), (0, 4, 5)], [(4, 2, 5)]),
}


def plane_cut(mesh: Mesh, plane) -> Cut:
    """Both sides of `mesh` cut by `plane` (A, B, C, D), as molaR's `meshClip`.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2)          # the unit square, 8 faces, 4 of them across x = 0.25
    >>> cut = plane_cut(Mesh(V, F), (1.0, 0.0, 0.0, -0.25))
    >>> len(cut.above.faces), len(cut.below.faces)   # 4 whole, and each of 4 split in 3
    (10, 6)
    """
    a, b, c, d = (float(v) for v in plane)
    squared = a * a + b * b + c * c
    if not (np.isfinite([a, b, c, d]).all() and squared > 0):
        raise ParameterError(f"a plane needs finite A, B, C, D with A, B, C not all 0: {plane}")
    vertices, faces = mesh.vertices, mesh.faces
    distance = (a * vertices[:, 0] + b * vertices[:, 1] + c * vertices[:, 2] + d) / np.sqrt(squared)
    side = (distance >= 0).astype(np.int64)
    code = 4 * side[faces[:, 0]] + 2 * side[faces[:, 1]] + side[faces[:, 2]]
    if (code == 7).all():
        return Cut(mesh, None)
    if (code == 0).all():
        return Cut(None, mesh)
    # The crossing edges, in molaR's order (every face's v1-v2, then v2-v3, then v3-v1),
    # each undirected edge once, where it is first met.
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    crossing = edges[side[edges[:, 0]] + side[edges[:, 1]] == 1]
    keys = np.sort(crossing, axis=1)
    _, first = np.unique(keys[:, 0] * len(vertices) + keys[:, 1], return_index=True)
    unique = crossing[np.sort(first)]
    start, end = vertices[unique[:, 0]], vertices[unique[:, 1]]
    normal = np.array([a, b, c])
    on_plane = normal * (-d / squared)
    along = end - start
    at = -((start - on_plane) @ normal) / (along @ normal)
    new_vertices = start + at[:, None] * along
    # The new vertex of each crossing edge, found by its two ends in either order.
    n = len(vertices)
    lookup = {}
    for k, (i, j) in enumerate(unique.tolist()):
        lookup[i * n + j] = lookup[j * n + i] = n + k
    sides = ([faces[code == 7]], [faces[code == 0]])
    for split, (to_a, to_b) in _SPLITS.items():
        chosen = faces[code == split]
        if not len(chosen):
            continue
        corners = np.column_stack(
            [
                chosen,
                _new_vertex(lookup, chosen[:, 0], chosen[:, 1], n),
                _new_vertex(lookup, chosen[:, 1], chosen[:, 2], n),
                _new_vertex(lookup, chosen[:, 2], chosen[:, 0], n),
            ]
        )
        for out, triangles in zip(sides, (to_a, to_b), strict=True):
            out.extend(corners[:, list(t)] for t in triangles)
    all_vertices = np.concatenate([vertices, new_vertices])
    above, below = (_cleaned(mesh, all_vertices, np.concatenate(part)) for part in sides)
    return Cut(above, below)


def kept_side(mesh: Mesh, plane_text: str, keep: str = "above") -> tuple[Mesh, Mesh | None]:
    """(the side `keep` of `mesh` cut by the plane `plane_text` (`parse_plane`), the other
    side or None): `dnekit prep cut` and the study's `prepare.cut`. "below" keeps the side
    where A x + B y + C z + D <= 0 (the plane's other side, its vertices on the plane
    included, as molaR's flipAxis does for a cut across an axis)."""
    if keep not in ("above", "below"):
        raise ParameterError(f"a cut keeps the side above or below, got {keep!r}")
    plane = parse_plane(plane_text)
    if keep == "below":
        plane = tuple(-v for v in plane)
    cut = plane_cut(mesh, plane)
    if cut.above is None:
        raise MeshError(f"no face lies {keep} the plane {plane_text}", mesh.path)
    return cut.above, cut.below


def _new_vertex(lookup: dict, first: np.ndarray, second: np.ndarray, n: int) -> np.ndarray:
    """The new vertex on each edge first-second (-1 where the edge does not cross)."""
    return np.array(
        [lookup.get(i * n + j, -1) for i, j in zip(first.tolist(), second.tolist(), strict=True)]
    )


def _cleaned(mesh: Mesh, vertices: np.ndarray, faces: np.ndarray) -> Mesh | None:
    """The side's mesh as molaR_Clean leaves it: the used vertices in their order, faces
    of zero area (Rvcg's single-precision area) removed, then the vertices no face uses."""
    from ..mesh.rvcg import vcg_face_areas

    faces = faces[vcg_face_areas(vertices, faces) != 0]
    if not len(faces):
        return None
    used = np.unique(faces)
    renumber = np.full(len(vertices), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return Mesh(vertices[used], renumber[faces], path=mesh.path)


def crop(mesh: Mesh, chosen) -> Mesh:
    """The mesh of the `chosen` faces (indices, in their order) and the vertices they use,
    in the vertices' order, as doolkit's `dkcrop()`.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2)
    >>> F[[6, 7]].tolist()
    [[3, 7, 6], [4, 8, 7]]
    >>> part = crop(Mesh(V, F), [6, 7])
    >>> part.faces.tolist(), len(part.vertices)
    ([[0, 3, 2], [1, 4, 3]], 5)
    """
    chosen = np.asarray(chosen, dtype=np.int64).reshape(-1)
    if not len(chosen):
        raise MeshError("no face is chosen: the cropped mesh would be empty", mesh.path)
    if chosen.min() < 0 or chosen.max() >= len(mesh.faces):
        raise ParameterError(
            f"face numbers run from 0 to {len(mesh.faces) - 1}, got {chosen.min()} to "
            f"{chosen.max()}"
        )
    faces = mesh.faces[chosen]
    used = np.unique(faces)
    renumber = np.full(len(mesh.vertices), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return Mesh(mesh.vertices[used], renumber[faces], path=mesh.path)


def crop_by_value(mesh: Mesh, values: np.ndarray, above=None, below=None) -> Mesh:
    """The faces whose value is above `above` and below `below` (either or both; strictly,
    as doolkit's manual selects `elev(mesh) > median`), cropped (`crop`)."""
    if above is None and below is None:
        raise ParameterError("crop needs a threshold: --above T, --below T or both")
    keep = np.isfinite(values)
    with np.errstate(invalid="ignore"):
        if above is not None:
            keep &= values > above
        if below is not None:
            keep &= values < below
    return crop(mesh, np.flatnonzero(keep))


def border_faces(mesh: Mesh) -> np.ndarray:
    """doolkit's `dkborder()`: the faces with a corner on the boundary (a vertex of an edge
    of one face), in face order, each once (dkborder lists a face once per such corner)."""
    from ..mesh.geometry import boundary_faces

    return np.flatnonzero(boundary_faces(mesh.faces, len(mesh.vertices), "vertex"))
