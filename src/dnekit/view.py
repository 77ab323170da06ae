"""An interactive 3D page of a specimen coloured by its local energy (plotly's Mesh3d).

The page shows the cleaned mesh in the file's units with three colourings, switched by
buttons: ariaDNE's local energy per vertex, DNE's energy per face (e x area, molaR's
defaults, excluded faces at zero) and ariaDNE's signed energy (convex positive, concave
negative). Hovering shows the value under the pointer; the title gives the totals. The
page works offline: plotly's JavaScript is either embedded (one self-contained file, about
5 MB) or written once beside the pages as ``plotly.min.js`` and shared by all of them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .energies import face_energies
from .mesh import Mesh
from .presets import JS_MODES, check_choice
from .presets import VIEW_METRICS as METRICS
from .writing import write_atomically


def energy_figure(
    mesh: Mesh,
    bandwidth: float = 0.08,
    distance: str = "geodesic",
    metric: str = "ariadne",
    workers: int = 1,
):
    """A plotly figure of the mesh coloured by local energy, `metric` shown first.

    Returns the figure and the values it carries: a dict with the cleaned mesh's vertices
    (file units), faces, the file's index of each vertex, ariaDNE's per-vertex local
    energy and curvature, and DNE's per-face energy.
    """
    import plotly.graph_objects as go

    check_choice("metric", metric, METRICS)
    energies = face_energies(mesh, bandwidth, distance, workers, boundary="vertex", frame="file")
    clean, result, face_energy = energies.clean, energies.result, energies.dne
    vertices = clean.vertices / clean.scale + clean.center
    signed = np.where(result.is_convex, result.local_energy, -result.local_energy)
    x, y, z = vertices.T
    i, j, k = clean.faces.T
    vertex_number = clean.vertex_index
    common = {
        "x": x,
        "y": y,
        "z": z,
        "i": i,
        "j": j,
        "k": k,
        "flatshading": False,
        "lighting": {"ambient": 0.5, "diffuse": 0.7, "specular": 0.1},
    }
    traces = [
        go.Mesh3d(
            **common,
            intensity=result.local_energy,
            intensitymode="vertex",
            colorscale=[[0, "#bfbfbf"], [1, "#c0392b"]],
            name="ariaDNE",
            customdata=vertex_number,
            hovertemplate="vertex %{customdata}<br>ariaDNE local energy "
            "%{intensity:.6g}<extra></extra>",
            colorbar={"title": {"text": "local energy"}},
        ),
        go.Mesh3d(
            **common,
            intensity=face_energy,
            intensitymode="cell",
            colorscale=[[0, "#bfbfbf"], [1, "#c0392b"]],
            name="DNE",
            hovertemplate="DNE e x area %{intensity:.6g}<extra></extra>",
            colorbar={"title": {"text": "e x area"}},
        ),
        go.Mesh3d(
            **common,
            intensity=signed,
            intensitymode="vertex",
            cmid=0.0,
            colorscale="RdBu_r",
            name="convex / concave",
            customdata=vertex_number,
            hovertemplate="vertex %{customdata}<br>signed ariaDNE energy "
            "%{intensity:.6g}<br>(convex > 0, concave < 0)"
            "<extra></extra>",
            colorbar={"title": {"text": "convex + / concave -"}},
        ),
    ]
    first = 0 if metric == "ariadne" else 1
    for number, trace in enumerate(traces):
        trace.visible = number == first
    buttons = [
        {
            "label": label,
            "method": "update",
            "args": [{"visible": [n == number for n in range(len(traces))]}],
        }
        for number, label in enumerate(("ariaDNE", "DNE", "convex / concave"))
    ]
    name = Path(mesh.path).name if mesh.path else "mesh"
    title = (
        f"{name}: ariaDNE (eps {bandwidth:g}, {distance}) {result.total:.6g} "
        f"(convex {result.convex:.6g}, concave {result.concave:.6g}); "
        f"DNE (molaR) {energies.dne_result.dne:.6g}"
    )
    figure = go.Figure(traces)
    figure.update_layout(
        title={"text": title, "font": {"size": 13}},
        updatemenus=[
            {
                "type": "buttons",
                "direction": "right",
                "x": 0,
                "y": 1.06,
                "xanchor": "left",
                "buttons": buttons,
                "active": first,
            }
        ],
        scene={
            "aspectmode": "data",
            "xaxis": {"visible": False},
            "yaxis": {"visible": False},
            "zaxis": {"visible": False},
        },
        margin={"l": 0, "r": 0, "t": 60, "b": 0},
    )
    values = {
        "vertices": vertices,
        "faces": clean.faces,
        "vertex_index": vertex_number,
        "local_energy": result.local_energy,
        "curvature": result.curvature,
        "face_energy": face_energy,
    }
    return figure, values


def write_page(figure, path, js: str = "inline", write_library: bool = True) -> Path:
    """Write the figure as an offline HTML page: plotly's JavaScript embedded (`inline`) or
    in a ``plotly.min.js`` beside the page, written once and shared (`shared`; with
    `write_library` False the caller provides that file)."""
    from plotly.offline import get_plotlyjs

    check_choice("JavaScript mode", js, JS_MODES)
    path = Path(path)
    # A fixed element id (plotly draws a random one): the same figure, the same bytes.
    html = figure.to_html(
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
    write_atomically(path, html.encode())
    return path
