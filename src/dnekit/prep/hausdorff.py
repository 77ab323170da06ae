"""The Hausdorff distance between two surfaces: sampled (a barycentric lattice on every face,
with exact point-to-triangle bounds) or MeshLab's."""

from __future__ import annotations

import numpy as np

from ..mesh.core import Mesh
from ..mesh.geometry import (
    edges,
)
from ..presets import (
    check_choice,
)
from .meshlab import meshset_of

HAUSDORFF_METHODS = ("sampled", "meshlab")

# Points per face for the sampled Hausdorff distance: the barycentric lattice of this order
# (3: the corners, two points on each edge and the centre, 10 points a face).
HAUSDORFF_LATTICE_ORDER = 3


def _lattice(order: int) -> tuple[np.ndarray, np.ndarray]:
    """The barycentric lattice (i, j, k) / order of a face other than its corners, as integer
    steps and as weights."""
    steps = np.array(
        [(i, j, order - i - j) for i in range(order + 1) for j in range(order + 1 - i)]
    )
    steps = steps[(steps > 0).sum(axis=1) >= 2]
    return steps, steps / order


def _lattice_points(mesh: Mesh, faces: np.ndarray, order: int) -> np.ndarray:
    """The lattice points other than the corners of the given faces, (faces, points, 3): every
    face's own, as its weights times its corners give them (a point on an edge that two faces
    share may differ in its last bits between them; both are samples)."""
    return np.einsum("lk,fkd->fld", _lattice(order)[1], mesh.vertices[mesh.faces[faces]])


class SampledSurface:
    """A surface ready for sampled Hausdorff distances (`hausdorff_distance`), made once
    where one mesh is compared with many (a specimen with each of its re-meshings).

    Its samples are its vertices and, on every face, the points of the barycentric lattice
    of order HAUSDORFF_LATTICE_ORDER. The largest squared distance from one surface's
    samples to another is the largest of libigl's exact distances (its AABB tree), asked
    only of the samples that can reach it: every sample first gets an upper bound
    (`dnekit.kernels.nearest`: the distance to a triangle found by walking from a
    neighbouring sample's), the samples with the largest bounds get their exact distances,
    and a sample whose bound lies below the largest exact distance found, by more than any
    rounding of the two could make up, cannot change it: the same number as from every
    sample's exact distance, bit for bit (tested), from a few hundred of them.
    """

    def __init__(self, mesh: Mesh):
        import igl

        from ..kernels.nearest import triangle_frames
        from ..mesh.geometry import connected_components

        self.mesh = mesh
        self.vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
        self.faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
        self.tree = igl.AABB()
        self.tree.init(self.vertices, self.faces)
        self.used = np.unique(self.faces)
        _, labels = connected_components(self.faces, len(self.vertices))
        self.roots = self.used[np.unique(labels[self.used], return_index=True)[1]]
        pairs = edges(self.faces)
        self.vertex_start, self.vertex_around = _csr(
            len(self.vertices), np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]
        )
        corners = self.faces.reshape(-1)
        self.rings = _csr(len(self.vertices), corners, np.repeat(np.arange(len(self.faces)), 3))
        self.frames = triangle_frames(self.vertices, self.faces)
        self.scale = float(np.abs(self.vertices[self.used]).max(initial=0.0))

    def exact_squared_distances(self, points: np.ndarray) -> np.ndarray:
        """libigl's squared distance from each point to this surface."""
        squared, _, _ = self.tree.squared_distance(
            self.vertices, self.faces, np.ascontiguousarray(points, dtype=np.float64)
        )
        return squared

    def largest_squared_distance_from(self, other: SampledSurface) -> float:
        """The largest squared distance from the other surface's samples to this one."""
        from ..kernels.nearest import lattice_bounds, vertex_bounds

        walk = (self.frames, self.faces, self.vertices, self.rings)
        # A face near each of the other's vertices: a root of each of its components from
        # the tree, every other vertex by a walk from the vertex it was reached from.
        root_faces = self.tree.squared_distance(
            self.vertices, self.faces, np.ascontiguousarray(other.vertices[other.roots])
        )[1].astype(np.int64)
        vertex_face = np.zeros(len(other.vertices), dtype=np.int64)
        vertex_bound = np.full(len(other.vertices), np.inf)
        vertex_bounds(
            other.vertices, other.roots, root_faces, other.vertex_start, other.vertex_around,
            *walk, vertex_face, vertex_bound,
        )  # fmt: skip
        steps, weights = _lattice(HAUSDORFF_LATTICE_ORDER)
        inner = np.flatnonzero((steps > 0).all(axis=1))
        on_edges = np.flatnonzero(~(steps > 0).all(axis=1))
        # Rounding of a bound or of libigl's distance stays far below this.
        slack = 1e-12 * max(self.scale, other.scale) ** 2
        largest = -np.inf
        asked = []

        def ask(candidates: list[tuple[np.ndarray, np.ndarray]], rough: bool) -> None:
            """Ask the samples of `candidates` ((bounds, what) pairs: what is -1 - vertex
            for a vertex, face * len(weights) + point for a face's point) exactly, largest
            bound first, until the bounds fall below the largest distance found (only the
            largest CANDIDATES_AT_ONCE where `rough`)."""
            nonlocal largest
            bounds = np.concatenate([b for b, _ in candidates])
            what = np.concatenate([w for _, w in candidates])
            keep = ~(bounds < largest - slack)  # a NaN bound is always asked
            bounds, what = np.where(np.isnan(bounds[keep]), np.inf, bounds[keep]), what[keep]
            order = np.argsort(-bounds, kind="stable")
            for begin in range(0, len(order), CANDIDATES_AT_ONCE):
                chunk = order[begin : begin + CANDIDATES_AT_ONCE]
                if bounds[chunk[0]] < largest - slack:
                    break
                picked = what[chunk]
                asked.append(picked)
                exact = self.exact_squared_distances(other.samples(picked))
                largest = max(largest, float(exact.max()))
                if rough:
                    break

        used_vertices = (vertex_bound[other.used], -1 - other.used)
        face_codes = np.arange(len(other.faces))[:, None] * len(weights)

        def face_points(columns: np.ndarray, floor: float) -> tuple[np.ndarray, np.ndarray]:
            bounds = np.full((len(other.faces), len(columns)), np.inf)
            lattice_bounds(
                other.vertices, other.faces, np.ascontiguousarray(weights[columns]),
                vertex_face, *walk, floor, bounds,
            )  # fmt: skip
            return bounds.reshape(-1), (face_codes + columns).reshape(-1)

        # Where the largest distance lies, roughly, in three stages: the vertices' largest
        # bounds asked exactly give a floor, under which the faces' inner points' walks may
        # stop; theirs raise it for the points on the edges (most of the samples); then
        # every sample whose bound reaches the floor, largest first.
        candidates = [used_vertices]
        ask(candidates, rough=True)
        for columns, last in ((inner, False), (on_edges, True)):
            candidates.append(face_points(columns, largest - slack))
            done = np.concatenate(asked)
            fresh = [~np.isin(w, done) for _, w in candidates]  # not asked yet
            candidates = [(b[k], w[k]) for (b, w), k in zip(candidates, fresh, strict=True)]
            ask(candidates, rough=not last)
        return largest

    def samples(self, what: np.ndarray) -> np.ndarray:
        """The samples named by `what` (-1 - vertex for a vertex, face * (points a face) +
        point for a point of a face's lattice, in `_lattice`'s order)."""
        vertex = what < 0
        face, point = np.divmod(what[~vertex], len(_lattice(HAUSDORFF_LATTICE_ORDER)[0]))
        on_faces = _lattice_points(self.mesh, face, HAUSDORFF_LATTICE_ORDER)
        return np.concatenate(
            [self.vertices[-1 - what[vertex]], on_faces[np.arange(len(face)), point]]
        )


# The samples asked exactly at a time, largest bound first.
CANDIDATES_AT_ONCE = 256


def _csr(n: int, first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each node's neighbours (second of the pairs whose first it is) in CSR form."""
    order = np.argsort(first, kind="stable")
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(first, minlength=n), out=start[1:])
    return start, np.ascontiguousarray(second[order], dtype=np.int64)


def hausdorff_distance(
    first: Mesh | SampledSurface, second: Mesh | SampledSurface, method: str = "sampled"
) -> float:
    """Symmetric Hausdorff distance between two surfaces, estimated from samples.

    ``sampled`` (the default): each surface sampled on a barycentric lattice (corners, two
    points on each edge, the centre of each face) and the largest of the samples' exact
    distances to the other surface (libigl's AABB tree), both ways, asked only of the
    samples that can reach it (`SampledSurface`); either surface may be given as a
    `SampledSurface`, to reuse its tree and neighbourhoods. ``meshlab``: MeshLab's filter
    (vertices, edges and about 10 random samples a face), three to four times slower; the
    two agree where the largest distance is at a vertex, as at a cusp that a coarser mesh
    cuts off (tested).
    """
    check_choice("Hausdorff method", method, HAUSDORFF_METHODS)
    if method == "sampled":
        first, second = (
            s if isinstance(s, SampledSurface) else SampledSurface(s) for s in (first, second)
        )
        largest = max(
            second.largest_squared_distance_from(first),
            first.largest_squared_distance_from(second),
        )
        return float(np.sqrt(largest))
    first, second = (s.mesh if isinstance(s, SampledSurface) else s for s in (first, second))
    import pymeshlab

    meshset = meshset_of(first)
    meshset.add_mesh(
        pymeshlab.Mesh(
            vertex_matrix=np.ascontiguousarray(second.vertices),
            face_matrix=np.ascontiguousarray(second.faces, np.int32),
        )
    )
    distances = []
    for sampled, target in ((0, 1), (1, 0)):
        samples = 10 * max(first.n_faces, second.n_faces)
        result = meshset.apply_filter(
            "get_hausdorff_distance",
            sampledmesh=sampled,
            targetmesh=target,
            samplevert=True,
            sampleedge=True,
            sampleface=True,
            samplenum=samples,
            maxdist=pymeshlab.PercentageValue(100),
        )
        distances.append(result["max"])
    return float(max(distances))
