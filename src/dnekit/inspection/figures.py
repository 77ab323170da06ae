"""The figures molaR 6.0 draws for papers, from dnekit's own numbers (`dnekit plot`):

- ``dne-densities`` (molaR's `DNEDensities`): the densities of log face energy density
  (or log face area) of the convex and of the concave faces, each a Gaussian kernel density
  with R's default bandwidth (`bw.nrd0`) over R's default grid (512 points, 3 bandwidths
  past the data), evaluated exactly rather than by R's binned approximation;
- ``dne-bar`` (`DNEbar`): convex and concave DNE stacked, one bar a specimen;
- ``dne-pie`` (`DNEpie`): one specimen's convex and concave share of DNE or of area;
- ``footprint`` (`Check2D`): molaR's RFI footprint, the fan of triangles from the centroid
  to the alpha hull's arcs, over the flattened vertices;
- ``opc-bins`` (`OPCbinareas`): the area of each OPC direction bin's counted patches, as a
  bar (sorted, largest first, as molaR) or a pie chart.

Each `*_data` function returns the numbers a figure draws (what the tests compare with
molaR's); `draw` writes PNG, SVG or PDF with the same bytes for the same input.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MeshError, ParameterError
from ..mesh.core import Mesh

KINDS = ("dne-densities", "dne-bar", "dne-pie", "footprint", "opc-bins")
FORMATS = (".png", ".svg", ".pdf")
# molaR's colours: its convex and concave defaults, and OPC's eight bins (hsv 10..290).
CONVEX, CONCAVE = "hotpink", "deepskyblue"


@dataclass(frozen=True, eq=False)
class Density:
    """A kernel density: its grid, values, bandwidth and the number of values given (`n`,
    R's: non-finite ones included, which the density leaves out and so integrates to the
    finite ones' share, as R's `density` does)."""

    x: np.ndarray
    y: np.ndarray
    bandwidth: float
    n: int


def bw_nrd0(values: np.ndarray) -> float:
    """R's `bw.nrd0`: 0.9 min(sd, IQR / 1.34) n^-1/5 (the sd, or |x1|, or 1 where that is 0).

    Examples
    --------
    >>> round(bw_nrd0(np.arange(10.0)), 12)   # R: bw.nrd0(0:9) = 1.71928640469228
    1.719286404692
    """
    from ..numerics.rstats import r_quantile

    n = len(values)
    if n < 2:
        raise ParameterError("a density needs at least two values")
    spread = float(np.std(values, ddof=1))
    quartiles = r_quantile(values, 0.75) - r_quantile(values, 0.25)
    low = min(spread, quartiles / 1.34)
    if not low > 0:
        low = spread or abs(float(values[0])) or 1.0
    return 0.9 * low * n**-0.2


def kernel_density(values: np.ndarray, points: int = 512) -> Density:
    """A Gaussian kernel density of `values` on R's grid: `points` from min - 3 bw to max +
    3 bw. As R's `density`, non-finite values are left out of the density, which then
    integrates to the share of finite ones."""
    values = np.asarray(values, dtype=np.float64)
    given = len(values)
    values = values[np.isfinite(values)]
    bandwidth = bw_nrd0(values)
    x = np.linspace(values.min() - 3 * bandwidth, values.max() + 3 * bandwidth, points)
    y = np.zeros(points)
    for start in range(0, len(values), 4096):  # bounded memory on a large mesh
        chunk = values[start : start + 4096]
        y += np.exp(-0.5 * ((x[:, None] - chunk[None, :]) / bandwidth) ** 2).sum(axis=1)
    y /= given * bandwidth * np.sqrt(2 * np.pi)
    return Density(x, y, bandwidth, given)


def dne_density_data(mesh: Mesh, of: str = "dne") -> dict[str, Density]:
    """`DNEDensities`: the log energy densities (of="dne") or log areas (of="area") of the
    convex and the concave faces (kappa above or below 0), on `mesh` as given (read it as
    Rvcg does first for molaR's numbers), in the units molaR's `DNE()` leaves them in its
    Face_Values: densities times its centroid size / 100, areas times 100 / that size.
    Faces DNE leaves out (boundary, outliers) have the energy 0, whose log the density
    leaves out, as molaR's does."""
    from ..mesh.geometry import molar_centroid_size
    from ..metrics.dne import dne

    if of not in ("dne", "area"):
        raise ParameterError(f"a DNE density is of 'dne' or 'area', got {of!r}")
    result = dne(mesh, preset="molar")
    size = molar_centroid_size(mesh.vertices)
    values = result.energy * (size / 100) if of == "dne" else result.area * (100 / size)
    parts = {"convex": result.kappa > 0, "concave": result.kappa < 0}
    densities = {}
    with np.errstate(divide="ignore"):
        for name, chosen in parts.items():
            logs = np.log(values[chosen])
            if np.isfinite(logs).sum() < 2:
                raise MeshError(f"fewer than two {name} faces: no density to draw", mesh.path)
            densities[name] = kernel_density(logs)
    return densities


def dne_parts(mesh: Mesh) -> dict[str, float]:
    """molaR's convex and concave DNE and areas of one mesh (`DNEbar`, `DNEpie`): the areas
    of every face with kappa above 0 and of every other face, boundary and outliers
    included (molaR's Convex_Area and Concave_Area)."""
    from ..metrics.dne import dne

    result = dne(mesh, preset="molar")
    return {
        "convex_dne": result.convex,
        "concave_dne": result.concave,
        "convex_area": float(result.area[result.kappa > 0].sum()),
        "concave_area": float(result.area[~(result.kappa > 0)].sum()),
    }


def footprint_data(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """`Check2D`: molaR's footprint triangles (k, 3, 2), each the centroid and an arc's two
    ends, and the flattened vertices (n, 2), centred as molaR centres them. Where molaR's
    RFI stops there is no footprint to check (molaR's Check2D draws an RFI's result): a
    MeshError with molaR's reason."""
    from ..errors import MeshError
    from ..metrics.molar_footprint import alpha_hull_footprint

    footprint = alpha_hull_footprint(mesh.vertices)
    if footprint.stops:
        raise MeshError(
            f"molaR's RFI stops ({footprint.reason}): it has no footprint to draw", mesh.path
        )
    flat = mesh.vertices[:, :2] - mesh.vertices[:, :2].mean(axis=0)
    ends = footprint.arcs
    corners = np.where(ends[..., None] >= 0, flat[np.maximum(ends, 0)], 0.0)
    triangles = np.concatenate([np.zeros((len(ends), 1, 2)), corners], axis=1)
    return triangles, flat


def check_output(path) -> Path:
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise ParameterError(
            f"a figure is written as {', '.join(FORMATS)}, not {path.suffix!r}", path
        )
    return path


def draw_densities(densities: dict[str, Density], path, of: str = "dne", title: str = ""):
    figure, axis = _figure()
    for name, colour, alpha in (("convex", CONVEX, 0.9), ("concave", CONCAVE, 0.6)):
        d = densities[name]
        axis.fill(d.x, d.y, color=colour, alpha=alpha, label=f"{name} ({d.n} faces)")
        axis.plot(d.x, d.y, color="black", linewidth=0.6)
    axis.set_xlabel("log(DNE face density)" if of == "dne" else "log(face area)")
    axis.set_ylabel("density")
    axis.legend(fontsize=7)
    return _save(figure, axis, path, title)


def draw_dne_bar(names: list[str], parts: list[dict], path, title: str = ""):
    figure, axis = _figure()
    place = np.arange(len(names))
    convex = [p["convex_dne"] for p in parts]
    concave = [p["concave_dne"] for p in parts]
    axis.bar(place, convex, color=CONVEX, label="convex DNE")
    axis.bar(place, concave, bottom=convex, color=CONCAVE, label="concave DNE")
    axis.set_xticks(place, names, rotation=45 if len(names) > 4 else 0, ha="right", fontsize=7)
    axis.set_ylabel("DNE")
    axis.legend(fontsize=7)
    return _save(figure, axis, path, title)


def draw_pie(labels: list[str], values: list[float], colours: list, path, title: str = ""):
    figure, axis = _figure()
    total = sum(values)
    shown = [f"{label} {round(100 * v / total)}%" for label, v in zip(labels, values, strict=True)]
    axis.pie(values, labels=shown, colors=colours, counterclock=False, startangle=90,
             wedgeprops={"linewidth": 0.5, "edgecolor": "white"})  # fmt: skip
    axis.set_aspect("equal")
    return _save(figure, axis, path, title)


def draw_footprint(triangles: np.ndarray, flat: np.ndarray, path, title: str = ""):
    from matplotlib.collections import PolyCollection

    figure, axis = _figure()
    axis.add_collection(PolyCollection(triangles, facecolor=(1, 0, 0, 0.35),
                                       edgecolor=(1, 0, 0, 0.9), linewidth=0.4))  # fmt: skip
    axis.scatter(flat[:, 0], flat[:, 1], s=0.3, color="black", linewidths=0)
    axis.set_aspect("equal")
    axis.autoscale_view()
    axis.set_xlabel("x (centred)")
    axis.set_ylabel("y (centred)")
    return _save(figure, axis, path, title)


def opc_bin_colours() -> list:
    """molaR's OPC bin colours: hsv(h = 10, 50, ..., 290 degrees, s = 0.9, v = 0.85)."""
    from matplotlib.colors import hsv_to_rgb

    return [tuple(hsv_to_rgb((h / 360, 0.9, 0.85))) for h in range(10, 330, 40)]


def draw_opc_bins(areas: dict[int, float], path, pie: bool = False, title: str = ""):
    order = sorted(areas, key=lambda b: -areas[b])  # molaR sorts them, largest first
    colours = [opc_bin_colours()[b - 1] for b in order]
    if pie:
        return draw_pie([f"Bin-{b}" for b in order], [areas[b] for b in order], colours, path,
                        title)  # fmt: skip
    figure, axis = _figure()
    axis.bar([str(b) for b in order], [areas[b] for b in order], color=colours)
    axis.set_xlabel("orientation bins")
    axis.set_ylabel("surface area")
    return _save(figure, axis, path, title)


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=(5, 4))


def _save(figure, axis, path, title: str) -> Path:
    import matplotlib.pyplot as plt

    from .maps import _save_deterministically

    path = check_output(path)
    if title:
        axis.set_title(title, fontsize=9)
    _save_deterministically(figure, path, 200)
    plt.close(figure)
    return path
