"""Relief index: 3D surface area against the area of the occlusal (XY) projection.

The mesh is expected with its occlusal plane in XY and the crown pointing to +Z, as molaR
and MorphoTester expect; RFI is not invariant to rotation.
"""

from __future__ import annotations

import math
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh
from ..mesh.geometry import (
    boundary_edges,
    edge_face_groups,
    face_cross_products,
)
from ..mesh.rvcg import vcg_area
from ..presets import check_choice
from .molar_footprint import (  # noqa: F401  (molaR's footprint, also reached from here)
    MOLAR_ALPHA,
    AlphaFootprint,
    alpha_hull_footprint,
    find_alpha,
)


@dataclass(frozen=True)
class RFIResult:
    """Boyer's (2008) relief index ln(sqrt(A3D) / sqrt(A2D)) and the plain ratio A3D / A2D
    (MorphoTester's "RFI", Ungar and Williamson's 2000 relief index).

    `alpha_adjustment_needed` is set for molaR's alpha-hull footprint only (None
    otherwise): True where molaR 6.0 warns that the 2D area is possibly over-estimated
    (where it stops, `rfi` raises `MolarStop`; see `alpha_hull_footprint`)."""

    rfi: float
    ratio: float
    area_3d: float
    area_2d: float
    alpha_adjustment_needed: bool | None = None
    alpha: float | None = None  # molaR's footprint's alpha (found, with `find_alpha`)


def _signed_projected_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each face's area in the XY projection, positive where it is wound counter-clockwise
    there (facing +Z)."""
    a, b, c = (vertices[faces[:, k], :2] for k in range(3))
    return 0.5 * (
        (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    )


def _projected_triangle_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return np.abs(_signed_projected_areas(vertices, faces))


# With several threads the union is taken in pieces (GEOS releases the GIL), two per
# thread so that a slow piece does not leave a thread idle; small meshes stay whole.
MIN_PIECE_FACES = 1000


def projected_area(
    vertices: np.ndarray, faces: np.ndarray, workers: int = 1, method: str = "outline"
) -> float:
    """Exact area of the union of the triangles projected onto the XY plane.

    Parameters
    ----------
    vertices, faces : the mesh
    workers : threads sharing the union of the triangles (method "triangles")
    method : "outline" (default) or "triangles"
        "triangles" unites every projected triangle (GEOS), in pieces of consecutive faces
        in X order when `workers` > 1. "outline" gives the same area from far less: the
        union's boundary lies on the projections of the edges where the projection folds
        or ends (`outline_edges`), so the plane is cut along those edges only and the cells
        that a triangle covers are added up; it falls back to "triangles" should GEOS fail
        on the cut.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(4, size=2.0)
    >>> V[:, 2] = V[:, 0] ** 2          # a curved sheet still covers a 2 x 2 square
    >>> round(projected_area(V, F), 12), round(projected_area(V, F, method="triangles"), 12)
    (4.0, 4.0)
    """
    check_choice("method", method, ("outline", "triangles"))
    signed = _signed_projected_areas(vertices, faces)
    # Triangles seen edge-on cover no area and only slow the union down.
    corners = vertices[faces][signed != 0][:, :, :2]
    if len(corners) == 0:
        return 0.0
    # GEOS works best (and at all, near 1e150) on coordinates of order one: work in a
    # centred frame of unit extent and scale the area back.
    centre = corners.reshape(-1, 2).mean(axis=0)
    extent = float(np.ptp(corners.reshape(-1, 2), axis=0).max())
    corners = (corners - centre) / extent
    if method == "outline":
        import shapely

        try:
            area = _outline_area(
                corners, outline_edges(faces, signed), vertices, centre, extent, faces
            )
            return area * extent * extent
        except shapely.errors.GEOSException:
            pass
    return _union_area(corners, workers) * extent * extent


def outline_edges(faces: np.ndarray, signed_areas: np.ndarray) -> np.ndarray:
    """The edges on which the boundary of the projected surface can lie, as (k, 2) vertex
    pairs: edges with one face of non-zero projected area (the mesh's boundary, or beside
    a face seen edge-on), with faces projected both ways round (a fold: the silhouette of
    an overhang), or with more than two faces.

    Across any other edge the two faces lie on either side of it in the projection, so it
    is interior to the projected surface.

    Examples
    --------
    >>> from dnekit.mesh.shapes import grid
    >>> V, F = grid(2)
    >>> len(outline_edges(F, _signed_projected_areas(V, F)))   # the square's 8 sides
    8
    """
    edges, owners, starts = edge_face_groups(faces, signed_areas != 0)
    if len(owners) == 0:
        return edges
    faces_per_edge = np.diff(np.append(starts, len(owners)))
    facing_up = np.add.reduceat((signed_areas[owners] > 0).astype(np.int64), starts)
    folded = (facing_up > 0) & (facing_up < faces_per_edge)
    return edges[(faces_per_edge == 1) | (faces_per_edge > 2) | folded]


def _outline_area(corners, edges, vertices, centre, extent, faces) -> float:
    """Area of the cells of the plane cut along the outline edges that some triangle covers
    (in the unit frame of `corners`)."""
    import shapely

    points = (vertices[:, :2] - centre) / extent
    cut = shapely.unary_union(shapely.linestrings(points[edges]))
    cells = shapely.get_parts(shapely.polygonize(shapely.get_parts(cut)))
    if len(cells) == 0:
        return 0.0
    # A point inside a cell lies in the surface's projection exactly when the whole cell
    # does: the union's boundary is made of outline edges only.
    inside = shapely.point_on_surface(cells)
    covered = _covered_by_boxes(corners, shapely.get_coordinates(inside))
    if covered is None:
        hits = shapely.STRtree(shapely.polygons(corners)).query(inside, predicate="intersects")[0]
        covered = np.zeros(len(cells), dtype=bool)
        covered[hits] = True
    return float(shapely.area(cells[covered]).sum())


def _covered_by_boxes(corners: np.ndarray, points: np.ndarray) -> np.ndarray | None:
    """Which points lie in some triangle (closed), each tested against the triangles that
    hold it in their bounding box (edges included: what an STRtree query tests before its
    predicate) by exact orientation signs, as GEOS decides, and by GEOS itself for the rare
    triangle whose corners are collinear in the unit frame or a coordinate near underflow;
    or None where there would be more than MAX_BOX_PAIRS_PER_TRIANGLE candidates a
    triangle. The points (one a cell: from one to a few thousand) are sorted by x and each
    triangle finds its range of them by binary search: far cheaper than building a tree of
    millions of triangles; the compiled walk over the candidates stores none of them."""
    import shapely

    from ..kernels.footprint import cover_cells

    by_x = np.argsort(points[:, 0], kind="stable")
    x = points[by_x, 0]
    first = np.searchsorted(x, corners[:, :, 0].min(axis=1), side="left")
    counts = np.searchsorted(x, corners[:, :, 0].max(axis=1), side="right") - first
    if int(counts.sum()) > MAX_BOX_PAIRS_PER_TRIANGLE * len(corners):
        return None
    covered = np.zeros(len(points), dtype=bool)
    corners = np.ascontiguousarray(corners, dtype=np.float64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    undecided = cover_cells(corners, points, by_x, first, counts, covered)
    triangle, cell = undecided[~covered[undecided[:, 1]]].T
    if len(cell):
        hits = shapely.intersects(shapely.polygons(corners[triangle]), shapely.points(points[cell]))
        covered[cell[hits]] = True
    return covered


# Above this many (triangle, point) candidates a triangle, on average, building an STRtree
# of the triangles is the cheaper search (many cells spread over the footprint: a much
# folded surface; measured in docs/performance.md).
MAX_BOX_PAIRS_PER_TRIANGLE = 64


def _union_area(corners: np.ndarray, workers: int) -> float:
    import shapely

    n_pieces = min(2 * workers, len(corners) // MIN_PIECE_FACES) if workers > 1 else 1
    if n_pieces < 2:
        return float(shapely.union_all(shapely.polygons(corners)).area)
    order = np.argsort(corners[:, :, 0].mean(axis=1), kind="stable")

    def unite(piece):
        return shapely.union_all(shapely.polygons(corners[piece]))

    with ThreadPoolExecutor(workers) as pool:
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
        axes.add_collection(PolyCollection(vertices[faces][:, :, :2], facecolor="b", edgecolor="b"))
        figure.canvas.draw()
        pixels = np.asarray(figure.canvas.buffer_rgba()).reshape(-1, 4)
    finally:
        plt.close(figure)

    def count(colours):
        return sum(int((pixels == colour).all(axis=1).sum()) for colour in colours)

    red = count([(255, 0, 0, 255), (255, 127, 127, 255)])
    not_mesh = count(
        [
            (255, 0, 0, 255),
            (255, 255, 255, 255),
            (255, 155, 155, 255),
            (255, 188, 188, 255),
            (255, 230, 230, 255),
            (255, 205, 205, 255),
        ]
    )
    return (len(pixels) - not_mesh) * bar_length**2 / red**2


def doolkit_footprint(vertices: np.ndarray, method: str = "concave") -> float:
    """doolkit 1.42's `area2d()`: the area of a hull of the vertices' XY projection.

    The projected vertices, each position once (R's duplicated() on the rows, first kept);
    "concave": moved to start at 0 in X and Y, rounded as R hands them to JavaScript
    (`dnekit.metrics.polygons.jsonlite_rounded`, 4 decimals) and traced by concaveman with its
    defaults (`dnekit.metrics.concave_hull.concave_hull`), the area that of the rounded polygon;
    "convex": grDevices' chull of the positions as read, its exact area. doolkit draws the
    concave hull on Linux and the convex one on macOS.

    Examples
    --------
    >>> notched = np.array([[0.0, 0, 0], [4, 0, 0], [4, 2, 0], [3, 2, 0], [1.5, 1.5, 0],
    ...                     [1, 2, 0], [0, 2, 0]])
    >>> doolkit_footprint(notched, "concave"), doolkit_footprint(notched, "convex")
    (7.5, 8.0)
    """
    from .concave_hull import concave_hull
    from .polygons import convex_hull_order, jsonlite_rounded, polygon_area

    check_choice("footprint", method, DOOLKIT_FOOTPRINTS)
    points = np.asarray(vertices, dtype=np.float64)[:, :2]
    _, first = np.unique(points, axis=0, return_index=True)
    points = points[np.sort(first)]
    if method == "convex":
        corners = convex_hull_order(points)
        return polygon_area(points[np.concatenate([corners, corners[:1]])])
    moved = jsonlite_rounded(points - points.min(axis=0))
    return polygon_area(moved[concave_hull(moved)])


DOOLKIT_FOOTPRINTS = ("concave", "convex")
PROJECTIONS = ("exact", "raster", "alpha_hull", "concave_hull", "convex_hull")


def _doolkit_areas(mesh: Mesh, projection: str) -> tuple[float, float]:
    """doolkit's 3D area (Rvcg's, single precision) and footprint (its concave or convex
    hull), both in the file's own units (its rounding to 4 decimals included)."""
    from ..mesh.rvcg import vcg_area

    with np.errstate(over="ignore", invalid="ignore"):
        area_3d = vcg_area(mesh.vertices, mesh.faces)
    if not np.isfinite(area_3d):
        raise MeshError(
            "the 3D area overflows single precision, in which doolkit (Rvcg) computes "
            "it: rescale the mesh (to mm, say)",
            mesh.path,
        )
    area_2d = doolkit_footprint(mesh.vertices, projection.removesuffix("_hull"))
    if not area_2d > 0:
        raise MeshError(
            f"doolkit's {projection.replace('_', ' ')} of the XY projection has no "
            "area (every vertex on one line, or within 1e-4 of one in the file's "
            "units, which doolkit's concave hull rounds to)",
            mesh.path,
        )
    return area_3d, area_2d


class MolarStop(MeshError):
    """Where molaR 6.0's RFI stops on a mesh (its reason in the message and `reason`)."""

    def __init__(self, message: str, path=None, reason: str = ""):
        super().__init__(message, path)
        self.reason = reason


def _alpha_hull_result(mesh: Mesh, alpha: float, find: bool) -> RFIResult:
    """RFI as molaR 6.0's `RFI()` gives it: its alpha (searched with `find`), its footprint
    (the alpha hull's fan), Rvcg's 3D area and log(sqrt(A3D) / sqrt(A2D)); MolarStop where
    molaR stops."""
    if find:
        try:
            alpha = find_alpha(mesh.vertices, alpha)
        except MeshError as error:
            warnings.warn(f"{mesh.name}: {error}; RFI with alpha {alpha}", stacklevel=3)
    footprint = alpha_hull_footprint(mesh.vertices, alpha)
    if footprint.n_dropped_distinct:
        warnings.warn(
            f"{mesh.name}: molaR's duplicate test left "
            f"{footprint.n_dropped_distinct} vertices out of the alpha hull "
            "although no other vertex lies at their XY position (their x "
            "and their y each occur in other vertices, as on a symmetric "
            "mesh); so does molaR, and the footprint may be wrong",
            stacklevel=3,  # the caller of rfi()
        )
    if footprint.n_left_out:
        warnings.warn(
            f"{mesh.name}: {footprint.n_left_out} points of molaR's footprint lie within "
            "1e-13 of another in XY (a vertex over molaR's added origin, say): dnekit leaves "
            "them out of the triangulation, molaR's S-hull triangulates them in single "
            "precision, and the two may differ there",
            stacklevel=3,
        )
    if footprint.stops:
        advice = (
            "" if find else "; --find-alpha searches an alpha that passes, as molaR's findAlpha"
        )
        raise MolarStop(
            f"molaR's RFI stops at alpha {alpha}: {footprint.reason}{advice}; dnekit's exact "
            "footprint measures any open crown (--preset exact; in dnekit metrics, "
            "--rfi-preset exact)",
            mesh.path,
            footprint.reason,
        )
    area_3d = vcg_area(mesh.vertices, mesh.faces)
    return RFIResult(
        rfi=math.log(math.sqrt(area_3d) / math.sqrt(footprint.area)),
        ratio=area_3d / footprint.area,
        area_3d=area_3d,
        area_2d=footprint.area,
        alpha_adjustment_needed=footprint.over_estimated,
        alpha=alpha,
    )


def rfi(
    mesh: Mesh,
    projection: str = "exact",
    workers: int = 1,
    alpha: float = MOLAR_ALPHA,
    find: bool = False,
) -> RFIResult:
    """Relief index of a mesh with its occlusal plane in XY.

    Parameters
    ----------
    mesh : Mesh
    projection : "exact" (area of the union of the projected triangles), "raster"
        (MorphoTester's pixel count, see `raster_projected_area`), "alpha_hull" (molaR
        6.0's footprint, see `alpha_hull_footprint`), "concave_hull" or "convex_hull"
        (doolkit 1.42's, see `doolkit_footprint`).
    workers : int
        Threads sharing the exact union (see `projected_area`).
    alpha : float
        The alpha of molaR's alpha hull (its scaled frame), for "alpha_hull".
    find : bool
        For "alpha_hull": search the alpha as molaR's `RFI(findAlpha = TRUE)` does from
        `alpha` (`find_alpha`); where that search fails, `alpha` itself, with a warning, as
        molaR.

    Raises
    ------
    MeshError
        When the mesh is closed (a crown surface has a cervical margin, and the footprint
        of a closed surface counts its underside) or its projection onto XY has no area (a
        mesh seen edge-on).
    MolarStop
        For "alpha_hull", where molaR 6.0's RFI stops, with its reason ("alpha adjustment
        required", or an error of alphahull or of molaR's own tests).
    """
    check_choice("projection", projection, PROJECTIONS)
    if len(boundary_edges(mesh.faces)) == 0:
        raise MeshError(
            "the mesh is a closed surface: RFI compares an open crown surface "
            "with its occlusal footprint (remove the part below the cervix)",
            mesh.path,
        )
    if not (np.isfinite(alpha) and alpha > 0):
        raise ParameterError(f"alpha must be a positive number, got {alpha}")
    # Areas are taken in a centred frame of unit extent and scaled back, so that meshes
    # in any unit (1e-100 .. 1e150) neither underflow nor overflow.
    extent = float(np.ptp(mesh.vertices, axis=0).max())
    if not (np.isfinite(extent) and extent > 0):
        raise MeshError("the mesh has no extent (all vertices at one point)", mesh.path)
    vertices = (mesh.vertices - mesh.vertices.mean(axis=0)) / extent
    if not _projected_triangle_areas(vertices, mesh.faces).sum() > 0:
        raise MeshError(
            "the projection onto the XY plane has no area: RFI needs the occlusal plane in XY",
            mesh.path,
        )
    if projection == "alpha_hull":  # molaR's own 3D area (Rvcg's), and its stop
        return _alpha_hull_result(mesh, alpha, find)
    if projection in ("concave_hull", "convex_hull"):  # doolkit's own areas
        area_3d, area_2d = _doolkit_areas(mesh, projection)
        return _result(area_3d, area_2d)
    cross = face_cross_products(vertices, mesh.faces)
    area_3d = 0.5 * float(np.linalg.norm(cross, axis=1).sum()) * (extent * extent)
    if projection == "exact":
        # projected_area takes its own unit frame.
        area_2d = projected_area(mesh.vertices, mesh.faces, workers)
    else:
        # MorphoTester's picture has margins and a scale bar in the file's own units.
        area_2d = raster_projected_area(mesh.vertices, mesh.faces)
    return _result(area_3d, area_2d)


def _result(area_3d: float, area_2d: float) -> RFIResult:
    ratio = area_3d / area_2d
    return RFIResult(rfi=0.5 * math.log(ratio), ratio=ratio, area_3d=area_3d, area_2d=area_2d)
