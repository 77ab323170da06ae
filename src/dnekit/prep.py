"""Mesh preparation as morphologists do it: decimation, smoothing, noise and re-meshing.

Every operator is a pure function mesh -> new mesh, deterministic for a given seed. The
MeshLab filters run through pymeshlab; a filter that fails raises `PrepError` naming the
filter, the mesh and MeshLab's message.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .errors import MeshError, ParameterError
from .geometry import boundary_vertices, edges, face_areas, face_cross_products, unit_area_frame
from .linear import solve_symmetric
from .mesh import Mesh
from .presets import (
    DECIMATION_METHODS,
    NOISE_FRAMES,
    REMESH_METHODS,
    SMOOTHING_METHODS,
    STAGED_INTERMEDIATE_FACTOR,
    check_choice,
)


class PrepError(MeshError):
    """A MeshLab filter failed or gave an unusable result."""


def _meshlab(mesh: Mesh):
    import pymeshlab

    meshset = pymeshlab.MeshSet()
    meshset.add_mesh(
        pymeshlab.Mesh(
            vertex_matrix=np.ascontiguousarray(mesh.vertices),
            face_matrix=np.ascontiguousarray(mesh.faces, dtype=np.int32),
        )
    )
    return meshset


def _apply(meshset, mesh: Mesh, filter_name: str, **parameters) -> None:
    import pymeshlab

    try:
        meshset.apply_filter(filter_name, **parameters)
    except pymeshlab.PyMeshLabException as error:
        raise PrepError(f"MeshLab filter {filter_name} failed: {error}", mesh.path) from None


def _current(meshset, like: Mesh) -> Mesh:
    current = meshset.current_mesh()
    return Mesh(
        current.vertex_matrix().astype(np.float64),
        current.face_matrix().astype(np.int64),
        None,
        like.path,
    )


def decimate(
    mesh: Mesh, n_faces: int, method: str = "quadric", intermediate_factor: float | None = None
) -> Mesh:
    """Simplify a mesh to `n_faces` triangles.

    `quadric` is MeshLab's quadric edge collapse, preserving boundary, topology and
    normals, with optimal placement and planar simplification; `fast` is
    fast-simplification's quadric decimation; `staged` (for raw scans) is `fast` down to
    `intermediate_factor` times the target (default STAGED_INTERMEDIATE_FACTOR) and then
    `quadric` to the target, or `quadric` alone where the mesh is not that much larger.

    Examples
    --------
    >>> from dnekit.shapes import icosphere
    >>> decimate(Mesh(*icosphere(4)), 1000).n_faces
    1000
    """
    check_choice("decimation method", method, DECIMATION_METHODS)
    if not 4 <= n_faces < mesh.n_faces:
        raise ParameterError(
            f"{mesh.name}: target of {n_faces} faces must be at least 4 and "
            f"below the current {mesh.n_faces}"
        )
    if method == "staged":
        factor = STAGED_INTERMEDIATE_FACTOR if intermediate_factor is None else intermediate_factor
        if not (factor > 1 and math.isfinite(factor)):
            raise ParameterError(f"intermediate factor must be above 1, got {factor}")
        intermediate = int(round(factor * n_faces))
        if mesh.n_faces > intermediate:
            # The border kept as MeshLab's quadric keeps it (preserveboundary below).
            mesh = _fast_simplification(mesh, intermediate, preserve_border=True)
        return decimate(mesh, n_faces, "quadric") if mesh.n_faces > n_faces else mesh
    if method == "fast":
        return _fast_simplification(mesh, n_faces)
    meshset = _meshlab(mesh)
    _apply(
        meshset,
        mesh,
        "meshing_decimation_quadric_edge_collapse",
        targetfacenum=n_faces,
        preserveboundary=True,
        boundaryweight=1.0,
        preservenormal=True,
        preservetopology=True,
        optimalplacement=True,
        planarquadric=True,
        autoclean=True,
    )
    _apply(meshset, mesh, "meshing_remove_unreferenced_vertices")
    return _current(meshset, mesh)


def preparation_method(n_faces: int, staged_above_faces: int | None) -> str:
    """The decimation the workflow's prepare rule uses for a specimen of `n_faces` faces
    (config `prepare.staged_above_faces`; None: the quadric alone, as in the paper).

    Examples
    --------
    >>> preparation_method(2_000_000, 500_000), preparation_method(60_000, 500_000)
    ('staged', 'quadric')
    >>> preparation_method(2_000_000, None)
    'quadric'
    """
    if staged_above_faces is not None and n_faces > staged_above_faces:
        return "staged"
    return "quadric"


# fast-simplification's own default aggressiveness (lower is slower; bench_staged.py --agg
# measures whether it brings the staged decimation closer to the quadric's).
FAST_SIMPLIFICATION_AGG = 7.0


def _fast_simplification(
    mesh: Mesh, n_faces: int, preserve_border: bool = False, agg: float = FAST_SIMPLIFICATION_AGG
) -> Mesh:
    """fast-simplification's decimation, `agg` its aggressiveness."""
    import fast_simplification

    # fast-simplification works in float32: vertices are taken about their centre, so the
    # rounding is that of the mesh's size, not of its position.
    centre = (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0)) / 2
    vertices, faces = fast_simplification.simplify(
        (mesh.vertices - centre).astype(np.float32),
        mesh.faces.astype(np.int32),
        target_reduction=1 - n_faces / mesh.n_faces,
        preserve_border=preserve_border,
        agg=agg,
    )
    return Mesh(vertices.astype(np.float64) + centre, faces.astype(np.int64), None, mesh.path)


def smooth(
    mesh: Mesh,
    method: str = "hc_laplacian",
    iterations: int = 3,
    step: float | None = None,
    mu: float = -0.53,
) -> Mesh:
    """Smooth a mesh.

    Parameters
    ----------
    method :
        ``hc_laplacian``: MeshLab's HC Laplacian smoothing (the paper's MeshLab filter),
        applied `iterations` times.
        ``laplacian``: uniform-weight Laplacian, x <- x + step (mean of neighbours - x),
        step 0.6 by default, boundary vertices held fixed.
        ``laplacian_free_boundary``: the same with every vertex moving.
        ``cotangent_laplacian``: x <- x + step (cotangent-weighted mean of neighbours - x),
        boundary vertices held fixed.
        ``taubin``: MeshLab's Taubin lambda|mu smoothing (step is lambda, 0.5 by default).
        ``implicit_fairing``: implicit fairing exactly as MorphoTester 1.1.1 computes it:
        L[i, j] = cot alpha + cot beta over the edge's two opposite angles, L[i, i] = -sum,
        built once from the input; every vertex moves; each iteration solves
        (I - step L) x' = x (step 0.1 by default, one sparse LU factorization).
        ``implicit_fairing_normalized``: dnekit's earlier variant: the cotangent Laplacian
        normalized by its row sums, rebuilt each iteration, boundary held fixed.
        Which of these stands in for Avizo's proprietary "Smooth Surface" module is decided
        on evidence (docs/paper.md, "Avizo stand-in"); all of them are approximations of it.
    iterations : int
    """
    check_choice("smoothing method", method, SMOOTHING_METHODS)
    if iterations < 0:
        raise ParameterError(f"iterations must not be negative, got {iterations}")
    if step is not None and not (np.isfinite(step) and step > 0):
        raise ParameterError(f"the smoothing step must be a positive number, got {step}")
    if iterations == 0:
        return Mesh(mesh.vertices.copy(), mesh.faces.copy(), None, mesh.path)
    if method in ("laplacian", "laplacian_free_boundary", "cotangent_laplacian"):
        weights = (
            _cotangent_weights_of(mesh, mesh.vertices, method)
            if method == "cotangent_laplacian"
            else _adjacency(mesh)
        )
        fixed = method != "laplacian_free_boundary"
        return _explicit_laplacian(mesh, weights, iterations, 0.6 if step is None else step, fixed)
    if method == "implicit_fairing":
        return _implicit_fairing_morphotester(mesh, iterations, 0.1 if step is None else step)
    if method == "implicit_fairing_normalized":
        return _implicit_fairing_normalized(mesh, iterations, 0.1 if step is None else step)
    meshset = _meshlab(mesh)
    if method == "hc_laplacian":
        for _ in range(iterations):
            _apply(meshset, mesh, "apply_coord_hc_laplacian_smoothing")
    else:
        _apply(
            meshset,
            mesh,
            "apply_coord_taubin_smoothing",
            lambda_=0.5 if step is None else step,
            mu=mu,
            stepsmoothnum=iterations,
        )
    return _finite(
        Mesh(_current(meshset, mesh).vertices, mesh.faces.copy(), None, mesh.path), method
    )


def _finite(mesh: Mesh, method: str) -> Mesh:
    """The smoothed mesh, or an error when the operator diverged (a step too large)."""
    if not np.isfinite(mesh.vertices).all() or np.abs(mesh.vertices).max() > 1e30:
        raise PrepError(
            f"{method} smoothing diverged (coordinates became infinite or NaN): use a smaller step",
            mesh.path,
        )
    return mesh


def _adjacency(mesh: Mesh) -> sp.csr_matrix:
    """0/1 vertex adjacency: the weights of the uniform Laplacian."""
    pairs = edges(mesh.faces)
    n = mesh.n_vertices
    return sp.coo_matrix(
        (
            np.ones(2 * len(pairs)),
            (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]]),
        ),
        shape=(n, n),
    ).tocsr()


def _explicit_laplacian(
    mesh: Mesh, weights: sp.csr_matrix, iterations: int, step: float, fixed_boundary: bool
) -> Mesh:
    """x <- x + step (weighted mean of the neighbours - x), `iterations` times; the weights
    are taken once from the input mesh."""
    total = np.asarray(weights.sum(axis=1)).ravel()
    moving = total > 0
    if fixed_boundary:
        moving &= ~boundary_vertices(mesh.faces, mesh.n_vertices)
    mean_operator = sp.diags(np.where(moving, 1 / np.where(total != 0, total, 1), 0)) @ weights
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        vertices = np.where(
            moving[:, None], vertices + step * (mean_operator @ vertices - vertices), vertices
        )
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "Laplacian")


def cotangent_weights(vertices: np.ndarray, faces: np.ndarray) -> sp.csr_matrix:
    """Symmetric matrix of edge weights (cot alpha + cot beta) / 2."""
    n = len(vertices)
    rows, cols, values = [], [], []
    for k in range(3):
        i, j, o = faces[:, (k + 1) % 3], faces[:, (k + 2) % 3], faces[:, k]
        u, v = vertices[i] - vertices[o], vertices[j] - vertices[o]
        cot = (u * v).sum(1) / np.linalg.norm(np.cross(u, v), axis=1)
        rows += [i, j]
        cols += [j, i]
        values += [cot / 2, cot / 2]
    return sp.coo_matrix(
        (np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()


def _cotangent_weights_of(mesh: Mesh, vertices: np.ndarray, method: str) -> sp.csr_matrix:
    """`cotangent_weights`, or a clear error where a face of zero area (collinear corners,
    as raw scans have) leaves its angles' cotangents undefined."""
    flat = int((np.linalg.norm(face_cross_products(vertices, mesh.faces), axis=1) == 0).sum())
    if flat:
        raise PrepError(
            f"{method} needs every face to have an area (its cotangent weights); "
            f"{flat} faces have none: clean the mesh first (dnekit's cleaning "
            f"drops them)",
            mesh.path,
        )
    return cotangent_weights(vertices, mesh.faces)


def _implicit_fairing_morphotester(mesh: Mesh, iterations: int, step: float) -> Mesh:
    # MorphoTester adds, per face corner, the cotangents of both other corners' angles to
    # the two edges at that corner: an interior edge gets cot alpha + cot beta, unhalved.
    weights = 2 * _cotangent_weights_of(mesh, mesh.vertices, "implicit fairing")
    laplacian = weights - sp.diags(np.asarray(weights.sum(axis=1)).ravel())
    system = sp.eye(mesh.n_vertices) - step * laplacian
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        # Obtuse triangles give negative cotangents: not always positive definite.
        vertices = solve_symmetric(system, vertices, positive_definite=False)
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "implicit fairing")


def _implicit_fairing_normalized(mesh: Mesh, iterations: int, step: float) -> Mesh:
    n = mesh.n_vertices
    fixed = boundary_vertices(mesh.faces, n)
    vertices = mesh.vertices.copy()
    for _ in range(iterations):
        weights = _cotangent_weights_of(mesh, vertices, "implicit fairing")
        total = np.asarray(weights.sum(axis=1)).ravel()
        # A moving row, x_i - step (sum_j w_ij x_j / t_i - x_i) = x_old_i (t_i the row's
        # total weight, 1 where that is 0), times t_i: a symmetric system.
        total = np.where(total != 0, total, 1.0)
        system = sp.diags(total * (1 + step)) - step * weights
        vertices = solve_symmetric(
            system,
            total[:, None] * vertices,
            np.flatnonzero(fixed),
            vertices[fixed],
            positive_definite=False,
        )
    return _finite(Mesh(vertices, mesh.faces.copy(), None, mesh.path), "implicit fairing")


def add_uniform_noise(mesh: Mesh, amplitude: float, seed: int, frame: str = "unit_area") -> Mesh:
    """Add an independent U[-amplitude, amplitude] draw to x, y and z of every vertex.

    ``frame="unit_area"`` applies the noise where the mesh is centred at its vertex mean and
    scaled to total area 1 (the frame of ariaDNE's bandwidth) and maps the result back;
    ``frame="raw"`` uses the file's own units.

    Examples
    --------
    >>> from dnekit.shapes import grid
    >>> noisy = add_uniform_noise(Mesh(*grid(4)), 0.01, seed=1, frame="raw")
    >>> bool(np.abs(noisy.vertices - grid(4)[0]).max() <= 0.01)
    True
    """
    check_choice("noise frame", frame, NOISE_FRAMES)
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise ParameterError(f"noise amplitude must be a finite number >= 0, got {amplitude}")
    noise = np.random.default_rng(seed).uniform(-amplitude, amplitude, mesh.vertices.shape)
    if frame == "raw":
        return Mesh(mesh.vertices + noise, mesh.faces.copy(), None, mesh.path)
    centre, scale = unit_area_frame(mesh.vertices, mesh.faces)
    unit = (mesh.vertices - centre) * scale + noise
    return Mesh(unit / scale + centre, mesh.faces.copy(), None, mesh.path)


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

        from .geometry import connected_components
        from .kernels.nearest import triangle_frames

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
        from .kernels.nearest import lattice_bounds, vertex_bounds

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

    meshset = _meshlab(first)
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


def remesh(
    mesh: Mesh,
    seed: int = 0,
    method: str = "isotropic",
    iterations: int = 6,
    donor: Mesh | None = None,
) -> Mesh:
    """A different triangulation of the same surface.

    ``correspondence``: the paper's method. The `donor` mesh's triangles are carried onto
    this surface through a correspondence between the two crowns (`dnekit.correspondence`):
    the result has the donor's connectivity and every vertex on this surface. Both must be
    open, single-component surfaces. `seed` is not used (the method is deterministic);
    `dnekit.correspondence.transfer` also returns the fit and the folded faces.

    ``isotropic``: MeshLab's isotropic explicit remeshing, started from the mesh with its
    vertices moved by a seeded random perturbation of 2 % of the mean edge length, aiming
    at the edge length of equilateral triangles of the input's mean face area. Boundaries
    are kept (the remesher does not collapse boundary edges onto the interior).

    ``poisson``: seeded Poisson-disk samples of the surface (`poisson_disk_samples`) plus
    the input's boundary vertices, reconstructed by MeshLab's ball pivoting and cleaned to
    one manifold component (non-manifold edges removed, small holes closed).
    """
    import pymeshlab

    check_choice("remeshing method", method, REMESH_METHODS)
    if method == "correspondence":
        from .correspondence import transfer

        if donor is None:
            raise ParameterError("correspondence re-meshing needs a donor mesh")
        return transfer(donor, mesh).mesh
    if method == "poisson":
        return _poisson_remesh(mesh, seed)
    pairs = edges(mesh.faces)
    mean_edge = np.linalg.norm(
        mesh.vertices[pairs[:, 0]] - mesh.vertices[pairs[:, 1]], axis=1
    ).mean()
    jitter = np.random.default_rng(seed).uniform(
        -0.02 * mean_edge, 0.02 * mean_edge, mesh.vertices.shape
    )
    start = Mesh(mesh.vertices + jitter, mesh.faces, None, mesh.path)
    mean_area = face_areas(mesh.vertices, mesh.faces).mean()
    target_length = np.sqrt(4 * mean_area / np.sqrt(3))
    meshset = _meshlab(start)
    _apply(
        meshset,
        mesh,
        "meshing_isotropic_explicit_remeshing",
        iterations=iterations,
        targetlen=pymeshlab.PureValue(target_length),
        featuredeg=180.0,
        checksurfdist=True,
        maxsurfdist=pymeshlab.PureValue(0.5 * target_length),
    )
    _apply(meshset, mesh, "meshing_remove_unreferenced_vertices")
    return _current(meshset, mesh)


def poisson_disk_samples(mesh: Mesh, n_points: int, seed: int, oversampling: int = 10):
    """About `n_points` seeded Poisson-disk samples of the surface, with their face normals.

    MeshLab's own Poisson-disk filter draws from a random generator that it does not let
    us seed (two calls give different samples), so the sampling is done here: a seeded
    area-weighted Monte Carlo pool, thinned in seeded random order so that no two kept
    samples are closer than the disk radius. Pool points near the boundary are left out;
    the boundary vertices themselves are returned first, so that the rim is kept.

    Returns
    -------
    points, normals : (k, 3) arrays
    radius : float
    """
    from scipy.spatial import cKDTree

    from .geometry import face_normals, vertex_normals

    rng = np.random.default_rng(seed)
    areas = face_areas(mesh.vertices, mesh.faces)
    chosen_faces = rng.choice(len(areas), size=n_points * oversampling, p=areas / areas.sum())
    r1, r2 = rng.random((2, len(chosen_faces)))
    root = np.sqrt(r1)
    a, b, c = (mesh.vertices[mesh.faces[chosen_faces, k]] for k in range(3))
    pool = (1 - root)[:, None] * a + (root * (1 - r2))[:, None] * b + (root * r2)[:, None] * c
    # Random sequential packing fills about this share of the plane with such disks:
    # measured to give close to n_points samples on tooth meshes.
    radius = 0.76 * np.sqrt(areas.sum() / n_points)
    rim = np.flatnonzero(boundary_vertices(mesh.faces, mesh.n_vertices))
    tree = cKDTree(pool)
    blocked = np.zeros(len(pool), dtype=bool)
    for near in tree.query_ball_point(mesh.vertices[rim], 0.7 * radius):
        blocked[near] = True
    neighbours = tree.query_ball_point(pool, radius)
    kept = []
    for candidate in rng.permutation(len(pool)):
        if not blocked[candidate]:
            kept.append(candidate)
            blocked[neighbours[candidate]] = True
    kept = np.sort(np.asarray(kept, dtype=np.int64))
    points = np.vstack([mesh.vertices[rim], pool[kept]])
    normals = np.vstack(
        [
            vertex_normals(mesh.vertices, mesh.faces)[rim],
            face_normals(mesh.vertices, mesh.faces)[chosen_faces[kept]],
        ]
    )
    return points, normals, radius


def _poisson_remesh(mesh: Mesh, seed: int) -> Mesh:
    import pymeshlab

    points, normals, radius = poisson_disk_samples(mesh, mesh.n_vertices, seed)
    meshset = pymeshlab.MeshSet()
    meshset.add_mesh(pymeshlab.Mesh(vertex_matrix=points, v_normals_matrix=normals))
    _apply(
        meshset,
        mesh,
        "generate_surface_reconstruction_ball_pivoting",
        ballradius=pymeshlab.PureValue(1.2 * radius),
    )
    _apply(meshset, mesh, "meshing_repair_non_manifold_edges")
    _apply(
        meshset,
        mesh,
        "meshing_remove_connected_component_by_face_number",
        mincomponentsize=meshset.current_mesh().face_number() // 2,
    )
    _apply(meshset, mesh, "meshing_close_holes", maxholesize=50)
    _apply(meshset, mesh, "meshing_remove_unreferenced_vertices")
    result = _current(meshset, mesh)
    if result.n_faces == 0:
        raise PrepError("ball pivoting reconstructed no surface", mesh.path)
    return result


def molar_clean(mesh: Mesh) -> Mesh:
    """molaR's `molaR_Clean(cleanType = "Both")`: the faces of zero area removed, then the
    vertices no face uses, everything else in its order.

    Examples
    --------
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [9, 9, 9]])
    >>> cleaned = molar_clean(Mesh(V, np.array([[0, 1, 2], [0, 1, 3]])))
    >>> cleaned.faces.tolist(), len(cleaned.vertices)
    ([[0, 1, 2]], 3)
    """
    corners = mesh.vertices[mesh.faces]
    first, second = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    # molaR's face areas: half the root of the Gram determinant's absolute value.
    g11, g12, g22 = (first * first).sum(1), (first * second).sum(1), (second * second).sum(1)
    faces = mesh.faces[0.5 * np.sqrt(np.abs(g11 * g22 - g12 * g12)) != 0]
    used = np.zeros(mesh.n_vertices, dtype=bool)
    used[faces.ravel()] = True
    renumber = np.cumsum(used) - 1
    return Mesh(mesh.vertices[used], renumber[faces], None, mesh.path)


def orient_coherently(mesh: Mesh) -> tuple[Mesh, int]:
    """The mesh with every face wound like its neighbours across manifold edges
    (`dnekit.topology.coherent_orientation`), and how many faces were turned. Each sheet
    keeps the winding most of its faces had, so a mesh with a few flipped faces gets those
    few turned back, not the others.

    Raises
    ------
    MeshError
        When the surface is not orientable (a Möbius strip): no winding is consistent.

    Examples
    --------
    >>> from dnekit.shapes import grid
    >>> V, F = grid(3)
    >>> F[::3] = F[::3, ::-1]                  # every third face flipped
    >>> fixed, turned = orient_coherently(Mesh(V, F))
    >>> turned == len(F[::3]), bool((fixed.faces == grid(3)[1]).all())
    (True, True)
    """
    from .topology import NOT_ORIENTABLE, coherent_orientation

    turn, orientable = coherent_orientation(mesh.faces)
    if not orientable:
        raise MeshError(NOT_ORIENTABLE, mesh.path)
    faces = mesh.faces.copy()
    faces[turn] = faces[turn][:, ::-1]
    return Mesh(mesh.vertices.copy(), faces, None, mesh.path), int(turn.sum())
