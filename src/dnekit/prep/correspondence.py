"""Re-meshing by correspondence: a donor's triangles carried onto a target surface.

The paper made new mesh representations of each tooth by taking the points and triangles of
every other tooth of its sample onto it through pairwise correspondence maps (Boyer et al.
2011). This module does the same with a simple, documented correspondence between two open
crowns:

1. each crown (a surface with the topology of a disk, its cervical margin the longest
   boundary loop) is mapped to the unit disk, its boundary on the circle by arc length.
   The default map spreads the surface's area evenly over the disk (a stretch-minimizing
   map: Tutte's embedding re-weighted by each vertex's L2 stretch, Yoshizawa, Belyaev &
   Seidel 2004), so that a donor's vertices land on the target as densely as they lie on
   the donor, also on tall cusps that a harmonic (conformal) map squeezes into a small
   part of the disk; the harmonic map (libigl) stays as ``method="harmonic"`` of
   `disk_map` and `crown_map`;
2. the donor's disk is turned, and mirrored for mirror-image teeth, to the rotation that
   best matches the two surfaces: the one whose correspondence leaves the smallest misfit
   after an orthogonal Procrustes fit (rotation or reflection, scale, translation) of the
   donor's vertices to the target points they land on (coarse and fine searches over
   turns read the target from a grid sampled once from its map; the last steps locate
   the points exactly);
3. every donor vertex is located in the target's disk and placed on the target surface by
   barycentric interpolation (libigl's point location); a donor vertex that falls just
   outside the target's polygonal disk goes to the nearest point of it.

The result has the donor's connectivity and vertex count, every vertex on the target
surface, and triangles as uneven as the correspondence makes them.
"""

from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ..errors import MeshError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_edges,
    connected_components,
    drop_unreferenced,
    edges,
    face_areas,
    face_cross_products,
    face_normals,
    longest_boundary_loop,
    unit_area_frame,
    vertex_face_sums,
)
from ..numerics.eigen import eigen_decomposition
from ..numerics.linear import solve_symmetric
from ..presets import check_choice

# The coarse search over rotations of the donor's disk, then a finer one around the best.
COARSE_STEP_DEGREES = 5.0
FINE_STEP_DEGREES = 0.25
# The searches read the target's surface from a grid of this many cells a side over the
# disk's square, located once (a cell is about the size of a triangle of a 10,000-face
# map): the coarse one over all turns, the fine one around each of the best FINE_SEARCHES
# coarse turns; then the misfit is computed exactly (point location) this many fine steps
# either side of the fine search's best.
GRID_CELLS = 128
FINE_SEARCHES = 2
EXACT_STEPS = 2
# The stretch-minimizing map: re-weightings tried, the least-stretched map kept. One
# re-weighting takes most of the stretch away (on the default study's molars the
# symmetric Hausdorff distance of the 30 transfers fell from at most 4.2 % of the diagonal
# with Tutte's weights to 1.0 %); more make the map anisotropic and fold more of the
# transferred triangles (8 in those 30 transfers with one, 50-57 with two to four).
STRETCH_ITERATIONS = 1
MAP_METHODS = ("stretch", "harmonic")
# Donor vertices used to score a rotation (evenly spaced in the donor's vertex order).
SCORING_VERTICES = 1500


@dataclass(frozen=True)
class Transfer:
    """A donor's triangulation carried onto a target.

    Attributes
    ----------
    mesh : the re-meshed target (donor faces, vertices on the target surface)
    angle_degrees, reflected : the turn (and mirror) of the donor's disk that was chosen
    misfit : the Procrustes misfit of that choice, 0 (perfect) .. 1
    n_folded_faces : transferred faces whose normal points against the target's surface
    n_snapped_vertices : interior donor vertices that fell outside the target's disk and were
        moved to its nearest point (the donor's rim always lands on the target's rim)
    """

    mesh: Mesh
    angle_degrees: float
    reflected: bool
    misfit: float
    n_folded_faces: int
    n_snapped_vertices: int
    n_injected_folds: int = 0


def _incident_faces(faces: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """(start, face) in CSR form: vertex v's faces are face[start[v]:start[v + 1]]."""
    corners = faces.reshape(-1)
    order = np.argsort(corners, kind="stable")
    start = np.zeros(n_vertices + 1, dtype=np.int64)
    np.cumsum(np.bincount(corners, minlength=n_vertices), out=start[1:])
    return start, order // 3


def inject_folds(
    uv: np.ndarray, faces: np.ndarray, count: int, seed: int, fixed: np.ndarray
) -> tuple[np.ndarray, int]:
    """The disk coordinates of a donor with `count` more of its triangles flipped, and how
    many were flipped.

    A fold is made by moving one vertex of the map (never a `fixed` one, the rim) to its
    mirror image across the far edge of one of its triangles, which turns that triangle over
    and may turn its neighbours round the vertex too; the triangles are then carried onto
    the target through the perturbed map, so their images on the surface are folded while
    the connectivity stays the donor's. Vertices are taken in a seeded random order, a moved
    vertex's neighbours are not moved (the folds stay apart and are counted exactly), and a
    move is kept only if it does not pass the count or leave the disk.
    """
    uv = np.array(uv, dtype=np.float64)
    if count <= 0:
        return uv, 0
    orientation = np.sign(_signed_areas(uv, faces).sum())
    start, incident = _incident_faces(faces, len(uv))
    blocked = np.asarray(fixed, dtype=bool).copy()
    rng = np.random.default_rng(seed)
    made = 0
    for vertex in rng.permutation(len(uv)):
        if made == count:
            break
        if blocked[vertex]:
            continue
        own = incident[start[vertex] : start[vertex + 1]]
        if len(own) == 0:
            continue
        triangle = faces[own[rng.integers(len(own))]]
        a, b = (uv[corner] for corner in triangle if corner != vertex)
        edge, offset = b - a, uv[vertex] - a
        # Products written out, not BLAS dots, whose last bits depend on the processor.
        along = (offset[0] * edge[0] + offset[1] * edge[1]) / (
            edge[0] * edge[0] + edge[1] * edge[1]
        )
        mirrored = a + 2 * along * edge - offset
        if mirrored[0] * mirrored[0] + mirrored[1] * mirrored[1] > 0.98**2:  # inside the rim
            continue
        before = int((orientation * _signed_areas(uv, faces[own]) <= 0).sum())
        saved = uv[vertex].copy()
        uv[vertex] = mirrored
        added = int((orientation * _signed_areas(uv, faces[own]) <= 0).sum()) - before
        if added <= 0 or made + added > count:
            uv[vertex] = saved
            continue
        made += added
        blocked[np.unique(faces[own])] = True
    return uv, made


def _compact(mesh: Mesh, role: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces with faces of zero area (they have no angles for the harmonic
    map) and then unreferenced vertices dropped, checked to be one open piece."""
    faces = mesh.faces[np.linalg.norm(face_cross_products(mesh.vertices, mesh.faces), axis=1) > 0]
    if len(faces) == 0:
        raise MeshError(f"the {role} mesh has no faces of non-zero area", mesh.path)
    vertices, faces, _ = drop_unreferenced(mesh.vertices, faces)
    n_components, _ = connected_components(faces, len(vertices))
    if n_components > 1:
        raise MeshError(
            f"correspondence re-meshing needs one connected surface; the {role} "
            f"mesh has {n_components} components",
            mesh.path,
        )
    if len(boundary_edges(faces)) == 0:
        raise MeshError(
            f"correspondence re-meshing needs an open crown with a boundary "
            f"(the cervical margin); the {role} mesh is a closed surface",
            mesh.path,
        )
    return vertices, faces


def _signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (uv[faces[:, k]] for k in range(3))
    return 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def _neighbour_matrix(faces: np.ndarray, n_vertices: int) -> sp.csr_matrix:
    """The mesh's adjacency as a CSR pattern (one entry per directed edge, sorted)."""
    pairs = edges(faces)
    adjacency = sp.csr_matrix(
        (
            np.ones(2 * len(pairs)),
            (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]),
        ),
        shape=(n_vertices, n_vertices),
    )
    adjacency.sort_indices()
    return adjacency


def _weighted_embedding(
    adjacency: sp.csr_matrix,
    neighbour_weights: np.ndarray,
    boundary: np.ndarray,
    circle: np.ndarray,
) -> np.ndarray:
    """Tutte's embedding with positive weights: every interior vertex at the weighted mean
    of its neighbours, the boundary fixed on the circle. With positive weights and a convex
    boundary no triangle folds (Tutte; Floater 1997), whatever the weights."""
    # Row i, sum_j a_ij w_j (x_i - x_j) = 0, is in y = w x the row of a symmetric matrix:
    # (sum_j a_ij w_j / w_i) y_i - sum_j a_ij y_j = 0, positive definite on the interior
    # (a symmetric M-matrix), which libigl solves with the same bits on every processor.
    n = adjacency.shape[0]
    symmetric = sp.diags((adjacency @ neighbour_weights) / neighbour_weights) - adjacency
    scaled = solve_symmetric(
        symmetric, np.zeros((n, 2)), boundary, neighbour_weights[boundary, None] * circle
    )
    uv = scaled / neighbour_weights[:, None]
    uv[boundary] = circle
    return uv


def _squared_stretch(vertices: np.ndarray, faces: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Each face's squared L2 stretch (Sander et al. 2001) of the map from the disk to the
    surface, with the disk scaled to the surface's area (1 where area and shape are kept)."""
    s, t = uv[faces, 0], uv[faces, 1]
    q = vertices[faces]
    twice_area = (s[:, 1] - s[:, 0]) * (t[:, 2] - t[:, 0]) - (s[:, 2] - s[:, 0]) * (
        t[:, 1] - t[:, 0]
    )
    along_s = np.einsum("fk,fkd->fd", t[:, [1, 2, 0]] - t[:, [2, 0, 1]], q) / twice_area[:, None]
    along_t = np.einsum("fk,fkd->fd", s[:, [2, 0, 1]] - s[:, [1, 2, 0]], q) / twice_area[:, None]
    squared = 0.5 * ((along_s**2).sum(axis=1) + (along_t**2).sum(axis=1))
    return squared * (0.5 * np.abs(twice_area).sum() / face_areas(vertices, faces).sum())


def _stretch_minimizing(vertices, faces, boundary, circle) -> np.ndarray:
    """Tutte's embedding re-weighted by the stretch at each vertex (Yoshizawa, Belyaev &
    Seidel 2004): a neighbour's weight is divided by its L2 stretch, which pulls vertices
    away from squeezed parts of the disk; the least-stretched map is kept."""
    n = len(vertices)
    adjacency = _neighbour_matrix(faces, n)
    areas = face_areas(vertices, faces)
    area_per_vertex = vertex_face_sums(faces, areas, n)
    divisor = np.ones(n)
    best_stretch, best_uv = np.inf, None
    for _ in range(STRETCH_ITERATIONS + 1):
        uv = _weighted_embedding(adjacency, 1.0 / divisor, boundary, circle)
        squared = _squared_stretch(vertices, faces, uv)
        stretch = float(np.sqrt((areas * squared).sum() / areas.sum()))
        if not stretch < best_stretch:
            break
        best_stretch, best_uv = stretch, uv
        divisor *= np.sqrt(vertex_face_sums(faces, areas * squared, n) / area_per_vertex)
    return best_uv


def disk_map(vertices: np.ndarray, faces: np.ndarray, method: str = "stretch") -> np.ndarray:
    """Map of a disk-like surface to the unit disk, (n, 2).

    The longest boundary loop goes to the unit circle (by arc length); other loops (small
    holes) stay free. ``stretch`` (the default) spreads the surface's area evenly over the
    disk and cannot fold a triangle; ``harmonic`` is libigl's cotangent-weighted map,
    which keeps angles and squeezes tall parts, with Tutte's uniform weights where it
    folds a triangle.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(4)
    >>> uv = disk_map(V, F)
    >>> bool(np.abs(np.linalg.norm(uv, axis=1)).max() <= 1 + 1e-12)
    True
    """
    import igl

    check_choice("disk map", method, MAP_METHODS)
    boundary = longest_boundary_loop(faces)
    circle = igl.map_vertices_to_circle(
        np.asfortranarray(vertices), np.ascontiguousarray(boundary, dtype=np.int32)
    )
    circle = np.ascontiguousarray(circle)
    if method == "stretch":
        return np.ascontiguousarray(_stretch_minimizing(vertices, faces, boundary, circle))
    uv = igl.harmonic(
        np.ascontiguousarray(vertices), np.ascontiguousarray(faces, np.int64), boundary, circle, 1
    )
    areas = _signed_areas(uv, faces)
    if not (np.all(areas > 0) or np.all(areas < 0)):
        uv = _weighted_embedding(
            _neighbour_matrix(faces, len(vertices)), np.ones(len(vertices)), boundary, circle
        )
    return np.ascontiguousarray(uv)


class _DiskLocator:
    """Point location in a target's disk map (libigl's AABB tree, built once)."""

    def __init__(self, uv: np.ndarray, faces: np.ndarray):
        import igl

        self.flat = np.ascontiguousarray(np.column_stack([uv, np.zeros(len(uv))]))
        self.faces = np.ascontiguousarray(faces, dtype=np.int64)
        self.tree = igl.AABB()
        self.tree.init(self.flat, self.faces)

    def __call__(self, points_uv: np.ndarray):
        """For each 2-D point: the face it lies in (or nearest to), its barycentric
        coordinates there, and whether it lay outside the disk."""
        import igl

        queries = np.ascontiguousarray(np.column_stack([points_uv, np.zeros(len(points_uv))]))
        squared, face, closest = self.tree.squared_distance(self.flat, self.faces, queries)
        corners = [np.ascontiguousarray(self.flat[self.faces[face, k]]) for k in range(3)]
        weights = igl.barycentric_coordinates(np.ascontiguousarray(closest), *corners)
        weights = np.clip(weights, 0.0, None)
        weights /= weights.sum(axis=1, keepdims=True)
        return face, weights, squared > 1e-24


@dataclass(frozen=True)
class CrownMap:
    """A crown prepared for transfers: its compacted surface, its disk map and its vertices
    in the unit-area frame; as a target also the point location in that map and the turn
    searches' grid, made when first used (a donor needs neither). Made once per specimen
    (`crown_map`) and used for every donor or target it meets."""

    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray
    unit: np.ndarray
    path: object = None

    @cached_property
    def locate(self) -> _DiskLocator:
        """Point location in the disk map."""
        return _DiskLocator(self.uv, self.faces)

    @cached_property
    def grid(self) -> np.ndarray:
        """The unit-frame surface under the nodes of a (GRID_CELLS + 1)^2 grid over the
        disk's square, for the turn searches."""
        axis = np.linspace(-1.0, 1.0, GRID_CELLS + 1)
        nodes = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
        face, weights, _ = self.locate(nodes)
        grid = np.einsum("ij,ijk->ik", weights, self.unit[self.faces[face]])
        return grid.reshape(GRID_CELLS + 1, GRID_CELLS + 1, 3)

    def surface_points(self, points_uv: np.ndarray, frame: np.ndarray | None = None):
        """The surface points (in `frame`, default the unit frame) under points of the disk,
        with the faces and barycentric weights that place them and whether they lay outside."""
        face, weights, outside = self.locate(points_uv)
        corners = (self.unit if frame is None else frame)[self.faces[face]]
        return np.einsum("ij,ijk->ik", weights, corners), face, outside

    def grid_points(self, points_uv: np.ndarray) -> np.ndarray:
        """The unit-frame surface under points of the disk, read bilinearly from the grid
        (clipped to its square)."""
        from ..kernels.transfer import grid_points

        points = np.ascontiguousarray(points_uv, dtype=np.float64)
        out = np.empty((len(points), 3))
        grid_points(self.grid, points, out)
        return out


def crown_map(mesh: Mesh, role: str = "target", method: str = "stretch") -> CrownMap:
    """Prepare a crown for `transfer` (see `CrownMap`); `role` names it in errors.

    Raises
    ------
    MeshError
        When the mesh is closed or has several components.
    """
    vertices, faces = _compact(mesh, role)
    uv = disk_map(vertices, faces, method)
    centre, scale = unit_area_frame(vertices, faces)
    return CrownMap(vertices, faces, uv, (vertices - centre) * scale, mesh.path)


def write_donor_map(path, mesh: Mesh) -> None:
    """The crown map `transfer` makes of `mesh` as a donor (the default map), written to an
    .npz whole or not at all, so that the re-meshing jobs of every specimen it is carried
    onto read it in place of making it again; where the mesh cannot be mapped (a closed
    surface, several pieces), the reason, which `read_donor_map` raises as the map would
    have."""
    import io

    from ..writing import write_atomically

    try:
        crown = crown_map(mesh, "donor")
        arrays = {
            "vertices": crown.vertices,
            "faces": crown.faces,
            "uv": crown.uv,
            "unit": crown.unit,
        }
    except MeshError as error:
        arrays = {"problem": np.array(error.problem)}
    arrays["path"] = np.array("" if mesh.path is None else str(mesh.path))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    write_atomically(Path(path), buffer.getvalue())


def read_donor_map(path) -> CrownMap:
    """The donor's crown map that `write_donor_map` wrote (the same bits as `crown_map` of
    the mesh it was made from).

    Raises
    ------
    MeshError
        The mesh's own reason where it could not be mapped, naming the mesh; a file that
        is not such a map, naming the file.
    """
    try:
        with np.load(path, allow_pickle=False) as stored:
            arrays = {name: stored[name] for name in stored.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise MeshError(f"not a readable donor map ({error})", path) from None
    mesh_path = str(arrays.get("path", "")) or None
    if "problem" in arrays:
        raise MeshError(str(arrays["problem"]), mesh_path)
    missing = [name for name in ("vertices", "faces", "uv", "unit") if name not in arrays]
    if missing:
        raise MeshError(f"not a donor map: no {', '.join(missing)}", path)
    return CrownMap(arrays["vertices"], arrays["faces"], arrays["uv"], arrays["unit"], mesh_path)


def _turned(uv: np.ndarray, degrees: float, reflected: bool) -> np.ndarray:
    return _turned_many(uv, [degrees], reflected)[0]


def _turned_many(uv: np.ndarray, degrees, reflected: bool) -> np.ndarray:
    """The disk points turned by each of `degrees` (and mirrored), as (turns, points, 2):
    each turn's sine and cosine taken by Python's math, one scalar each, so that every
    point is the same bits as when turned alone."""
    u = uv[:, 0]
    v = -uv[:, 1] if reflected else uv[:, 1]
    turns = [np.radians(angle) for angle in degrees]
    cos = np.array([math.cos(turn) for turn in turns])[:, None]
    sin = np.array([math.sin(turn) for turn in turns])[:, None]
    return np.stack([u * cos - v * sin, u * sin + v * cos], axis=-1)


def _misfit(source: np.ndarray, target: np.ndarray) -> float:
    """Orthogonal Procrustes misfit (rotation or reflection, scale, translation), 0..1."""
    return float(_misfits(source, target[None])[0])


def _misfits(source: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """`_misfit` of `source` against each of a stack of point sets (turns, points, 3)."""
    from ..kernels.transfer import misfit_sums

    x = source - source.mean(axis=0)
    targets = np.ascontiguousarray(targets, dtype=np.float64)
    grams = np.empty((len(targets), 3, 3))
    spreads = np.empty(len(targets))
    # The singular values of x^T y (y a target centred), the square roots of the
    # eigenvalues of its Gram matrix, by sums in a fixed order and a decomposition whose
    # bits do not depend on the processor (BLAS's and LAPACK's do: dnekit.numerics.eigen).
    misfit_sums(np.ascontiguousarray(x), targets, grams, spreads, np.empty(3 * len(x)))
    values, _ = eigen_decomposition(grams)
    singular = np.sqrt(np.maximum(values, 0.0)).sum(axis=1)
    return 1 - singular**2 / ((x * x).sum() * spreads)


def best_turn(donor: CrownMap, target: CrownMap) -> tuple[float, float, bool]:
    """The turn (and mirror) of the donor's disk with the least misfit: a coarse search on
    the target's grid, a fine one around the best coarse turns, and exact point location
    around the best fine ones. Returns (misfit, angle in degrees, reflected)."""
    sample = np.unique(
        np.linspace(0, len(donor.vertices) - 1, min(SCORING_VERTICES, len(donor.vertices))).astype(
            np.int64
        )
    )
    sample_uv, sample_unit = donor.uv[sample], donor.unit[sample]

    def coarse(degrees, reflected):
        """The misfit at each of `degrees`, the target's surface read from its grid."""
        turned = _turned_many(sample_uv, degrees, reflected)
        landed = target.grid_points(turned.reshape(-1, 2)).reshape(*turned.shape[:2], 3)
        return _misfits(sample_unit, landed)

    def exact(degrees, reflected):
        landed, _, _ = target.surface_points(_turned(sample_uv, degrees, reflected))
        return _misfit(sample_unit, landed)

    angles = np.arange(0.0, 360.0, COARSE_STEP_DEGREES)
    candidates = sorted(
        (float(value), float(angle), reflected)
        for reflected in (False, True)
        for value, angle in zip(coarse(angles, reflected), angles, strict=True)
    )
    # The best coarse turns that are local minima of their mirror's circle of turns.
    scores = {(angle, reflected): value for value, angle, reflected in candidates}
    step = COARSE_STEP_DEGREES
    minima = [
        (angle, reflected)
        for _, angle, reflected in candidates
        if scores[(angle, reflected)] <= scores[((angle - step) % 360, reflected)]
        and scores[(angle, reflected)] <= scores[((angle + step) % 360, reflected)]
    ]
    best = (np.inf, 0.0, False)
    for angle, reflected in minima[:FINE_SEARCHES]:
        fine = np.arange(angle - step, angle + step + FINE_STEP_DEGREES / 2, FINE_STEP_DEGREES)
        _, near = min(zip(coarse(fine, reflected).tolist(), fine, strict=True))
        final = near + FINE_STEP_DEGREES * np.arange(-EXACT_STEPS, EXACT_STEPS + 1)
        best = min([best] + [(exact(a, reflected), float(a % 360), reflected) for a in final])
    return best


def transfer(
    donor: Mesh | CrownMap,
    target: Mesh | CrownMap,
    folds: int = 0,
    seed: int = 0,
    turn: tuple[float, float, bool] | None = None,
) -> Transfer:
    """Carry the donor's triangulation onto the target's surface (see the module text).

    Either may be given as a `CrownMap` (from `crown_map`) to reuse its map across many
    transfers; a mesh is prepared with the default map. `folds` more of the donor's
    triangles are turned over in the map before they are carried (`inject_folds`, seeded by
    `seed`), to degrade the transfer by a known amount; `turn` is `best_turn`'s answer for
    this pair, to reuse it across such transfers.

    Raises
    ------
    MeshError
        When either mesh is closed or has several components.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(6); V[:, 2] = 0.2 * np.sin(3 * V[:, 0])
    >>> W, G = grid(5); W[:, 2] = 0.2 * np.sin(3 * W[:, 0])
    >>> moved = transfer(Mesh(W, G), Mesh(V, F))
    >>> moved.mesh.n_faces == len(G), moved.n_folded_faces
    (True, 0)
    """
    donor = donor if isinstance(donor, CrownMap) else crown_map(donor, "donor")
    target = target if isinstance(target, CrownMap) else crown_map(target, "target")
    misfit, angle, reflected = best_turn(donor, target) if turn is None else turn

    turned = _turned(donor.uv, angle, reflected)
    # The donor's rim lies on the circle, just outside the target's inscribed polygon:
    # only interior donor vertices that land outside are worth counting.
    on_rim = np.zeros(len(donor.vertices), dtype=bool)
    on_rim[boundary_edges(donor.faces).reshape(-1)] = True
    turned, injected = inject_folds(turned, donor.faces, folds, seed, on_rim)
    vertices, _, outside = target.surface_points(turned, frame=target.vertices)
    # Keep the target's winding: mirroring the disk, or disks of opposite orientation,
    # reverse the donor's triangles as they land.
    donor_orientation = np.sign(_signed_areas(turned, donor.faces).sum())
    target_orientation = np.sign(_signed_areas(target.uv, target.faces).sum())
    faces = donor.faces if donor_orientation == target_orientation else donor.faces[:, ::-1]
    faces = np.ascontiguousarray(faces)

    # A transferred face is folded when it faces against the target triangle under its
    # centre.
    under, _, _ = target.locate(turned[donor.faces].mean(axis=1))
    facing = (
        face_normals(vertices, faces) * face_normals(target.vertices, target.faces)[under]
    ).sum(axis=1)
    return Transfer(
        mesh=Mesh(vertices, faces, None, target.path),
        angle_degrees=angle,
        reflected=bool(reflected),
        misfit=misfit,
        n_folded_faces=int((facing < 0).sum()),
        n_snapped_vertices=int((outside & ~on_rim).sum()),
        n_injected_folds=injected,
    )
