"""The jobs `dnekit app` runs in its worker processes (`dnekit.app.workers`): the check of an
added file, the 3D view and the maps of a measured one (the measurement itself is
`dnekit.app.runs.measure_file`).

Each job is given the session's folder and server-side names only: the mesh's stored name and
a key of the server's for the files it writes (``views/KEY.html``, ``maps/KEY.LAYER.DPI.png``),
so that no name a page sent becomes part of a path, and no file name is too long for the
files derived from it. A mesh above `VIEW_FACES` faces is shown on a copy decimated to that
many (`dnekit prep decimate --method fast`), which the view's title and the page say: a
browser draws a hundred thousand triangles smoothly, not millions, and the layers of a raw
scan would take minutes.
"""

from __future__ import annotations

import warnings
from pathlib import Path

from .runs import measure_file  # noqa: F401 (a job of the workers)

VIEW_FACES = 100_000


def check_added(folder: str, name: str) -> dict:
    """`dnekit check`'s row of an added file, with its SHA-256 (to tell a second copy of the
    same file from another file of the same name)."""
    from ..commands.batch import sha256_of
    from ..inspection.check import check_file

    path = Path(folder) / name
    row = check_file(path)
    row["file"] = name
    row["sha256"] = sha256_of(path)
    return row


def shown_mesh(folder: Path, name: str, key: str):
    """The mesh the view and maps draw, and a note when it is a decimated copy: the copy is
    made once (fast-simplification's quadric, seconds for millions of faces: a picture
    needs no more) and kept as ``shown/KEY.ply`` for the other layers and the downloads."""
    import json

    from ..mesh.formats import load_mesh, save_ply
    from ..prep.decimation import decimate

    copy, about = folder / "shown" / f"{key}.ply", folder / "shown" / f"{key}.json"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the check of the file said it all
        if copy.is_file() and about.is_file():
            return load_mesh(copy), json.loads(about.read_text())["note"]
        mesh = load_mesh(folder / name)
        if mesh.n_faces <= VIEW_FACES:
            return mesh, ""
        shown = decimate(mesh, VIEW_FACES, method="fast")
    note = (
        f"shown on a copy decimated to {shown.n_faces:,} of its {mesh.n_faces:,} faces "
        "(the layers are the copy's; the table's values are the whole mesh's)"
    )
    copy.parent.mkdir(exist_ok=True)
    save_ply(copy, shown)
    about.write_text(json.dumps({"note": note}))
    return load_mesh(copy), note


def view(folder: str, name: str, key: str, settings: dict) -> dict:
    """The 3D page of every layer (`dnekit view`) of the stored mesh `name`, written as
    ``views/KEY.html`` (plotly's script shared beside it)."""
    from ..commands.options import available_cores
    from ..inspection.view import energy_figure, write_page

    root = Path(folder)
    mesh, note = shown_mesh(root, name, key)
    figure, _ = energy_figure(
        mesh, settings["bandwidths"][0], settings["distance"], workers=available_cores()
    )
    if note:
        figure.update_layout(title_text=f"{figure.layout.title.text}<br><i>{note}</i>")
    target = root / "views" / f"{key}.html"
    target.parent.mkdir(exist_ok=True)
    write_page(figure, target, "shared")
    return {"view": f"views/{key}.html", "note": note}


def draw_map(
    folder: str,
    name: str,
    key: str,
    layer: str,
    settings: dict,
    suffix: str,
    dpi: int,
    edj: str | None = None,
):
    """The still map of one layer (`dnekit map`) as ``maps/KEY.LAYER.DPI.SUFFIX``, drawn
    once and kept; the thickness layer's over the stored enamel-dentine junction `edj`
    (`dnekit map --edj`, with the app's thickness method)."""
    from ..commands.options import available_cores
    from ..inspection.maps import map_of
    from ..presets import SPECIMEN_FIGURES

    root = Path(folder)
    target = root / "maps" / f"{key}.{layer}.{dpi}{suffix}"
    if not target.is_file() and layer in SPECIMEN_FIGURES:
        target.parent.mkdir(exist_ok=True)
        specimen_figure(root / name, layer, target)
    elif not target.is_file():
        target.parent.mkdir(exist_ok=True)
        mesh, _ = shown_mesh(root, name, key)
        junction = {}
        if edj is not None:
            from ..mesh.formats import load_mesh

            junction = {"edj": load_mesh(root / edj), "ray": settings["thickness_method"] == "ray"}
        map_of(
            mesh,
            layer,
            target,
            settings["orient"],
            settings["bandwidths"][0],
            settings["distance"],
            available_cores(),
            dpi=dpi,
            **junction,
        )
    return f"maps/{key}.{layer}.{dpi}{suffix}"


def specimen_figure(path: Path, kind: str, target: Path) -> None:
    """One of molaR's figures of one specimen (`dnekit plot KIND FILE`), of the whole mesh
    as molaR reads it."""
    from ..inspection import figures
    from ..mesh.formats import load_mesh
    from ..mesh.rvcg import rvcg_read
    from ..metrics.networks import opc_bin_areas

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the measurement said it all
        mesh = rvcg_read(load_mesh(path))
        if kind == "dne-densities":
            figures.draw_densities(figures.dne_density_data(mesh), target)
        elif kind == "dne-pie":
            part = figures.dne_parts(mesh)
            figures.draw_pie(["convex DNE", "concave DNE"],
                             [part["convex_dne"], part["concave_dne"]],
                             [figures.CONVEX, figures.CONCAVE], target)  # fmt: skip
        elif kind == "footprint":
            figures.draw_footprint(*figures.footprint_data(mesh), target)
        else:
            figures.draw_opc_bins(opc_bin_areas(mesh), target)


PLOT_KINDS = ("strip", "box")


def group_plot(values: list[tuple[str, float]], metric: str, kind: str, suffix: str) -> bytes:
    """A metric by group, one point a specimen (strip, with a little jitter seeded by the
    data) or a box per group with the points over it: the file's bytes (PNG, 150 dpi, or
    SVG), the same bytes for the same values."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    groups = sorted({group for group, _ in values})
    figure, axis = plt.subplots(figsize=(max(3.0, 0.9 * len(groups) + 1.5), 3.4))
    rng = np.random.default_rng(len(values))
    for k, group in enumerate(groups):
        ys = np.array([v for g, v in values if g == group], dtype=float)
        if kind == "box":
            axis.boxplot(ys[np.isfinite(ys)], positions=[k], widths=0.5, showfliers=False)
        axis.scatter(k + rng.uniform(-0.12, 0.12, len(ys)), ys, s=14, color="#c0392b", zorder=3)
    axis.set_xticks(range(len(groups)), groups, rotation=30 if len(groups) > 4 else 0)
    axis.set_ylabel(metric)
    axis.set_title(f"{metric} by group ({len(values)} specimens)", fontsize=9)
    figure.tight_layout()
    buffer = io.BytesIO()
    metadata = {".png": {"Software": None}, ".svg": {"Date": None, "Creator": None}}[suffix]
    with matplotlib.rc_context({"svg.hashsalt": "dnekit", "svg.fonttype": "none"}):
        figure.savefig(buffer, format=suffix[1:], dpi=150, metadata=metadata)
    plt.close(figure)
    return buffer.getvalue()
