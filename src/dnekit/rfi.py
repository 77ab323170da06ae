"""Relief index: 3D surface area against the area of the occlusal (XY) projection.

The mesh is expected with its occlusal plane in XY and the crown pointing to +Z, as molaR
and MorphoTester expect; RFI is not invariant to rotation.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .errors import MeshError, ParameterError
from .geometry import face_cross_products
from .mesh import Mesh


@dataclass(frozen=True)
class RFIResult:
    """Boyer's (2008) relief index ln(sqrt(A3D) / sqrt(A2D)) and the plain ratio A3D / A2D
    (MorphoTester's "RFI")."""

    rfi: float
    ratio: float
    area_3d: float
    area_2d: float


def _projected_triangle_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = (vertices[faces[:, k], :2] for k in range(3))
    return 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                        - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


# With several threads the union is taken in pieces (GEOS releases the GIL), two per
# thread so that a slow piece does not leave a thread idle; small meshes stay whole.
MIN_PIECE_FACES = 1000


def projected_area(vertices: np.ndarray, faces: np.ndarray, threads: int = 1) -> float:
    """Exact area of the union of the triangles projected onto the XY plane.

    With `threads` > 1 the triangles are cut into pieces of consecutive faces in X order,
    the pieces are united in parallel threads, then their outlines are.

    Examples
    --------
    >>> from dnekit.shapes import grid
    >>> V, F = grid(4, size=2.0)
    >>> V[:, 2] = V[:, 0] ** 2          # a curved sheet still covers a 2 x 2 square
    >>> round(projected_area(V, F), 12)
    4.0
    """
    # Triangles seen edge-on cover no area and only slow the union down.
    corners = vertices[faces][_projected_triangle_areas(vertices, faces) > 0][:, :, :2]
    if len(corners) == 0:
        return 0.0
    # GEOS works best (and at all, near 1e150) on coordinates of order one: unite in a
    # centred frame of unit extent and scale the area back.
    centre = corners.reshape(-1, 2).mean(axis=0)
    extent = float(np.ptp(corners.reshape(-1, 2), axis=0).max())
    return _union_area((corners - centre) / extent, threads) * extent * extent


def _union_area(corners: np.ndarray, threads: int) -> float:
    import shapely

    n_pieces = min(2 * threads, len(corners) // MIN_PIECE_FACES) if threads > 1 else 1
    if n_pieces < 2:
        return float(shapely.union_all(shapely.polygons(corners)).area)
    order = np.argsort(corners[:, :, 0].mean(axis=1), kind="stable")

    def unite(piece):
        return shapely.union_all(shapely.polygons(corners[piece]))

    with ThreadPoolExecutor(threads) as pool:
        outlines = list(pool.map(unite, np.array_split(order, n_pieces)))
    return float(shapely.union_all(outlines).area)


def raster_projected_area(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The projected area as MorphoTester 1.1.1 measures it, by counting pixels.

    MorphoTester draws the projected triangles, outlined in the same colour, on a default
    matplotlib figure beside a red reference bar as tall as the mesh's Y extent plus one
    unit, and converts the count of non-white, non-red pixels to area with the bar's
    pixel length. The outlines make it overestimate by about 1.5 % on a 10,000-face molar;
    this emulation agrees with MorphoTester's published outline areas to within 1 %.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection
    from matplotlib.patches import Polygon

    x, y = vertices[:, 0], vertices[:, 1]
    left, right, bottom, top = x.min() - 0.5, x.max() + 0.5, y.min() - 0.5, y.max() + 0.5
    bar_length = y.max() - y.min() + 1
    figure = plt.figure()
    try:
        axes = figure.add_subplot(111)
        axes.add_patch(Polygon([[left, bottom], [left, top]], ec="r", fc="r"))
        axes.axis([left, right, bottom, top])
        axes.set_aspect(1)
        axes.axis("off")
        axes.add_collection(PolyCollection(vertices[faces][:, :, :2], facecolor="b",
                                           edgecolor="b"))
        figure.canvas.draw()
        pixels = np.asarray(figure.canvas.buffer_rgba()).reshape(-1, 4)
    finally:
        plt.close(figure)

    def count(colours):
        return sum(int((pixels == colour).all(axis=1).sum()) for colour in colours)

    red = count([(255, 0, 0, 255), (255, 127, 127, 255)])
    not_mesh = count([(255, 0, 0, 255), (255, 255, 255, 255), (255, 155, 155, 255),
                      (255, 188, 188, 255), (255, 230, 230, 255), (255, 205, 205, 255)])
    return (len(pixels) - not_mesh) * bar_length**2 / red**2


PROJECTIONS = ("exact", "raster")


def rfi(mesh: Mesh, projection: str = "exact", threads: int = 1) -> RFIResult:
    """Relief index of a mesh with its occlusal plane in XY.

    Parameters
    ----------
    mesh : Mesh
    projection : "exact" (area of the union of the projected triangles) or "raster"
        (MorphoTester's pixel count, see `raster_projected_area`).
    threads : int
        Threads sharing the exact union (see `projected_area`).

    Raises
    ------
    MeshError
        When the projection onto XY has no area (a mesh seen edge-on).
    """
    if projection not in PROJECTIONS:
        raise ParameterError(
            f"unknown projection {projection!r}; choose one of {', '.join(PROJECTIONS)}")
    # Areas are taken in a centred frame of unit extent and scaled back, so that meshes
    # in any unit (1e-100 .. 1e150) neither underflow nor overflow.
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    if not (np.isfinite(extent) and extent > 0):
        raise MeshError("the mesh has no extent (all vertices at one point)", mesh.path)
    vertices = (mesh.vertices - mesh.vertices.mean(axis=0)) / extent
    area_3d = 0.5 * float(np.linalg.norm(face_cross_products(vertices, mesh.faces),
                                         axis=1).sum())
    if not _projected_triangle_areas(vertices, mesh.faces).sum() > 0:
        raise MeshError("the projection onto the XY plane has no area: RFI needs the "
                        "occlusal plane in XY", mesh.path)
    area_3d *= extent * extent
    if projection == "exact":
        # projected_area takes its own unit frame.
        area_2d = projected_area(mesh.vertices, mesh.faces, threads)
    else:
        # MorphoTester's picture has margins and a scale bar in the file's own units.
        area_2d = raster_projected_area(mesh.vertices, mesh.faces)
    ratio = area_3d / area_2d
    return RFIResult(rfi=0.5 * math.log(ratio), ratio=ratio, area_3d=area_3d, area_2d=area_2d)
