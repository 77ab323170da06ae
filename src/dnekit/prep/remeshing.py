"""Re-meshing a surface: through a correspondence, MeshLab's isotropic remeshing, or
screened Poisson reconstruction from Poisson-disk samples."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_vertices,
    edges,
    face_areas,
)
from ..presets import (
    REMESH_METHODS,
    check_choice,
)
from .meshlab import PrepError, apply_filter, mesh_of, meshset_of


def remesh(
    mesh: Mesh,
    seed: int = 0,
    method: str = "isotropic",
    iterations: int = 6,
    donor: Mesh | None = None,
) -> Mesh:
    """A different triangulation of the same surface.

    ``correspondence``: the paper's method. The `donor` mesh's triangles are carried onto
    this surface through a correspondence between the two crowns (`dnekit.prep.correspondence`):
    the result has the donor's connectivity and every vertex on this surface. Both must be
    open, single-component surfaces. `seed` is not used (the method is deterministic);
    `dnekit.prep.correspondence.transfer` also returns the fit and the folded faces.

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
    meshset = meshset_of(start)
    apply_filter(
        meshset,
        mesh,
        "meshing_isotropic_explicit_remeshing",
        iterations=iterations,
        targetlen=pymeshlab.PureValue(target_length),
        featuredeg=180.0,
        checksurfdist=True,
        maxsurfdist=pymeshlab.PureValue(0.5 * target_length),
    )
    apply_filter(meshset, mesh, "meshing_remove_unreferenced_vertices")
    return mesh_of(meshset, mesh)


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

    from ..mesh.geometry import face_normals, vertex_normals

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
    apply_filter(
        meshset,
        mesh,
        "generate_surface_reconstruction_ball_pivoting",
        ballradius=pymeshlab.PureValue(1.2 * radius),
    )
    apply_filter(meshset, mesh, "meshing_repair_non_manifold_edges")
    apply_filter(
        meshset,
        mesh,
        "meshing_remove_connected_component_by_face_number",
        mincomponentsize=meshset.current_mesh().face_number() // 2,
    )
    apply_filter(meshset, mesh, "meshing_close_holes", maxholesize=50)
    apply_filter(meshset, mesh, "meshing_remove_unreferenced_vertices")
    result = mesh_of(meshset, mesh)
    if result.n_faces == 0:
        raise PrepError("ball pivoting reconstructed no surface", mesh.path)
    return result
