"""Orientation patch count (Evans et al. 2007) and its rotated mean OPCR, as molaR and
MorphoTester compute them.

Each face gets the direction of the XY part of its normal, binned into 8 sectors of 45
degrees; a patch is a group of faces of one bin connected through shared edges; OPC counts
the patches of at least `min_faces` faces, and OPCR averages OPC over rotations of the mesh
about Z. The mesh must have its occlusal plane in XY.

The two programs differ in details that change the count:

- molaR 6.0 bins the angle atan2(ny, nx) into (-180, -135], ..., (135, 180] and rotates the
  face normals by each step; a face whose angle has no bin (a zero normal) takes the bin of
  the next face. A face with no neighbour of its bin is a patch of one face.
- MorphoTester 1.1.1 bins into sectors centred on 0, 45, ... degrees, rotates the vertices
  step by step, treats faces whose normal has an x component of exactly 0 as flat (in no
  patch), and counts only faces that touch a face of their own bin.
- doolkit 1.42 bins the compass bearing of the normal (clockwise from +Y, `orient()`) into
  [0, 45), [45, 90), ... and turns the bins, not the mesh, by each rotation; a patch is a
  group of at least `min.size` (3) edge-connected faces of one bin.

molaR's `OPC()` can also count only the patches whose area exceeds a fraction of the
surface's area (`minimum_area`, which then replaces `minimum_faces`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import MeshError, ParameterError
from ..mesh.connectivity import by_faces
from ..mesh.core import Mesh
from ..mesh.geometry import (
    edge_face_groups,
    face_cross_products,
    rotation_about_z,
    rows_times,
    sorted_unique_counts,
)
from ..numerics import libm
from ..presets import OPC_PRESETS, check_choice

N_BINS = 8


@dataclass(frozen=True)
class OPCRResult:
    """OPCR and the OPC of each rotation (degrees rotated, patch count)."""

    opcr: float
    runs: tuple[tuple[float, int], ...]


def opc_bins(
    normals: np.ndarray, preset: str = "molar", rotation: float = 0.0, n_bins: int = N_BINS
) -> np.ndarray:
    """Direction bin (0..7) of every face normal; -1 for a face in no bin (MorphoTester's
    flat faces, doolkit's faces without a normal). `rotation` (degrees) turns doolkit's
    bins; molaR and MorphoTester turn the mesh instead (`opcr`).

    Examples
    --------
    >>> normals = np.array([[1.0, 0.1, 0.5], [-1.0, -0.1, 0.5], [0.0, 1.0, 0.5]])
    >>> opc_bins(normals, "molar").tolist(), opc_bins(normals, "morphotester").tolist()
    ([4, 0, 5], [0, 4, -1])
    >>> opc_bins(normals, "doolkit").tolist()
    [1, 5, 0]
    """
    x, y = normals[:, 0], normals[:, 1]
    if preset == "doolkit":
        return _doolkit_bins(x, y, rotation, n_bins)
    if preset == "molar":
        breaks = np.linspace(-np.pi, np.pi, 9)
        with np.errstate(invalid="ignore"):
            angle = libm.arctan2(y, x)
        # R's .bincode with right-closed intervals: bin k holds (break k, break k+1].
        bins = np.searchsorted(breaks, angle, side="left") - 1
        bins[(bins < 0) | (bins > 7) | np.isnan(angle)] = -1
        return _fill_like_molar(bins)
    degrees = np.degrees(libm.arctan2(y, x))
    degrees = np.where(degrees < 0, degrees + 360, degrees)
    bins = (((degrees + 22.5) % 360) // 45).astype(np.int64)
    bins[x == 0] = -1
    return bins


def _doolkit_bins(x: np.ndarray, y: np.ndarray, rotation: float, n_bins: int) -> np.ndarray:
    """doolkit's bins: bin k holds bearings in [w k + rotation, w (k + 1) + rotation), w =
    360 / n_bins, a bin reaching past 360 degrees wrapping to 0. Below 0 nothing wraps: with
    a negative rotation (its manual's 4 bins at -45 degrees) the bearings of the last
    -rotation degrees fall in no bin, as in doolkit."""
    with np.errstate(invalid="ignore"):
        bearing = np.degrees(np.mod(libm.arctan2(x, y), 2 * np.pi))
    width = 360 / n_bins
    bins = np.full(len(x), -1, dtype=np.int64)
    for k in range(n_bins):
        low, high = k * width + rotation, (k + 1) * width + rotation
        inside = (bearing >= low) & (bearing < high)
        if high >= 360:
            inside |= bearing < high - 360
        bins[inside & (bins < 0)] = k
    return bins


def _fill_like_molar(bins: np.ndarray) -> np.ndarray:
    """molaR gives a face without a bin the bin of the next face that has one, wrapping to
    the second face (its loop's indexing skips the first)."""
    bins = bins.copy()
    n = len(bins)
    if not (bins >= 0).any():
        return bins
    for i in np.flatnonzero(bins < 0):
        replace = i + 1
        while replace >= n or bins[replace] < 0:
            if replace + 1 >= n:
                replace = 0
            replace += 1
        bins[i] = bins[replace]
    return bins


def edge_adjacent_face_pairs(faces: np.ndarray) -> np.ndarray:
    """Pairs of faces that share an edge, as (k, 2) rows, smaller face first, sorted; every
    two faces around a non-manifold edge are a pair (MorphoTester's rule)."""
    adjacency = face_adjacency(faces)
    groups = _non_manifold_pairs(adjacency)
    return _distinct_pairs(np.concatenate([adjacency.pairs, groups[:, :2]]), len(faces))


@dataclass(frozen=True)
class FaceAdjacency:
    """Faces that share an edge: `pairs`, the two faces of every manifold edge (smaller
    face first, sorted, each pair once), and `around`, the faces of every non-manifold edge
    (three or more faces), grouped by edge as `edge_of` numbers them."""

    pairs: np.ndarray
    around: np.ndarray
    edge_of: np.ndarray
    doolkit_pairs: np.ndarray | None = None  # `doolkit_face_pairs`, where edges are non-manifold


@by_faces
def face_adjacency(faces: np.ndarray) -> FaceAdjacency:
    """The `FaceAdjacency` of a mesh's faces.

    Examples
    --------
    >>> fin = face_adjacency(np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [2, 1, 5]]))
    >>> fin.pairs.tolist(), fin.around.tolist()     # edge 1-2 is manifold, 0-1 is not
    ([[0, 3]], [0, 1, 2])
    """
    _, owners, starts = edge_face_groups(faces)
    sizes = np.diff(np.append(starts, len(owners)))
    pairs = owners[starts[sizes == 2][:, None] + np.arange(2)]
    wide = sizes > 2
    around = owners[np.repeat(wide, sizes)]
    edge_of = np.repeat(np.arange(int(wide.sum())), sizes[wide])
    doolkit = doolkit_face_pairs(faces) if wide.any() else None
    return FaceAdjacency(_distinct_pairs(pairs, len(faces)), around, edge_of, doolkit)


def _distinct_pairs(pairs: np.ndarray, n_faces: int) -> np.ndarray:
    """Sorted, distinct (smaller, larger) rows: faces sharing two edges are paired once."""
    if len(pairs) == 0:
        return np.empty((0, 2), dtype=np.int64)
    keys, _ = sorted_unique_counts(pairs.min(axis=1) * n_faces + pairs.max(axis=1))
    return np.column_stack([keys // n_faces, keys % n_faces])


def _non_manifold_pairs(adjacency: FaceAdjacency) -> np.ndarray:
    """Every two faces around one non-manifold edge, as rows (face, face, edge)."""
    around, edge_of = adjacency.around, adjacency.edge_of
    if len(around) == 0:
        return np.zeros((0, 3), dtype=np.int64)
    starts = np.flatnonzero(np.r_[True, edge_of[1:] != edge_of[:-1]])
    sizes = np.diff(np.append(starts, len(around)))
    rows = []
    for size in np.unique(sizes):
        first = starts[sizes == size]
        for a in range(size):
            for b in range(a + 1, size):
                rows.append(np.column_stack([around[first + a], around[first + b], edge_of[first]]))
    return np.concatenate(rows)


def doolkit_face_pairs(faces: np.ndarray) -> np.ndarray:
    """The pairs of faces doolkit 1.42 joins (its `opc()` and `poly.network()`): Rvcg's
    `vcgGetEdge(mesh, unique = FALSE)` lists every face's three edges (face by face, corner
    by corner), R orders them by their two vertices (stably), and doolkit takes the edges
    not on the border two by two. Across a manifold edge that pairs its two faces; across
    an edge of three faces it pairs two of them and the third with the next edge's first
    face, and so on down the list (R recycles the first face for an odd count). Rows
    (first, second), in doolkit's order.

    Examples
    --------
    >>> fin = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [2, 1, 5]])
    >>> doolkit_face_pairs(fin).tolist()   # edge 0-1 has three faces; 1-2 two
    [[0, 1], [2, 0], [3, 0]]
    """
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return np.empty((0, 2), dtype=np.int64)
    ends = np.roll(faces, -1, axis=1)
    low, high = np.minimum(faces, ends).ravel(), np.maximum(faces, ends).ravel()
    owner = np.repeat(np.arange(len(faces)), 3)
    keys = low * (int(faces.max()) + 1) + high
    order = np.argsort(keys, kind="stable")
    keys, owner = keys[order], owner[order]
    distinct, first, counts = np.unique(keys, return_index=True, return_counts=True)
    shared = np.repeat(counts > 1, counts)  # VCGlib's border: an edge of one face
    listed = owner[shared]
    if len(listed) % 2:
        listed = np.append(listed, listed[0])  # R's matrix() recycles
    return listed.reshape(-1, 2)


def linked_pairs(bins: np.ndarray, adjacency: FaceAdjacency, preset: str = "molar") -> np.ndarray:
    """The pairs of faces of one bin that a patch joins across an edge.

    Across a manifold edge, its two faces when they share a bin. Across a non-manifold
    edge (three or more faces) the programs differ: molaR groups each bin's faces by edge
    and joins two faces only where exactly two of that bin lie on the edge (three or more
    of one bin join none of them); MorphoTester joins every two faces of a bin that share
    the edge's two vertices; doolkit pairs the half-edges of the whole mesh two by two in the
    order Rvcg lists them (`doolkit_face_pairs`), which from such an edge on joins faces
    that share no edge (its OPC then differs from molaR's by a factor of three on a real
    molar): dnekit pairs them so too, and `opc_count` and `opcr` warn.

    Examples
    --------
    >>> fold = face_adjacency(np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 0, 5]]))
    >>> linked_pairs(np.array([6, 6, 6, 2]), fold, "molar").tolist()   # three of bin 6
    []
    >>> linked_pairs(np.array([6, 6, 6, 2]), fold, "morphotester").tolist()
    [[0, 1], [0, 2], [1, 2]]
    """
    pairs = adjacency.pairs
    same = (bins[pairs[:, 0]] == bins[pairs[:, 1]]) & (bins[pairs[:, 0]] >= 0)
    if len(adjacency.around) == 0:
        return pairs[same]  # distinct and sorted already
    if preset == "doolkit":
        listed = adjacency.doolkit_pairs
        together = (bins[listed[:, 0]] == bins[listed[:, 1]]) & (bins[listed[:, 0]] >= 0)
        return _distinct_pairs(listed[together], len(bins))
    linked = [pairs[same]]
    wide = _non_manifold_pairs(adjacency)
    if len(wide):
        a, b, edge = wide.T
        together = (bins[a] == bins[b]) & (bins[a] >= 0)
        if preset == "molar":
            # How many faces of each bin lie on each non-manifold edge.
            width = int(bins.max()) + 2
            keys = adjacency.edge_of * width + (bins[adjacency.around] + 1)
            distinct, counts = sorted_unique_counts(keys)
            on_edge = counts[np.searchsorted(distinct, edge * width + bins[a] + 1)]
            together &= on_edge == 2
        linked.append(wide[together][:, :2])
    return _distinct_pairs(np.concatenate(linked), len(bins))


def opc(bins: np.ndarray, adjacency: FaceAdjacency, min_faces: int, preset: str = "molar") -> int:
    """Number of patches of at least `min_faces` faces, given each face's bin and which
    faces share an edge (`face_adjacency`)."""
    return int(patches_per_bin(bins, adjacency, min_faces, preset).sum())


def patches_per_bin(
    bins: np.ndarray,
    adjacency: FaceAdjacency,
    min_faces: int,
    preset: str = "molar",
    face_areas: np.ndarray | None = None,
    min_area: float = 0.0,
) -> np.ndarray:
    """Patches counted in each of the 8 bins: groups of edge-connected faces of one bin
    (`linked_pairs`) with at least `min_faces` faces or, when `min_area` > 0 (molaR's
    `minimum_area`), with an area above `min_area` times the total of `face_areas`."""
    return _patches(bins, adjacency, min_faces, preset, face_areas, min_area)[0]


def _patches(bins, adjacency, min_faces, preset, face_areas, min_area, n_bins=N_BINS):
    """(patches counted per bin, whether each face belongs to a counted patch)."""
    linked = linked_pairs(bins, adjacency, preset)
    n = len(bins)
    graph = sp.coo_matrix((np.ones(len(linked)), (linked[:, 0], linked[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    member = bins >= 0
    if preset == "morphotester":
        # Only faces that touch a face of their own bin belong to a patch.
        member = np.zeros(n, dtype=bool)
        member[linked.reshape(-1)] = True
    sizes = np.bincount(labels[member], minlength=labels.max() + 1)
    if min_area > 0:
        patch_areas = np.bincount(
            labels[member], weights=face_areas[member], minlength=labels.max() + 1
        )
        counted = patch_areas > min_area * face_areas.sum()
    else:
        counted = sizes >= max(min_faces, 1)
    patch_bin = np.full(labels.max() + 1, -1)
    patch_bin[labels[member]] = bins[member]
    kept = counted & (patch_bin >= 0)
    return np.bincount(patch_bin[kept], minlength=n_bins), member & kept[labels]


def _adjacency(mesh: Mesh, preset: str) -> FaceAdjacency:
    """The mesh's `face_adjacency`, with doolkit's warning where it has non-manifold
    edges (see `linked_pairs`)."""
    adjacency = face_adjacency(mesh.faces)
    if preset == "doolkit" and len(adjacency.around):
        warnings.warn(
            f"{mesh.name}: {int(adjacency.edge_of.max()) + 1} non-manifold edges: doolkit "
            "pairs the mesh's edges two by two in Rvcg's order, which from such an edge on "
            "joins faces that share no edge; dnekit pairs them as doolkit does (its OPC), "
            "which no other program's OPC would count: repair the mesh (dnekit prep repair)",
            stacklevel=3,
        )
    return adjacency


def _checked_cross_products(mesh: Mesh) -> np.ndarray:
    """The face cross products, refusing a mesh on which no face has a direction."""
    cross = face_cross_products(mesh.vertices, mesh.faces)
    if not np.isfinite(cross).all() or not np.any(np.linalg.norm(cross, axis=1) > 0):
        raise MeshError(
            "no face has a usable normal (the coordinates are too small, too "
            "large or not finite for their cross products)",
            mesh.path,
        )
    if not np.any(cross[:, :2] != 0):
        raise MeshError(
            "every face lies flat in XY: OPC needs faces with a direction "
            "(occlusal plane in XY, crown up)",
            mesh.path,
        )
    return cross


def _check_bins(preset: str, n_bins: int) -> None:
    if n_bins != N_BINS and preset != "doolkit":
        raise ParameterError(
            f"{n_bins} bins: only doolkit's OPC takes another number of bins than 8 "
            "(molaR and MorphoTester count 8)"
        )
    if not 2 <= n_bins <= 360:
        raise ParameterError(f"the number of bins must lie in 2..360, got {n_bins}")


def _min_faces(preset: str, min_faces: int | None) -> int:
    check_choice("preset", preset, OPC_PRESETS)
    min_faces = OPC_PRESETS[preset]["min_faces"] if min_faces is None else min_faces
    if min_faces < 1:
        raise ParameterError(f"min_faces must be at least 1, got {min_faces}")
    return min_faces


def _unit_normals(cross: np.ndarray) -> np.ndarray:
    """Unit face normals from the cross products (NaN rows for faces of zero area)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return cross / np.linalg.norm(cross, axis=1, keepdims=True)


def _turned_normals(normals: np.ndarray, degrees: float) -> np.ndarray:
    """Unit face normals turned about Z by `degrees` (molaR's rotation of the normals),
    also by 0: the turn's arithmetic gives some zeros another sign, which atan2 sees."""
    turn = np.radians(degrees)
    x, y = normals[:, 0], normals[:, 1]
    c, s = math.cos(turn), math.sin(turn)
    return np.column_stack([x * c - y * s, x * s + y * c, normals[:, 2]])


def _morphotester_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    normals = face_cross_products(vertices, faces)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return normals / np.where(length < np.spacing(1.0), 1.0, length)


def _bins_at(preset: str, normals: np.ndarray, degrees: float, n_bins: int = N_BINS) -> np.ndarray:
    """Each face's bin (unit `normals`) with the mesh (molaR) or the bins (doolkit) turned
    by `degrees`."""
    if preset == "doolkit":
        # A face of zero area has a NaN normal in doolkit (no bin); a flat face has the
        # bearing 0.
        return opc_bins(normals, "doolkit", rotation=degrees, n_bins=n_bins)
    return opc_bins(_turned_normals(normals, degrees), preset)


@dataclass(frozen=True, eq=False)
class OPCResult:
    """OPC at one orientation, the patches counted in each of the 8 bins, and per face its
    bin (-1: none, a face with no direction) and whether it lies in a counted patch (what
    molaR's `OPC3d` colours)."""

    opc: int
    per_bin: tuple[int, ...]
    face_bins: np.ndarray | None = None
    counted_faces: np.ndarray | None = None


def opc_count(
    mesh: Mesh,
    preset: str = "molar",
    rotation: float = 0.0,
    min_faces: int | None = None,
    min_area: float = 0.0,
    n_bins: int = N_BINS,
) -> OPCResult:
    """OPC of a mesh at one orientation.

    Parameters
    ----------
    mesh : Mesh, with its occlusal plane in XY
    preset : "molar" (molaR 6.0 `OPC()`), "morphotester" or "doolkit" (doolkit 1.42 `opc()`)
    rotation : degrees the mesh is turned about Z (molaR's and MorphoTester's) or the bins
        are (doolkit's)
    min_faces : smallest counted patch (molaR and doolkit 3, MorphoTester 5)
    min_area : when above 0, count instead the patches whose area exceeds this fraction of
        the surface's area (molaR's `minimum_area`)
    n_bins : the number of direction bins: 8, or any number for doolkit (its `bins`;
        its manual's example uses 4)

    Examples
    --------
    >>> from dnekit.mesh.shapes import icosphere
    >>> V, F = icosphere(2)
    >>> result = opc_count(Mesh(V, F))
    >>> result.opc == sum(result.per_bin), len(result.per_bin)
    (True, 8)
    """
    min_faces = _min_faces(preset, min_faces)
    _check_bins(preset, n_bins)
    if not (np.isfinite(rotation) and np.isfinite(min_area) and 0 <= min_area < 1):
        raise ParameterError(
            f"rotation must be finite and min_area a fraction in [0, 1), got "
            f"{rotation} and {min_area}"
        )
    cross = _checked_cross_products(mesh)
    if preset == "morphotester":
        turn = np.radians(rotation)
        spin = rotation_about_z(turn)
        vertices = rows_times(mesh.vertices - mesh.vertices.mean(axis=0), spin)
        bins = opc_bins(_morphotester_normals(vertices, mesh.faces), preset)
    else:
        bins = _bins_at(preset, _unit_normals(cross), rotation, n_bins)
    counts, counted_faces = _patches(
        bins,
        _adjacency(mesh, preset),
        min_faces,
        preset,
        0.5 * np.linalg.norm(cross, axis=1),
        min_area,
        n_bins,
    )
    return OPCResult(
        opc=int(counts.sum()),
        per_bin=tuple(int(c) for c in counts),
        face_bins=bins,
        counted_faces=counted_faces,
    )


def opcr(
    mesh: Mesh,
    preset: str = "molar",
    steps: int = 8,
    step_degrees: float = 5.625,
    min_faces: int | None = None,
) -> OPCRResult:
    """OPCR: mean OPC over `steps` rotations about Z of `step_degrees` each.

    Parameters
    ----------
    mesh : Mesh, with its occlusal plane in XY
    preset : "molar", "morphotester" or "doolkit" (which turns its bins, not the mesh)
    steps, step_degrees : the rotations 0, step, 2 step, ...
    min_faces : patches smaller than this are not counted (molaR 3, MorphoTester 5)

    Raises
    ------
    MeshError
        When every face lies flat in XY (no face has a direction).
    """
    min_faces = _min_faces(preset, min_faces)
    if steps < 1:
        raise ParameterError(f"steps must be at least 1, got {steps}")
    if not (np.isfinite(step_degrees) and 0 < step_degrees <= 360):
        raise ParameterError(
            f"the rotation step must be a number of degrees in (0, 360], got {step_degrees}"
        )
    cross = _checked_cross_products(mesh)
    adjacency = _adjacency(mesh, preset)
    normals = _unit_normals(cross)
    runs = []
    vertices = mesh.vertices - mesh.vertices.mean(axis=0)
    for step in range(steps):
        degrees = step * step_degrees
        if preset == "morphotester":
            if step > 0:
                # MorphoTester turns the vertices by one step at a time.
                turn = np.radians(step_degrees)
                rotation = rotation_about_z(turn)
                vertices = rows_times(vertices, rotation)
            bins = opc_bins(_morphotester_normals(vertices, mesh.faces), preset)
        else:
            bins = _bins_at(preset, normals, degrees)
        runs.append((degrees, opc(bins, adjacency, min_faces, preset)))
    mean = float(np.mean([count for _, count in runs]))
    return OPCRResult(opcr=round(mean, 2) if preset == "molar" else mean, runs=tuple(runs))
