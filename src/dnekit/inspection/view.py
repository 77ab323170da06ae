"""An interactive 3D page of a specimen: what each metric counted, on the mesh (plotly).

The page shows the mesh as the file gives it, in the file's units, with one layer at a time
chosen from a menu (`LAYERS`, computed by `dnekit.inspection.layers`): ariaDNE's local energy per
vertex and its convex / concave split; DNE's energy per face (e x area, molaR's defaults)
and the faces DNE left out, coloured by why; OPC's patches in their eight direction
colours; molaR's slope and ARC per face; RFI's footprint outline under the crown; the
cervical margin and the crown's up direction that ``--orient cervix`` uses. Each layer has
its legend (colour bar or categories with their counts) and the title gives its totals;
hovering shows the value under the pointer and the file's vertex number. The page works
offline: plotly's JavaScript is either embedded (one self-contained file, about 5 MB) or
written once beside the pages as ``plotly.min.js`` and shared by all of them.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

import numpy as np

from ..mesh.core import Mesh
from ..presets import JS_MODES, VIEW_METRICS, check_choice
from ..writing import write_atomically
from .layers import DISCARD_REASONS, NOT_IN_A_PATCH, MeshLayers, mesh_layers

GREY, RED = "#bfbfbf", "#c0392b"
# Categories: kept, boundary, ill-conditioned, degenerate, outlier, dropped on reading.
DISCARD_COLOURS = ("#d9d9d9", "#1f77b4", "#9467bd", "#8c564b", "#d62728", "#ff7f0e")
# OPC's eight direction bins (molaR's 45-degree sectors from 0), then "not in a patch".
OPC_COLOURS = (
    "#e41a1c",
    "#ff7f00",
    "#ffd92f",
    "#4daf4a",
    "#00bcd4",
    "#377eb8",
    "#984ea3",
    "#f781bf",
    "#d9d9d9",
)
# The menu's entries, in order: `--metric` names the one shown first.
LAYERS = dict(
    zip(
        VIEW_METRICS,
        (
            "ariaDNE",
            "DNE",
            "convex / concave",
            "DNE discarded",
            "OPC patches",
            "slope",
            "ARC",
            "RFI footprint",
            "cervical margin",
        ),
        strict=True,
    )
)


def _typed(values: np.ndarray) -> dict:
    """A plotly typed-array spec (base64), which plotly.js decodes wherever data goes, also
    in a menu's restyle arguments: a tenth of the size of the same numbers as text."""
    array = np.ascontiguousarray(values)
    dtype = {"float64": "f8", "float32": "f4", "int8": "i1", "int32": "i4"}[array.dtype.name]
    return {"dtype": dtype, "bdata": base64.b64encode(array.tobytes()).decode("ascii")}


def _stepped(colours) -> list:
    """A colour scale of flat steps, one per category 0, 1, ..."""
    n = len(colours)
    return [stop for k, c in enumerate(colours) for stop in ([k / n, c], [(k + 1) / n, c])]


def _layer_styles(layers: MeshLayers, name: str) -> dict:
    """For every layer: the mesh's colouring (intensity, mode, scale, legend, hover) and
    the title that gives its totals."""
    return {**_energy_styles(layers, name), **_surface_styles(layers, name)}


def _energy_styles(layers: MeshLayers, name: str) -> dict:
    """The layers of the energy of the normal: ariaDNE's, DNE's, the convex / concave split
    and the faces DNE leaves out."""
    discard = layers.discard_counts()
    removed = (
        f" ({layers.n_removed_vertices} vertices removed by ariaDNE's cleaning drawn at 0)"
        if layers.n_removed_vertices
        else ""
    )
    aria = (
        f"ariaDNE (eps {layers.bandwidth:g}, {layers.distance}) {layers.ariadne_total:.6g} "
        f"(convex {layers.ariadne_convex:.6g}, concave {layers.ariadne_concave:.6g})"
    )
    return {
        "ariadne": (
            {
                "intensity": layers.local_energy,
                "intensitymode": "vertex",
                "colorscale": [[0, GREY], [1, RED]],
                "colorbar": "local energy",
                "hovertemplate": "vertex %{customdata}<br>ariaDNE local energy "
                "%{intensity:.6g}<extra></extra>",
            },
            f"{name}: {aria}{removed}",
        ),
        "dne": (
            {
                "intensity": layers.dne_energy,
                "intensitymode": "cell",
                "colorscale": [[0, GREY], [1, RED]],
                "colorbar": "e x area",
                "hovertemplate": "DNE e x area %{intensity:.6g}<extra></extra>",
            },
            f"{name}: DNE (molaR's defaults) {layers.dne_total:.6g}; left-out faces at 0",
        ),
        "convex": (
            {
                "intensity": layers.signed_energy,
                "intensitymode": "vertex",
                "colorscale": "RdBu_r",
                "cmid": 0.0,
                "colorbar": "convex + / concave -",
                "hovertemplate": "vertex %{customdata}<br>signed ariaDNE energy "
                "%{intensity:.6g}<br>(convex > 0, concave < 0)<extra></extra>",
            },
            f"{name}: ariaDNE's convex / concave split: convex {layers.ariadne_convex:.6g}, "
            f"concave {layers.ariadne_concave:.6g}",
        ),
        "dne_discarded": (
            {
                "intensity": layers.dne_discard,
                "intensitymode": "cell",
                "colorscale": _stepped(DISCARD_COLOURS),
                "cmin": -0.5,
                "cmax": len(DISCARD_COLOURS) - 0.5,
                "colorbar": "why left out",
                "ticks": [f"{reason} ({discard[reason]})" for reason in DISCARD_REASONS.values()],
                "hovertemplate": "reason %{intensity}<extra></extra>",
            },
            f"{name}: faces DNE left out: "
            + ", ".join(f"{n} {reason}" for reason, n in discard.items() if reason != "kept"),
        ),
    }


def _surface_styles(layers: MeshLayers, name: str) -> dict:
    """The layers of the surface's shape: OPC's patches, slope, ARC, the footprint and the
    cervical margin."""
    opc_labels = [
        f"{45 * k}-{45 * (k + 1)}°: {n} patches" for k, n in enumerate(layers.opc_per_bin)
    ]
    n_outside = int((layers.opc_faces == NOT_IN_A_PATCH).sum())
    plain = {
        "intensity": np.zeros(len(layers.vertices)),
        "intensitymode": "vertex",
        "colorscale": [[0, GREY], [1, GREY]],
        "showscale": False,
        "hovertemplate": "vertex %{customdata}<extra></extra>",
    }
    up = layers.crown_up
    return {
        "opc": (
            {
                "intensity": layers.opc_faces,
                "intensitymode": "cell",
                "colorscale": _stepped(OPC_COLOURS),
                "cmin": -0.5,
                "cmax": len(OPC_COLOURS) - 0.5,
                "colorbar": "direction (molaR's bins)",
                "ticks": [*opc_labels, f"not in a counted patch ({n_outside} faces)"],
                "hovertemplate": "bin %{intensity}<extra></extra>",
            },
            f"{name}: OPC (molaR's defaults) {layers.opc_total} patches",
        ),
        "slope": (
            {
                "intensity": layers.face_slopes,
                "intensitymode": "cell",
                "colorscale": "Viridis",
                "colorbar": "slope (degrees)",
                "hovertemplate": "slope %{intensity:.0f}°<extra></extra>",
            },
            f"{name}: slope (molaR) {layers.slope_total:.6g}°",
        ),
        "arc": (
            {
                "intensity": layers.face_arc,
                "intensitymode": "cell",
                "colorscale": "RdBu_r",
                "cmid": 0.0,
                "colorbar": "ARC",
                "hovertemplate": "ARC %{intensity:.4g}<extra></extra>",
            },
            f"{name}: ARC (molaR) {layers.arc_total:.6g}",
        ),
        "footprint": (
            plain,
            f"{name}: RFI {layers.rfi_total:.6g}: 3D area "
            f"{layers.area_3d:.6g}, 2D area {layers.area_2d:.6g} (the footprint "
            "outline in XY, drawn under the crown)"
            if np.isfinite(layers.area_2d)
            else f"{name}: a closed surface has no footprint: RFI compares an open crown "
            "surface with it",
        ),
        "cervix": (
            plain,
            f"{name}: "
            + (
                f"cervical margin of {len(layers.margin)} vertices; crown up "
                f"({up[0]:.3f}, {up[1]:.3f}, {up[2]:.3f})"
                if up is not None
                else "a closed surface: no cervical margin"
            ),
        ),
    }


def _restyle(style: dict) -> dict:
    """The Mesh3d attributes of one layer's colouring, for a trace or a menu entry."""
    values = np.asarray(style["intensity"])
    if values.dtype.kind == "f":
        values = np.nan_to_num(values, nan=0.0)
    ticks = style.get("ticks")
    colorbar = {"title": {"text": style.get("colorbar", "")}}
    if ticks:
        colorbar.update(tickvals=list(range(len(ticks))), ticktext=ticks)
    return {
        "intensity": values,
        "intensitymode": style["intensitymode"],
        "colorscale": style["colorscale"],
        "cmin": style.get("cmin"),
        "cmax": style.get("cmax"),
        "cmid": style.get("cmid"),
        "showscale": style.get("showscale", True),
        "colorbar": colorbar,
        "hovertemplate": style["hovertemplate"],
    }


def _plane(layers: MeshLayers, reach: float, visible: bool):
    """The plane `--orient cervix` fits to the margin: a translucent square about the
    margin's centre."""
    import plotly.graph_objects as go

    up = layers.crown_up
    first = np.cross(up, [1.0, 0, 0] if abs(up[0]) < 0.9 else [0, 1.0, 0])
    first /= np.linalg.norm(first)
    second = np.cross(up, first)
    corners = np.array(
        [
            layers.margin_centre + reach * (a * first + b * second)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))
        ]
    )
    return go.Mesh3d(
        x=corners[:, 0],
        y=corners[:, 1],
        z=corners[:, 2],
        i=[0, 0],
        j=[1, 2],
        k=[2, 3],
        color="#6baed6",
        opacity=0.35,
        name="margin plane",
        visible=visible,
        hoverinfo="skip",
        showscale=False,
    )


def energy_figure(
    mesh: Mesh,
    bandwidth: float = 0.08,
    distance: str = "geodesic",
    metric: str = "ariadne",
    workers: int = 1,
):
    """A plotly figure of the mesh with every layer (`LAYERS`), `metric` shown first.

    Returns the figure and its `dnekit.inspection.layers.MeshLayers` (the values it carries).
    """
    import plotly.graph_objects as go

    check_choice("metric", metric, VIEW_METRICS)
    layers = mesh_layers(mesh, bandwidth, distance, workers)
    # plotly draws a subset of HTML in titles (links, styles): a file's name is text.
    name = html.escape(Path(mesh.path).name) if mesh.path else "mesh"
    styles = _layer_styles(layers, name)
    surface = _surface_trace(layers, styles[metric][0])
    overlays = _overlays(layers, metric)
    figure = go.Figure([surface, *overlays])
    _lay_out(figure, styles, metric, _menu_entries(styles, len(overlays)))
    return figure, layers


def _surface_trace(layers, style: dict):
    """The mesh itself, coloured by one layer's style."""
    import plotly.graph_objects as go

    x, y, z = layers.vertices.T
    first = _restyle(style)
    return go.Mesh3d(
        x=x,
        y=y,
        z=z,
        i=layers.faces[:, 0],
        j=layers.faces[:, 1],
        k=layers.faces[:, 2],
        customdata=np.arange(len(x)),
        flatshading=False,
        name="mesh",
        lighting={"ambient": 0.5, "diffuse": 0.7, "specular": 0.1},
        **first,
    )


def _overlays(layers, metric: str) -> list:
    """The footprint outline at the crown's lowest level, the cervical margin, the crown's
    up direction from the margin's centre and its plane, each shown with its own layer."""
    import plotly.graph_objects as go

    z = layers.vertices[:, 2]
    base = float(z.min())
    segments = [
        np.array([[s[0], s[1], base], [s[2], s[3], base], [np.nan] * 3])
        for s in layers.footprint.reshape(-1, 4)
    ]
    outline = np.vstack(segments) if segments else np.empty((0, 3))
    footprint = go.Scatter3d(
        x=outline[:, 0],
        y=outline[:, 1],
        z=outline[:, 2],
        mode="lines",
        line={"color": "#08519c", "width": 4},
        name="footprint outline",
        visible=metric == "footprint",
        hoverinfo="skip",
    )
    overlays = [footprint]
    if layers.margin is not None:
        loop = layers.vertices[np.r_[layers.margin, layers.margin[:1]]]
        reach = 0.5 * float(np.ptp(layers.vertices, axis=0).max())
        # From the crown's highest point along its up direction, so that it is not hidden.
        top = float(((layers.vertices - layers.margin_centre) @ layers.crown_up).max())
        start = layers.margin_centre + top * layers.crown_up
        arrow = np.vstack([start, start + reach * layers.crown_up])
        overlays += [
            go.Scatter3d(
                x=loop[:, 0],
                y=loop[:, 1],
                z=loop[:, 2],
                mode="lines",
                line={"color": "#08519c", "width": 5},
                name="cervical margin",
                visible=metric == "cervix",
                hoverinfo="skip",
            ),
            go.Scatter3d(
                x=arrow[:, 0],
                y=arrow[:, 1],
                z=arrow[:, 2],
                mode="lines+markers",
                line={"color": "#d62728", "width": 6},
                marker={"size": 3},
                name="crown up",
                visible=metric == "cervix",
                hoverinfo="skip",
            ),
            _plane(layers, reach, visible=metric == "cervix"),
        ]
    return overlays


def _menu_entries(styles: dict, n_overlays: int) -> list[dict]:
    """The layer menu's entries: each restyles the mesh, shows its own overlays and titles
    the figure with its totals."""
    owner = {"footprint": [0], "cervix": [1, 2, 3]}  # which overlays each layer shows
    # The footprint is seen from above, as RFI projects it.
    views = {
        "footprint": {
            "scene.camera": {"eye": {"x": 0, "y": 0, "z": 2.2}, "up": {"x": 0, "y": 1, "z": 0}}
        }
    }
    entries = []
    for key, label in LAYERS.items():
        style, title = styles[key]
        colouring = _restyle(style)
        colouring["intensity"] = _typed(colouring["intensity"])
        shown = [True] + [n in owner.get(key, []) for n in range(n_overlays)]
        update = {
            attribute: [value] + [None] * n_overlays for attribute, value in colouring.items()
        }
        update["visible"] = shown
        entries.append(
            {
                "label": label,
                "method": "update",
                "args": [update, {"title.text": title, **views.get(key, {})}],
            }
        )
    return entries


def _lay_out(figure, styles: dict, metric: str, entries: list[dict]) -> None:
    """The title (the shown layer's totals), the menu below it and a scene without axes."""
    figure.update_layout(
        title={
            "text": styles[metric][1],
            "font": {"size": 13},
            "x": 0.01,
            "xanchor": "left",
            "y": 0.985,
            "yanchor": "top",
            "yref": "container",
        },
        # The menu below the title, never over it.
        updatemenus=[
            {
                "type": "dropdown",
                "direction": "down",
                "x": 0.01,
                "xanchor": "left",
                "y": 1.0,
                "yanchor": "bottom",
                "buttons": entries,
                "active": list(LAYERS).index(metric),
                "showactive": True,
            }
        ],
        showlegend=False,
        scene={
            "aspectmode": "data",
            "xaxis": {"visible": False},
            "yaxis": {"visible": False},
            "zaxis": {"visible": False},
        },
        margin={"l": 0, "r": 0, "t": 90, "b": 0},
    )


def write_page(figure, path, js: str = "inline", write_library: bool = True) -> Path:
    """Write the figure as an offline HTML page: plotly's JavaScript embedded (`inline`) or
    in a ``plotly.min.js`` beside the page, written once and shared (`shared`; with
    `write_library` False the caller provides that file)."""
    from plotly.offline import get_plotlyjs

    check_choice("JavaScript mode", js, JS_MODES)
    path = Path(path)
    # A fixed element id (plotly draws a random one): the same figure, the same bytes.
    page = figure.to_html(
        include_plotlyjs=True if js == "inline" else "plotly.min.js",
        full_html=True,
        config={"displaylogo": False},
        div_id="dnekit-view",
    )
    if js == "shared" and write_library:
        library = path.parent / "plotly.min.js"
        script = get_plotlyjs().encode()
        if not library.is_file() or library.read_bytes() != script:
            write_atomically(library, script)
    write_atomically(path, page.encode())
    return path
