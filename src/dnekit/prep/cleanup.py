"""molaR's clean (faces of zero area and unused vertices dropped) and a coherent winding."""

from __future__ import annotations

import numpy as np

from ..errors import MeshError
from ..mesh.core import Mesh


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
    (`dnekit.mesh.topology.coherent_orientation`), and how many faces were turned. Each sheet
    keeps the winding most of its faces had, so a mesh with a few flipped faces gets those
    few turned back, not the others.

    Raises
    ------
    MeshError
        When the surface is not orientable (a Möbius strip): no winding is consistent.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(3)
    >>> F[::3] = F[::3, ::-1]                  # every third face flipped
    >>> fixed, turned = orient_coherently(Mesh(V, F))
    >>> turned == len(F[::3]), bool((fixed.faces == grid(3)[1]).all())
    (True, True)
    """
    from ..mesh.topology import NOT_ORIENTABLE, coherent_orientation

    turn, orientable = coherent_orientation(mesh.faces)
    if not orientable:
        raise MeshError(NOT_ORIENTABLE, mesh.path)
    faces = mesh.faces.copy()
    faces[turn] = faces[turn][:, ::-1]
    return Mesh(mesh.vertices.copy(), faces, None, mesh.path), int(turn.sum())
