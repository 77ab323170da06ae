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

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .errors import MeshError, ParameterError
from .geometry import (
    edge_face_groups,
    face_cross_products,
    rotation_about_z,
    sorted_unique_counts,
)
from .mesh import Mesh
from .presets import OPC_PRESETS, check_choice

N_BINS = 8


@dataclass(frozen=True)
class OPCRResult:
    """OPCR and the OPC of each rotation (degrees rotated, patch count)."""

    opcr: float
    runs: tuple[tuple[float, int], ...]


def opc_bins(normals: np.ndarray, preset: str = "molar", rotation: float = 0.0) -> np.ndarray:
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
        return _doolkit_bins(x, y, rotation)
    if preset == "molar":
        breaks = np.linspace(-np.pi, np.pi, 9)
        with np.errstate(invalid="ignore"):
            angle = np.arctan2(y, x)
        # R's .bincode with right-closed intervals: bin k holds (break k, break k+1].
        bins = np.searchsorted(breaks, angle, side="left") - 1
        bins[(bins < 0) | (bins > 7) | np.isnan(angle)] = -1
        return _fill_like_molar(bins)
    degrees = np.degrees(np.arctan2(y, x))
    degrees = np.where(degrees < 0, degrees + 360, degrees)
    bins = (((degrees + 22.5) % 360) // 45).astype(np.int64)
    bins[x == 0] = -1
    return bins


def _doolkit_bins(x: np.ndarray, y: np.ndarray, rotation: float) -> np.ndarray:
    """doolkit's bins: bin k holds bearings in [45 k + rotation, 45 (k + 1) + rotation),
    the last one wrapping past 360 degrees."""
    with np.errstate(invalid="ignore"):
        bearing = np.degrees(np.mod(np.arctan2(x, y), 2 * np.pi))
    width = 360 / N_BINS
    bins = np.full(len(x), -1, dtype=np.int64)
    for k in range(N_BINS):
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
    """Pairs of faces that share an edge, as (k, 2) rows; faces around a non-manifold edge
    are all paired."""
    _, owners, starts = edge_face_groups(faces)
    sizes = np.diff(np.append(starts, len(owners)))
    pairs = []
    for size in np.unique(sizes[sizes > 1]):
        groups = owners[starts[sizes == size][:, None] + np.arange(size)]
        for a in range(size):
            for b in range(a + 1, size):
                pairs.append(groups[:, [a, b]])
    if not pairs:
        return np.empty((0, 2), dtype=np.int64)
    pairs = np.concatenate(pairs)
    # Sorted, distinct (smaller, larger) rows: faces sharing two edges are paired once.
    keys, _ = sorted_unique_counts(pairs.min(axis=1) * len(faces) + pairs.max(axis=1))
    return np.column_stack([keys // len(faces), keys % len(faces)])


def opc(bins: np.ndarray, pairs: np.ndarray, min_faces: int, preset: str = "molar") -> int:
    """Number of patches of at least `min_faces` faces, given each face's bin and the pairs
    of edge-adjacent faces."""
    return int(patches_per_bin(bins, pairs, min_faces, preset).sum())


def patches_per_bin(
    bins: np.ndarray,
    pairs: np.ndarray,
    min_faces: int,
    preset: str = "molar",
    face_areas: np.ndarray | None = None,
    min_area: float = 0.0,
) -> np.ndarray:
    """Patches counted in each of the 8 bins: groups of edge-connected faces of one bin
    with at least `min_faces` faces or, when `min_area` > 0 (molaR's `minimum_area`), with
    an area above `min_area` times the total of `face_areas`."""
    return _patches(bins, pairs, min_faces, preset, face_areas, min_area)[0]


def _patches(bins, pairs, min_faces, preset, face_areas, min_area):
    """(patches counted per bin, whether each face belongs to a counted patch)."""
    same = (bins[pairs[:, 0]] == bins[pairs[:, 1]]) & (bins[pairs[:, 0]] >= 0)
    linked = pairs[same]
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
    return np.bincount(patch_bin[kept], minlength=N_BINS), member & kept[labels]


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


def _min_faces(preset: str, min_faces: int | None) -> int:
    check_choice("preset", preset, OPC_PRESETS)
    min_faces = OPC_PRESETS[preset]["min_faces"] if min_faces is None else min_faces
    if min_faces < 1:
        raise ParameterError(f"min_faces must be at least 1, got {min_faces}")
    return min_faces


def _turned_normals(cross: np.ndarray, degrees: float) -> np.ndarray:
    """Unit face normals turned about Z by `degrees` (molaR's rotation of the normals)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        normals = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    turn = np.radians(degrees)
    x, y = normals[:, 0], normals[:, 1]
    return np.column_stack(
        [x * np.cos(turn) - y * np.sin(turn), x * np.sin(turn) + y * np.cos(turn), normals[:, 2]]
    )


def _morphotester_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    normals = face_cross_products(vertices, faces)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return normals / np.where(length < np.spacing(1.0), 1.0, length)


def _bins_at(preset: str, cross: np.ndarray, degrees: float) -> np.ndarray:
    """Each face's bin with the mesh (molaR) or the bins (doolkit) turned by `degrees`."""
    if preset == "doolkit":
        # A face of zero area has a NaN normal in doolkit (no bin); a flat face has the
        # bearing 0.
        return opc_bins(_turned_normals(cross, 0.0), "doolkit", rotation=degrees)
    return opc_bins(_turned_normals(cross, degrees), preset)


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

    Examples
    --------
    >>> from dnekit.shapes import icosphere
    >>> V, F = icosphere(2)
    >>> result = opc_count(Mesh(V, F))
    >>> result.opc == sum(result.per_bin), len(result.per_bin)
    (True, 8)
    """
    min_faces = _min_faces(preset, min_faces)
    if not (np.isfinite(rotation) and np.isfinite(min_area) and 0 <= min_area < 1):
        raise ParameterError(
            f"rotation must be finite and min_area a fraction in [0, 1), got "
            f"{rotation} and {min_area}"
        )
    cross = _checked_cross_products(mesh)
    if preset == "morphotester":
        turn = np.radians(rotation)
        spin = rotation_about_z(turn)
        vertices = (mesh.vertices - mesh.vertices.mean(axis=0)) @ spin.T
        bins = opc_bins(_morphotester_normals(vertices, mesh.faces), preset)
    else:
        bins = _bins_at(preset, cross, rotation)
    counts, counted_faces = _patches(
        bins,
        edge_adjacent_face_pairs(mesh.faces),
        min_faces,
        preset,
        0.5 * np.linalg.norm(cross, axis=1),
        min_area,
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
    pairs = edge_adjacent_face_pairs(mesh.faces)
    runs = []
    vertices = mesh.vertices - mesh.vertices.mean(axis=0)
    for step in range(steps):
        degrees = step * step_degrees
        if preset == "morphotester":
            if step > 0:
                # MorphoTester turns the vertices by one step at a time.
                turn = np.radians(step_degrees)
                rotation = rotation_about_z(turn)
                vertices = vertices @ rotation.T
            bins = opc_bins(_morphotester_normals(vertices, mesh.faces), preset)
        else:
            bins = _bins_at(preset, cross, degrees)
        runs.append((degrees, opc(bins, pairs, min_faces, preset)))
    mean = float(np.mean([count for _, count in runs]))
    return OPCRResult(opcr=round(mean, 2) if preset == "molar" else mean, runs=tuple(runs))
