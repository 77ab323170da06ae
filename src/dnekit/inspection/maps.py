"""Still maps of a layer for papers: PNG, SVG or PDF, headless, the same bytes every time.

`render_map` draws one layer of `dnekit.inspection.layers` (the same layers as `dnekit view`) on the
crown, seen from a camera preset or given angles, with an orthographic camera (so that the
scale bar, in the file's units, measures the picture), light from the viewer's side, a
colour bar with the layer's units (or its categories with their counts) and an optional
logarithmic colour scale.

Renderer: matplotlib's mplot3d. It is already a dependency, draws without a display or a
GPU (its Agg backend), writes all three formats from one figure (SVG with its text kept as
text, for editing), and with its metadata fixed writes identical bytes for identical input;
its time on a 10,000-face crown is in docs/performance.md, with the command that
measures it. Its painter's algorithm sorts whole faces by depth, which on
a crown's fine mesh seen from outside is indistinguishable from a depth buffer in these
views. The alternatives were not installed, for what their packages need: PyPI's VTK
(pyvista) renders off-screen only through an X server or a GPU's EGL (its OSMesa builds are
not on PyPI), and plotly's still export drives a browser (kaleido with Chromium) for every
picture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..mesh.core import Mesh
from ..presets import MAP_LAYERS, MAP_VIEWS, ORIENTATIONS, PAIRED_LAYERS, check_choice
from .layers import NOT_IN_A_PATCH, MeshLayers

FORMATS = (".png", ".svg", ".pdf")
UNITS = {
    "ariadne": "ariaDNE local energy (per vertex, unitless)",
    "dne": "DNE e x area (unitless)",
    "convex": "signed ariaDNE energy (convex > 0)",
    "slope": "slope (degrees)",
    "arc": "ARC (mean curvature x area, unitless)",
    "thickness": "enamel thickness (file units)",
}


def _face_values(layers: MeshLayers, layer: str) -> np.ndarray:
    per_vertex = {"ariadne": layers.local_energy, "convex": layers.signed_energy}
    if layer in per_vertex:  # a face shows the mean of its vertices
        return np.nanmean(per_vertex[layer][layers.faces], axis=1)
    return {
        "dne": layers.dne_energy,
        "dne_discarded": layers.dne_discard,
        "opc": layers.opc_faces,
        "slope": layers.face_slopes,
        "arc": layers.face_arc,
        "thickness": layers.face_thickness,
    }[layer].astype(float)


def _scale_length(extent: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) of about a fifth of the extent.

    Examples
    --------
    >>> _scale_length(7.3), _scale_length(0.04), _scale_length(1000.0)
    (1.0, 0.005, 200.0)
    """
    target = extent / 5
    power = 10 ** np.floor(np.log10(target))
    return float(max(step * power for step in (1, 2, 5) if step * power <= target))


def checked_request(
    layer: str, path: Path, view: str | None, angles: tuple[float, float] | None, dpi: int
) -> tuple[float, float]:
    """The camera's (elevation, azimuth) of a map request, or the error that refuses it."""
    check_choice("map layer", layer, MAP_LAYERS)
    if Path(path).suffix.lower() not in FORMATS:
        raise ParameterError(
            f"a map is written as {', '.join(FORMATS)}, not {Path(path).suffix!r}", path
        )
    if angles is None:
        check_choice("view", view, MAP_VIEWS)
        angles = MAP_VIEWS[view]
    elevation, azimuth = (float(a) for a in angles)
    if not (np.isfinite(elevation) and np.isfinite(azimuth) and dpi >= 10):
        raise ParameterError(f"angles must be finite and dpi at least 10, got {angles}, {dpi}")
    return elevation, azimuth


def render_map(
    layers: MeshLayers,
    layer: str,
    path,
    view: str | None = "occlusal",
    angles: tuple[float, float] | None = None,
    log: bool = False,
    dpi: int = 300,
    units: str = "file units",
    note: str = "",
) -> Path:
    """Write `layer` as a still picture at `path` (its suffix chooses the format).

    `view` is a camera preset (`MAP_VIEWS`) or None with `angles` (elevation, azimuth in
    degrees); `log` draws the colours on a logarithmic scale (positive values only: the
    others are drawn in grey); `units` names the file's units on the scale bar.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    elevation, azimuth = checked_request(layer, path, view, angles, dpi)
    if layer in PAIRED_LAYERS and layers.face_thickness is None:
        raise ParameterError(
            f"the {layer} layer needs a second surface (the enamel-dentine junction: --edj)"
        )
    vertices, faces = layers.vertices, layers.faces
    values = _face_values(layers, layer)
    categorical = layer in ("dne_discarded", "opc")

    cmap, norm = _colour_scale(layer, values, log, categorical)
    corners, face_colours = _shaded_faces(
        vertices, faces, values, cmap, norm, log and not categorical, elevation, azimuth
    )
    figure, axis = _drawn(corners, face_colours, vertices, elevation, azimuth, dpi, units)
    _colour_bar(figure, axis, layers, layer, cmap, norm, log, categorical)
    title = _title(layers, layer)
    axis.set_title(title + (f" ({note})" if note else ""), fontsize=9)
    _save_deterministically(figure, path, dpi)
    plt.close(figure)
    return path


def _colour_scale(layer: str, values, log: bool, categorical: bool):
    """The colour map and its normalisation: a layer's palette for the categorical ones, a
    logarithmic or a diverging scale where asked or signed, linear otherwise."""
    import matplotlib.pyplot as plt
    from matplotlib import colors

    if categorical:
        from .view import DISCARD_COLOURS, OPC_COLOURS

        palette = DISCARD_COLOURS if layer == "dne_discarded" else OPC_COLOURS
        cmap = colors.ListedColormap(palette)
        norm = colors.BoundaryNorm(np.arange(len(palette) + 1) - 0.5, len(palette))
    elif log:
        positive = values[values > 0]
        if not len(positive):
            raise ParameterError(f"the {layer} layer has no positive value to draw on a log scale")
        return plt.get_cmap("viridis"), colors.LogNorm(positive.min(), positive.max())
    elif layer in ("convex", "arc"):
        bound = float(np.nanmax(np.abs(values))) or 1.0
        cmap, norm = plt.get_cmap("RdBu_r"), colors.TwoSlopeNorm(0.0, -bound, bound)
    else:
        cmap, norm = plt.get_cmap("viridis"), colors.Normalize(np.nanmin(values), np.nanmax(values))
    return cmap, norm


def _shaded_faces(vertices, faces, values, cmap, norm, log: bool, elevation, azimuth):
    """Each face's corners and colour, darkened by how far it turns away from a light on the
    viewer's side; faces without a drawable value in grey."""
    from matplotlib import colors

    drawable = np.isfinite(values) & (values > 0 if log else True)
    face_colours = np.tile(colors.to_rgba("#bfbfbf"), (len(faces), 1))
    face_colours[drawable] = cmap(norm(values[drawable]))
    # Light from the viewer's side: each face darkened by how far it turns away.
    el, az = np.radians(elevation), np.radians(azimuth)
    towards_viewer = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    corners = vertices[faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    facing = np.abs(normals @ towards_viewer) / np.where(lengths > 0, lengths, 1)
    face_colours[:, :3] *= (0.45 + 0.55 * facing)[:, None]

    return corners, face_colours


def _drawn(corners, face_colours, vertices, elevation, azimuth, dpi, units):
    """The figure of the faces seen from (elevation, azimuth), orthographic, with a scale
    bar of a round length under the crown."""
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    el, az = np.radians(elevation), np.radians(azimuth)
    towards_viewer = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    figure = plt.figure(figsize=(6.0, 5.0), dpi=dpi)
    axis = figure.add_subplot(projection="3d", proj_type="ortho")
    # Each face's edges in its own colour: no hairline gaps between neighbouring faces.
    axis.add_collection3d(
        Poly3DCollection(corners, facecolors=face_colours, edgecolors=face_colours, linewidths=0.25)
    )
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    centre, half = (low + high) / 2, (high - low).max() / 2
    for setter, c in zip((axis.set_xlim, axis.set_ylim, axis.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    axis.set_box_aspect((1, 1, 1))
    axis.view_init(elev=elevation, azim=azimuth)
    axis.set_axis_off()
    # The scale bar: a round length along the screen's horizontal, under the crown.
    length = _scale_length(2 * half)
    across = np.array([-np.sin(az), np.cos(az), 0.0])
    down = np.cross(towards_viewer, across)
    start = centre - 0.9 * half * across - 1.05 * half * down
    bar = np.vstack([start, start + length * across])
    axis.plot(*bar.T, color="black", linewidth=2)
    label_at = start + 0.5 * length * across - 0.08 * half * down
    axis.text(*label_at, f"{length:g} {units}", ha="center", va="top", fontsize=8)

    return figure, axis


def _colour_bar(figure, axis, layers, layer, cmap, norm, log, categorical) -> None:
    """The colour bar: a categorical layer's categories with their counts, or the units."""
    import matplotlib.pyplot as plt

    mappable = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    bar_axis = figure.colorbar(mappable, ax=axis, shrink=0.7, pad=0.02)
    if categorical:
        if layer == "dne_discarded":
            ticks = [f"{name} ({n})" for name, n in layers.discard_counts().items()]
        else:
            ticks = [f"{45 * k}-{45 * (k + 1)}°: {n}" for k, n in enumerate(layers.opc_per_bin)]
            ticks.append(f"not in a patch ({int((layers.opc_faces == NOT_IN_A_PATCH).sum())})")
        bar_axis.set_ticks(range(len(ticks)), labels=ticks, fontsize=7)
        bar_axis.set_label(
            "why DNE left the face out"
            if layer == "dne_discarded"
            else "OPC direction bin: patches",
            fontsize=8,
        )
    else:
        bar_axis.set_label(UNITS[layer] + (" (log scale)" if log else ""), fontsize=8)
        bar_axis.ax.tick_params(labelsize=7)


def _title(layers, layer: str) -> str:
    """The figure's title: the layer's total."""
    return {
        "ariadne": f"ariaDNE {layers.ariadne_total:.4g}",
        "dne": f"DNE {layers.dne_total:.4g}",
        "convex": f"ariaDNE convex {layers.ariadne_convex:.4g}, concave "
        f"{layers.ariadne_concave:.4g}",
        "dne_discarded": "faces DNE left out",
        "opc": f"OPC {layers.opc_total}",
        "slope": f"slope {layers.slope_total:.4g}°",
        "arc": f"ARC {layers.arc_total:.4g}",
        "thickness": f"enamel thickness, mean {layers.thickness_mean:.4g}",
    }[layer]


def _save_deterministically(figure, path: Path, dpi: int) -> None:
    """Save with no date, no version and fixed element ids: the same figure, the same bytes,
    written all or nothing."""
    import io

    import matplotlib

    from ..writing import write_atomically

    metadata = {
        ".png": {"Software": None},
        ".svg": {"Date": None, "Creator": None},
        ".pdf": {"CreationDate": None, "Producer": None, "Creator": None},
    }
    buffer = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "dnekit", "svg.fonttype": "none"}):
        figure.savefig(
            buffer,
            format=path.suffix[1:].lower(),
            dpi=dpi,
            bbox_inches="tight",
            metadata=metadata[path.suffix.lower()],
        )
    write_atomically(path, buffer.getvalue())


def map_of(
    mesh: Mesh,
    layer: str,
    path,
    orient: str = "cervix",
    bandwidth: float = 0.08,
    distance: str = "geodesic",
    workers: int = 1,
    edj: Mesh | None = None,
    ray: bool = False,
    **options,
) -> Path:
    """`render_map` of a mesh: its layers computed (`dnekit.inspection.layers.mesh_layers`)
    on the crown turned by its cervix (``orient="cervix"``) or as it lies (``"none"``); the
    thickness layer of an outer enamel surface over its enamel-dentine junction `edj`
    (turned with it), doolkit's `oedist` (`dnekit.metrics.thickness`)."""
    import dataclasses

    from ..mesh.orient import cervix_orientation
    from .layers import mesh_layers

    check_choice("orient", orient, ORIENTATIONS)
    if (layer in PAIRED_LAYERS) != (edj is not None):
        raise ParameterError(
            f"the {layer} layer needs --edj (the enamel-dentine junction)"
            if edj is None
            else f"--edj is for the thickness layer, not {layer}"
        )
    checked_request(
        layer,
        Path(path),
        options.get("view", "occlusal"),
        options.get("angles"),
        options.get("dpi", 300),
    )  # before any work
    turn = cervix_orientation(mesh) if orient == "cervix" else None
    shown = turn.apply(mesh) if turn is not None else mesh
    note = "crown turned by its cervical margin" if orient == "cervix" else ""
    layers = mesh_layers(shown, bandwidth, distance, workers)
    if edj is not None:
        from ..metrics.thickness import thickness

        junction = turn.apply(edj) if turn is not None else edj
        result = thickness(shown, junction, ray)
        layers = dataclasses.replace(layers, face_thickness=result.face, thickness_mean=result.mean)
    return render_map(layers, layer, path, note=note, **options)
