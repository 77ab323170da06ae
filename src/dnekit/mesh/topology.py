"""How a mesh's faces are connected: winding, non-manifold edges and vertices, orientability.

A real scan is not always a clean 2-manifold. What is counted here, and how:

- Faces that repeat a vertex index (degenerate) and the second and later copies of a face
  with the same three corners in any order (duplicates) are counted apart and left out of
  everything below: they are not flips, and a duplicated face would make every edge of it
  look non-manifold.
- An edge is a boundary edge with one face, manifold with two, non-manifold with three or
  more (a fin, or a fold of the scan pinched onto itself: four faces in two pairs).
- A winding conflict is a manifold edge that its two faces traverse in the same direction
  (one of them is flipped). Non-manifold edges have no such test: which of their faces
  belong together is not known from the connectivity alone.
- A non-manifold vertex is one whose faces fall into more than one fan, faces of a fan
  being joined through the edges at that vertex (a bow-tie: two fans touching at a point).
- The mesh is orientable when its faces can be wound so that no manifold edge conflicts;
  a Möbius strip cannot. `coherent_orientation` finds that winding, each connected sheet
  keeping the winding most of its faces have.

Examples
--------
>>> faces = np.array([[0, 1, 2], [2, 1, 3], [1, 0, 4], [0, 1, 5]])   # a fin on edge 0-1
>>> summary = topology(faces)
>>> summary.non_manifold_edges, summary.inconsistent_edges, summary.orientable
(1, 0, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import component_labels, first_occurrences, sorted_unique_counts

# What reading refuses, and the one warning it gives (dnekit.mesh.formats.load_mesh).
NOT_ORIENTABLE = (
    "the surface is not orientable: no winding of its faces agrees across every edge (as on "
    "a Möbius strip), so its normals, and every metric built on them, are undefined; no repair "
    "can orient it: re-mesh the scan, or cut the surface where it twists"
)


def flipped_faces_message(conflicts: int, turned: int) -> str:
    """The refusal of an orientable mesh with faces wound against their neighbours."""
    return (
        f"inconsistent winding: {conflicts} edges are traversed the same way by the two faces "
        f"on them ({turned} faces are flipped against their neighbours, which turns their "
        "normals inside out and every normal-based metric wrong); `dnekit prep repair IN OUT` "
        "turns them back"
    )


def winding_problem(faces: np.ndarray, conflicts: int) -> str | None:
    """Why reading refuses a mesh with `conflicts` winding conflicts (None for none): its
    flipped faces, with the repair, or that it cannot be oriented at all."""
    if not conflicts:
        return None
    turn, orientable = coherent_orientation(faces)
    if not orientable:
        return NOT_ORIENTABLE
    return flipped_faces_message(conflicts, int(turn.sum()))


def non_manifold_message(count: int) -> str:
    """The warning for a mesh with non-manifold edges, which is measured."""
    return (
        f"{count} non-manifold edges (three or more faces on one edge): measured as the "
        "reference programs measure them (docs/methods.md, 'Non-manifold edges'); "
        "`dnekit prep repair IN OUT` splits them"
    )


# The corners of a face's k-th edge: k to k + 1.
_EDGE_CORNERS = ((0, 1), (1, 2), (2, 0))


@dataclass(frozen=True)
class Topology:
    """What `topology` counts (see the module's text)."""

    degenerate_faces: int
    duplicate_faces: int
    boundary_edges: int
    non_manifold_edges: int
    non_manifold_vertices: int
    inconsistent_edges: int
    orientable: bool


def usable_faces(faces: np.ndarray) -> np.ndarray:
    """Mask of the faces topology is computed on: no repeated vertex, and the first of
    faces with the same three corners.

    Examples
    --------
    >>> usable_faces(np.array([[0, 1, 2], [2, 1, 0], [0, 0, 1], [1, 2, 3]])).tolist()
    [True, False, False, True]
    """
    faces = np.asarray(faces)
    distinct = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 2] != faces[:, 0])
    )
    usable = np.zeros(len(faces), dtype=bool)
    rows = np.flatnonzero(distinct)
    if len(rows):
        first, _ = first_occurrences(np.sort(faces[rows], axis=1))
        usable[rows[first]] = True
    return usable


@dataclass(frozen=True)
class _Incidences:
    """Every (face, edge slot) of the usable faces, grouped by undirected edge.

    `face[i]`, `slot[i]` (0..2) and `forward[i]` (traversed from the smaller vertex to the
    larger) of incidence i, incidences in order of their edge; `starts` and `counts` give
    each edge's run."""

    face: np.ndarray
    slot: np.ndarray
    forward: np.ndarray
    starts: np.ndarray
    counts: np.ndarray


def _incidences(faces: np.ndarray, usable: np.ndarray) -> _Incidences:
    faces = np.asarray(faces, dtype=np.int64)
    rows = np.flatnonzero(usable)
    tails = np.concatenate([faces[rows, a] for a, _ in _EDGE_CORNERS])
    heads = np.concatenate([faces[rows, b] for _, b in _EDGE_CORNERS])
    face = np.tile(rows, 3)
    slot = np.repeat(np.arange(3), len(rows))
    width = int(faces.max()) + 1 if faces.size else 1
    keys = np.minimum(tails, heads) * width + np.maximum(tails, heads)
    order = np.argsort(keys, kind="stable")
    keys = keys[order]
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]]) if len(keys) else keys
    counts = np.diff(np.append(starts, len(keys)))
    return _Incidences(face[order], slot[order], (tails < heads)[order], starts, counts)


def _manifold_pairs(incidences: _Incidences) -> tuple[np.ndarray, np.ndarray]:
    """The two incidences of every manifold edge, as two arrays of incidence positions."""
    starts = incidences.starts[incidences.counts == 2]
    return starts, starts + 1


def winding_conflicts(faces: np.ndarray) -> int:
    """How many manifold edges their two faces traverse in the same direction (one of the
    two is flipped). Degenerate and repeated faces and non-manifold edges do not count.

    Examples
    --------
    >>> winding_conflicts(np.array([[0, 1, 2], [2, 1, 3]]))    # consistent
    0
    >>> winding_conflicts(np.array([[0, 1, 2], [1, 2, 3]]))    # the second one flipped
    1
    >>> winding_conflicts(np.array([[0, 1, 2], [0, 1, 3], [1, 0, 4], [1, 0, 5]]))  # a fold
    0
    """
    faces = np.asarray(faces)
    if len(faces) == 0:
        return 0
    incidences = _incidences(faces, usable_faces(faces))
    first, second = _manifold_pairs(incidences)
    return int((incidences.forward[first] == incidences.forward[second]).sum())


def non_manifold_edges(faces: np.ndarray) -> int:
    """How many edges hold three or more (usable) faces."""
    faces = np.asarray(faces)
    if len(faces) == 0:
        return 0
    return int((_incidences(faces, usable_faces(faces)).counts > 2).sum())


def coherent_orientation(faces: np.ndarray) -> tuple[np.ndarray, bool]:
    """Which faces to turn so that no manifold edge conflicts, and whether that is possible.

    Each face is a pair of states, as wound and turned; a manifold edge joins the states
    that agree across it. The surface is orientable when no face's two states end up
    joined. Each joined set of faces (a sheet: faces linked through manifold edges) keeps
    the winding most of its faces have; a sheet that cannot be oriented is left as it is.
    Degenerate and repeated faces are never turned.

    Returns
    -------
    turn : (m,) bool, the faces to turn
    orientable : bool

    Examples
    --------
    >>> # the first face against the two others, which agree: the first is turned
    >>> turn, orientable = coherent_orientation(np.array([[0, 1, 2], [1, 2, 3], [3, 2, 4]]))
    >>> turn.tolist(), orientable
    ([True, False, False], True)
    """
    faces = np.asarray(faces)
    m = len(faces)
    turn = np.zeros(m, dtype=bool)
    if m == 0:
        return turn, True
    incidences = _incidences(faces, usable_faces(faces))
    first, second = _manifold_pairs(incidences)
    f, g = incidences.face[first], incidences.face[second]
    # Opposite directions: f and g agree as they are; the same direction: f as it is
    # agrees with g turned.
    flip = (incidences.forward[first] == incidences.forward[second]).astype(np.int64) * m
    _, labels = component_labels(2 * m, np.r_[f, f + m], np.r_[g + flip, g + m - flip])
    wound, turned = labels[:m], labels[m:]
    orientable = bool((wound != turned).all())
    # The faces that stay as they are in each state's set: the majority keeps its winding.
    as_wound = np.bincount(wound, minlength=labels.max() + 1)
    keep = (as_wound[wound] > as_wound[turned]) | (
        (as_wound[wound] == as_wound[turned]) & (wound <= turned)
    )
    turn = ~keep & (wound != turned)
    return turn, orientable


def non_manifold_vertices(faces: np.ndarray) -> np.ndarray:
    """The vertices whose (usable) faces form more than one fan, sorted.

    Examples
    --------
    >>> non_manifold_vertices(np.array([[0, 1, 2], [0, 3, 4]])).tolist()   # a bow-tie
    [0]
    """
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return np.zeros(0, dtype=np.int64)
    usable = usable_faces(faces)
    return _fan_owners(faces, usable, _incidences(faces, usable))


def _fan_owners(faces: np.ndarray, usable: np.ndarray, incidences: _Incidences) -> np.ndarray:
    """`non_manifold_vertices` from the usable faces' incidences."""
    m = len(faces)
    # Consecutive incidences of one edge join the corners of its two ends in their faces.
    inside = np.ones(len(incidences.face), dtype=bool)
    inside[incidences.starts] = False
    later = np.flatnonzero(inside)
    earlier = later - 1
    corners = []
    for position in (earlier, later):
        face, slot = incidences.face[position], incidences.slot[position]
        tail = 3 * face + slot
        head = 3 * face + (slot + 1) % 3
        # The corner of the edge's smaller vertex first.
        small_first = incidences.forward[position]
        corners.append((np.where(small_first, tail, head), np.where(small_first, head, tail)))
    (a_small, a_large), (b_small, b_large) = corners
    _, labels = component_labels(3 * m, np.r_[a_small, a_large], np.r_[b_small, b_large])
    corner_faces = np.flatnonzero(usable)
    vertex = faces[corner_faces].ravel()
    label = labels[(3 * corner_faces[:, None] + np.arange(3)).ravel()]
    fans, _ = sorted_unique_counts(vertex * (labels.max() + 1) + label)
    owners, count = sorted_unique_counts(fans // (labels.max() + 1))
    return owners[count > 1]


def edge_problems(faces: np.ndarray) -> tuple[int, int]:
    """(winding conflicts, non-manifold edges): what reading a mesh checks, by one sort."""
    faces = np.asarray(faces)
    if len(faces) == 0:
        return 0, 0
    incidences = _incidences(faces, usable_faces(faces))
    first, second = _manifold_pairs(incidences)
    conflicts = int((incidences.forward[first] == incidences.forward[second]).sum())
    return conflicts, int((incidences.counts > 2).sum())


def topology(faces: np.ndarray) -> Topology:
    """Every count of the module's text for one mesh's faces."""
    faces = np.asarray(faces, dtype=np.int64)
    degenerate = (
        (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 2] == faces[:, 0])
    )
    usable = usable_faces(faces)
    incidences = _incidences(faces, usable)
    first, second = _manifold_pairs(incidences)
    conflicts = int((incidences.forward[first] == incidences.forward[second]).sum())
    orientable = True if conflicts == 0 else coherent_orientation(faces)[1]
    return Topology(
        degenerate_faces=int(degenerate.sum()),
        duplicate_faces=int((~usable & ~degenerate).sum()),
        boundary_edges=int((incidences.counts == 1).sum()),
        non_manifold_edges=int((incidences.counts > 2).sum()),
        non_manifold_vertices=len(_fan_owners(faces, usable, incidences)) if len(faces) else 0,
        inconsistent_edges=conflicts,
        orientable=orientable,
    )
