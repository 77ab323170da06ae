"""Patches of adjacent faces that share a range of any face value: doolkit 1.42's
`poly.network()` (its "polygon networks"), of which OPC is the case of orientation.

A patch is a group of faces whose values lie in one range, each joined to another of the
group across a shared edge; a patch counts when it holds at least `min_faces` faces
(doolkit's `min.size`, 3 by default). The ranges include both ends, as doolkit's test
`y >= lwr.limit & y <= upr.limit` does, so a face whose value is a bin's edge lies in both
bins. Faces are joined as doolkit joins them: across a manifold edge, its two faces; on a
mesh with a non-manifold edge (three or more faces), the edges of the whole mesh taken two
by two in Rvcg's order (`dnekit.metrics.opc.doolkit_face_pairs`), with a warning.

Two things doolkit does that dnekit does not copy, both outside what its manual promises:
with `min.size` 1 doolkit's graph (`igraph::graph_from_edgelist`) also counts, as patches
of one face, every face outside the range whose number is below the largest joined face's,
and misses faces of the range above it; dnekit counts the range's faces only. And doolkit
numbers patches by igraph's components of that graph (numbers with gaps); dnekit numbers
them 1, 2, ... in the order of their first face.

The face values are doolkit's own functions, on the mesh as Rvcg reads it (`FACE_VALUES`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh

# The face values a patch can be made of: doolkit 1.42's functions of the same names
# (`slope`, `inclin`, `orient`, `elev`, `angularity`, `dne` per face, `arc` per face).
FACE_VALUES = ("slope", "inclination", "orientation", "elevation", "angularity", "dne", "arc")
# The range each value can take (the bins' default span); others span their faces' values.
NATURAL_RANGES = {"slope": (0.0, 90.0), "inclination": (0.0, 180.0), "orientation": (0.0, 360.0)}
DEFAULT_MIN_FACES = 3


@dataclass(frozen=True, eq=False)
class Patches:
    """The patches of one range: `patch` gives each face its patch (1, 2, ... in the order
    of their first face; 0 for a face in no counted patch), `sizes` and `areas` each
    patch's face count and area (Rvcg's face areas)."""

    lower: float
    upper: float
    patch: np.ndarray
    sizes: np.ndarray
    areas: np.ndarray

    @property
    def n_patches(self) -> int:
        return len(self.sizes)


def face_orientations(mesh: Mesh) -> np.ndarray:
    """doolkit's `orient()` of every face: the bearing of its normal in XY, degrees from +Y
    (0) turning towards +X (90), in [0, 360). A face of zero area has the normal (0, 0, 0)
    in Morpho's `facenormals()`, which doolkit takes, and so the bearing 0.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 1.0]])
    >>> face_orientations(Mesh(V, np.array([[0, 1, 2]]))).round(9).tolist()  # leans to -Y
    [180.0]
    """
    from ..mesh.geometry import face_cross_products
    from ..numerics import libm

    cross = face_cross_products(mesh.vertices, mesh.faces)
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    unit = cross / np.where(length > 0, length, 1.0)
    bearing = libm.arctan2(unit[:, 0], unit[:, 1])
    bearing = np.where(bearing < 0, bearing + 2 * np.pi, bearing)
    # doolkit's own arithmetic (180 (b - pi/2) / pi + 90), for its values to the last bit.
    return 180 * (bearing - libm.arctan2(np.array([1.0]), np.array([0.0]))[0]) / np.pi + 90


def face_values(mesh: Mesh, by: str) -> np.ndarray:
    """Each face's `by` (one of FACE_VALUES) as doolkit computes it, on `mesh` as given (read
    it as Rvcg does first, `dnekit.mesh.rvcg.rvcg_read`, for doolkit's numbers)."""
    from . import arc, dne, relief, slope

    if by == "slope":
        return slope.slope(mesh, "doolkit").face_slopes
    if by == "inclination":
        return slope.face_inclinations(mesh)
    if by == "orientation":
        return face_orientations(mesh)
    if by == "elevation":
        return relief.face_elevations(mesh)
    if by == "angularity":
        return slope.face_angularity(mesh)
    if by == "dne":
        return dne.doolkit_dne(mesh).energy
    if by == "arc":
        return arc.arc(mesh, preset="doolkit").face_values
    raise ParameterError(f"unknown face value {by!r}; choose from {', '.join(FACE_VALUES)}")


def polygon_networks(
    faces: np.ndarray,
    values: np.ndarray,
    lower: float,
    upper: float,
    min_faces: int = DEFAULT_MIN_FACES,
    face_areas: np.ndarray | None = None,
    adjacency=None,
) -> Patches:
    """The patches of faces whose value lies in [lower, upper] (`poly.network`).

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)                      # 18 faces in 3 rows (by y) of 6
    >>> row = np.floor(V[F][:, :, 1].mean(axis=1) * 3).astype(int)
    >>> values = np.array([1.0, 5.0, 1.0])[row]
    >>> networks = polygon_networks(F, values, 0, 2)
    >>> networks.n_patches, networks.sizes.tolist()
    (2, [6, 6])
    """
    from .opc import face_adjacency, linked_pairs

    if not (np.isfinite(lower) and np.isfinite(upper) and lower <= upper):
        raise ParameterError(f"a range of values needs lower <= upper, got {lower} and {upper}")
    if min_faces < 1:
        raise ParameterError(f"the smallest patch is at least 1 face, got {min_faces}")
    values = np.asarray(values, dtype=np.float64)
    n = len(faces)
    with np.errstate(invalid="ignore"):
        inside = (values >= lower) & (values <= upper)  # NaN: in no range
    adjacency = face_adjacency(faces) if adjacency is None else adjacency
    linked = linked_pairs(np.where(inside, 0, -1), adjacency, "doolkit")
    labels = _components(linked, n)
    sizes = np.bincount(labels[inside], minlength=labels.max() + 1)
    counted = sizes >= min_faces
    # Patches numbered in the order of their first face.
    first_face = np.full(len(sizes), n)
    np.minimum.at(first_face, labels[inside], np.flatnonzero(inside))
    order = np.flatnonzero(counted)[np.argsort(first_face[counted], kind="stable")]
    number = np.zeros(len(sizes), dtype=np.int64)
    number[order] = np.arange(1, len(order) + 1)
    patch = np.where(inside, number[labels], 0)
    areas = np.zeros(len(order))
    if face_areas is not None:
        areas = np.bincount(patch, weights=face_areas, minlength=len(order) + 1)[1:]
    return Patches(float(lower), float(upper), patch, sizes[order], areas)


def _components(linked: np.ndarray, n: int) -> np.ndarray:
    """Each of n faces' connected component in the graph of the `linked` pairs."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    graph = sp.coo_matrix((np.ones(len(linked)), (linked[:, 0], linked[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def bin_edges(values: np.ndarray, by: str, n_bins: int, value_range=None) -> np.ndarray:
    """The n_bins + 1 edges of equal bins over `value_range`, or the value's natural range
    (NATURAL_RANGES), or its faces' smallest to largest value."""
    if n_bins < 1:
        raise ParameterError(f"the number of bins is at least 1, got {n_bins}")
    if value_range is None:
        value_range = NATURAL_RANGES.get(by)
    if value_range is None:
        finite = values[np.isfinite(values)]
        if len(finite) == 0:
            raise ParameterError(f"no face has a {by} value")
        value_range = (float(finite.min()), float(finite.max()))
    low, high = map(float, value_range)
    if not (np.isfinite(low) and np.isfinite(high) and low < high):
        raise ParameterError(f"a range of {by} needs two finite numbers, low < high: {low}, {high}")
    edges = low + (high - low) * np.arange(n_bins + 1) / n_bins
    edges[-1] = high
    return edges


def patches_by_bins(
    mesh: Mesh,
    by: str,
    n_bins: int = 1,
    value_range=None,
    min_faces: int = DEFAULT_MIN_FACES,
) -> list[Patches]:
    """The patches of each of `n_bins` equal bins of the faces' `by` (`face_values`), with
    Rvcg's face areas, on `mesh` as given."""
    import warnings

    from ..mesh.rvcg import vcg_face_areas
    from .opc import face_adjacency

    if len(mesh.faces) == 0:
        raise MeshError("the mesh has no faces", mesh.path)
    values = face_values(mesh, by)
    edges = bin_edges(values, by, n_bins, value_range)
    adjacency = face_adjacency(mesh.faces)
    if len(adjacency.around):
        warnings.warn(
            f"{mesh.name}: {int(adjacency.edge_of.max()) + 1} non-manifold edges: doolkit "
            "pairs the mesh's edges two by two in Rvcg's order, which from such an edge on "
            "joins faces that share no edge; dnekit pairs them as doolkit does (repair the "
            "mesh first: dnekit prep repair)",
            stacklevel=2,
        )
    areas = vcg_face_areas(mesh.vertices, mesh.faces)
    return [
        polygon_networks(mesh.faces, values, low, high, min_faces, areas, adjacency)
        for low, high in zip(edges[:-1], edges[1:], strict=True)
    ]


def opc_bin_areas(
    mesh: Mesh, rotation: float = 0.0, min_faces: int = 3, min_area: float = 0.0
) -> dict[int, float]:
    """molaR 6.0's `OPCbinareas(OPC(mesh, rotation, min_faces, min_area))`: the area of the
    patches of each direction bin (1-8, only the bins some face falls in) that its test
    keeps, on `mesh` as given (read it as Rvcg does first for molaR's numbers).

    OPCbinareas does not apply OPC's own test: it looks at which of the three parameters
    are not 0 and takes, with only `minimum_faces` set, the patches of at least that many
    faces (OPC's patches); with two set, the patches whose area is at least the *third*
    parameter, `minimum_area`, as an area in the mesh's units (with `rotation` and
    `minimum_faces` set and no minimum area, every patch: the bin's whole area); with all
    three or none set, nothing (0 in every bin). dnekit gives those same numbers.
    """
    from ..mesh.rvcg import vcg_face_areas
    from .opc import face_adjacency, linked_pairs, opc_count

    bins = opc_count(mesh, "molar", rotation, min_faces, min_area).face_bins
    areas = vcg_face_areas(mesh.vertices, mesh.faces)
    n_set = sum(value != 0 for value in (rotation, min_faces, min_area))
    # (the threshold, whether it is an area); None: nothing passes
    test = {1: ((rotation, min_faces, min_area)[1], False), 2: (min_area, True)}.get(n_set)
    linked = linked_pairs(bins, face_adjacency(mesh.faces), "molar")
    n = len(bins)
    labels = _components(linked, n)
    member = bins >= 0
    sizes = np.bincount(labels[member], minlength=labels.max() + 1)
    patch_areas = np.bincount(labels[member], weights=areas[member], minlength=labels.max() + 1)
    if test is None:
        kept = np.zeros(len(sizes), dtype=bool)
    else:
        threshold, by_area = test
        kept = (patch_areas if by_area else sizes) >= threshold
    counted = member & kept[labels]
    return {int(b) + 1: float(areas[counted & (bins == b)].sum()) for b in np.unique(bins[member])}
