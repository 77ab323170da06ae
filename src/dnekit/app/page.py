"""The page of `dnekit app`: the choices in the sidebar (from the registry and presets), the
files, the progress, the results, the plot by group and the views in the main part."""

from __future__ import annotations

from ..mesh.distances import DISTANCES
from ..metrics.networks import FACE_VALUES
from ..metrics.registry import METRICS
from ..presets import LOOK_CHOICES, ORIENTATIONS, PAIRED_LAYERS, SMOOTHING_METHODS
from . import runs as app_runs
from .jobs import PLOT_KINDS

MESH_SUFFIXES = (".ply", ".obj", ".stl", ".off")
SHEET_SUFFIXES = (".tsv", ".csv", ".txt")
GROUP_COLUMNS = ("diet", "genus")
TREE_SUFFIXES = (".nwk", ".newick", ".tre", ".tree", ".treefile", ".nex", ".nexus", ".txt")
TAXON_COLUMNS = ("genus",)  # the sample sheet's column of a comparison's taxa
DEFAULT_DIGITS = 6
# The Look's maps and figures: those of one surface, and those of a file paired with its EDJ.
LOOK_OFFERED = {
    **LOOK_CHOICES,
    **{layer: f"{layer} (a file paired with its EDJ)" for layer in PAIRED_LAYERS},
}
THICKNESS_METHODS = {
    "closest": "to the closest point of the EDJ",
    "ray": "along each vertex's normal (ray)",
}


def families() -> dict[str, list[str]]:
    """{family: its metrics}, in the registry's order."""
    found: dict[str, list[str]] = {}
    for metric in METRICS.values():
        found.setdefault(metric.family, []).append(metric.name)
    return found


def family_id(family: str) -> str:
    return "metrics_" + "".join(c if c.isalnum() else "_" for c in family)


def _sidebar(settings: app_runs.AppSettings):
    from shiny import ui

    choices = [
        ui.input_checkbox_group(
            family_id(family),
            family,
            {name: f"{name}: {METRICS[name].summary}" for name in names},
            selected=[name for name in names if name in settings.metrics],
        )
        for family, names in families().items()
    ]
    return ui.sidebar(
        ui.input_file("meshes", "Add meshes", multiple=True, accept=list(MESH_SUFFIXES)),
        ui.input_file("mesh_folder", "Add a folder of meshes", multiple=True),
        # The browser picks a whole folder for this input (its meshes are kept, the rest
        # named and left out).
        ui.tags.script(
            "document.getElementById('mesh_folder').setAttribute('webkitdirectory', '');"
        ),
        ui.input_file("sheet", "Groups from a sample sheet", accept=list(SHEET_SUFFIXES)),
        ui.input_select("sheet_column", "the sheet's group column", list(GROUP_COLUMNS)),
        ui.input_action_button("all_metrics", "Every metric"),
        *choices,
        ui.input_select(
            "convention", "Convention", app_runs.CONVENTIONS, selected=settings.convention
        ),
        ui.input_text(
            "bandwidths", "ariaDNE bandwidths", " ".join(f"{b:g}" for b in settings.bandwidths)
        ),
        ui.input_select("distance", "ariaDNE distance", DISTANCES, selected=settings.distance),
        ui.input_select("orient", "Orientation", ORIENTATIONS, selected=settings.orient),
        ui.input_select(
            "prepare",
            "Before measuring",
            {
                "none": "nothing",
                "decimate": "decimate (MeshLab's quadric)",
                "smooth": "smooth",
                "cut": "cut by a plane (molaR's plyPlaneCut)",
                "crop": "crop by a face value (doolkit's dkcrop)",
                "border": "remove the border faces (doolkit's dkborder)",
            },
            selected=settings.prepare,
        ),
        ui.input_numeric("prepare_faces", "decimate to faces", settings.prepare_faces, min=4),
        ui.input_select(
            "smooth_method", "smoothing", SMOOTHING_METHODS, selected=settings.smooth_method
        ),
        ui.input_numeric(
            "smooth_iterations", "smoothing iterations", settings.smooth_iterations, min=1
        ),
        ui.input_text("cut_plane", "cut plane (z=H or A,B,C,D)", settings.cut_plane),
        ui.input_select(
            "cut_keep",
            "side kept",
            {"above": "above", "below": "below"},
            selected=settings.cut_keep,
        ),
        ui.input_select("crop_by", "crop by", FACE_VALUES, selected=settings.crop_by),
        ui.input_select(
            "crop_keep",
            "faces kept",
            {"above": "above the threshold", "below": "below the threshold"},
            selected=settings.crop_keep,
        ),
        ui.input_numeric("crop_threshold", "crop threshold", settings.crop_threshold),
        ui.input_select(
            "thickness_method",
            "enamel thickness of paired files",
            THICKNESS_METHODS,
            selected=settings.thickness_method,
        ),
        ui.input_action_button("run", "Measure", class_="btn-primary"),
        ui.input_action_button("cancel", "Cancel"),
        ui.input_action_button("save_settings", "Save settings"),
        ui.input_action_button("load_settings", "Load saved settings"),
        ui.input_file("record", "Settings from a run record", accept=[".json"]),
        width=380,
    )


def _results():
    from shiny import ui

    return [
        ui.h4("Results"),
        ui.output_text("progress"),
        ui.output_ui("failures"),
        ui.div(
            ui.input_numeric("digits", "significant digits shown", DEFAULT_DIGITS, min=1, max=17),
            ui.input_checkbox("long_columns", "show long columns (the rotation, warnings)"),
            class_="d-flex gap-3 align-items-end",
        ),
        ui.output_data_frame("results"),
        ui.div(
            ui.download_button("download_csv", "Table (CSV)"),
            ui.download_button("download_xlsx", "Table (XLSX)"),
            ui.download_button("download_record", "Run record (JSON)"),
            class_="d-flex gap-2",
        ),
        ui.h4("A metric by group"),
        ui.div(
            ui.input_select("plot_metric", "Metric", []),
            ui.input_select("plot_kind", "Plot", list(PLOT_KINDS)),
            ui.input_action_button("plot", "Plot"),
            class_="d-flex gap-3 align-items-end",
        ),
        ui.output_image("group_plot", height="auto"),
        ui.div(
            ui.download_button("download_plot_png", "Plot (PNG)"),
            ui.download_button("download_plot_svg", "Plot (SVG)"),
            class_="d-flex gap-2",
        ),
        *_thickness(),
        *_phylogeny(),
    ]


def _thickness():
    """The enamel thickness of paired files (`dnekit thickness`)."""
    from shiny import ui

    return [
        ui.h4("Enamel thickness of paired files"),
        ui.p(
            "An outer enamel surface and its enamel-dentine junction, both added: type the "
            "junction's file name in the surface's edj cell, or add a sample sheet with an "
            "edj_path column. Each pair is measured as doolkit's oedist measures it, after "
            "both files (their prepared copies, if a preparation is chosen); both surfaces' "
            "metrics are rows of the results.",
            class_="text-muted small",
        ),
        ui.output_text("thickness_progress"),
        ui.output_data_frame("thickness"),
        ui.div(ui.download_button("download_thickness_csv", "Thickness (CSV)"), class_="d-flex"),
    ]


def _phylogeny():
    """The groups compared over taxon means with a tree (`dnekit compare`)."""
    from shiny import ui

    return [
        ui.h4("Groups with the phylogeny"),
        ui.p(
            "The groups of the files' grid compared over taxon means with a tree: ANOVA, PGLS "
            "(Brownian, Pagel's lambda), Blomberg's K, the phylogenetic ANOVA. The taxa come "
            "from the sample sheet.",
            class_="text-muted small",
        ),
        ui.div(
            ui.input_file("tree", "Tree (Newick or Nexus)", accept=list(TREE_SUFFIXES)),
            ui.input_select("taxon_column", "the sheet's taxon column", list(TAXON_COLUMNS)),
            ui.input_numeric("permutations", "permutations", 1000, min=0, max=100_000),
            ui.input_action_button("compare", "Compare"),
            class_="d-flex gap-3 align-items-end",
        ),
        ui.output_text("compare_progress"),
        ui.output_data_frame("phylo_results"),
        ui.div(
            ui.download_button("download_phylo_csv", "Comparison (CSV)"),
            ui.download_button("download_phylo_record", "Comparison's run record (JSON)"),
            class_="d-flex gap-2",
        ),
    ]


def page(settings: app_runs.AppSettings):
    from shiny import ui

    return ui.page_sidebar(
        _sidebar(settings),
        ui.head_content(
            ui.tags.link(rel="icon", href="favicon.ico", type="image/svg+xml"),
            # One line a row: a wide table scrolls sideways rather than grow each row.
            ui.tags.style("#results td, #results th { white-space: nowrap; }"),
        ),
        ui.output_ui("message"),
        ui.h4("Files"),
        ui.p(
            "Type a file's group in its group cell (double-click it), and the file name of its "
            "enamel-dentine junction in its edj cell, or add a sample sheet.",
            class_="text-muted small",
        ),
        ui.output_data_frame("files"),
        *_results(),
        ui.h4("Look: what each metric counted"),
        ui.div(
            ui.input_select("look_file", "Specimen", []),
            ui.input_select("map_layer", "Map or figure", LOOK_OFFERED),
            ui.input_action_button("look", "Show"),
            class_="d-flex gap-3 align-items-end",
        ),
        ui.output_text("look_progress"),
        ui.output_ui("view"),
        ui.output_image("map_image", height="auto"),
        ui.div(
            ui.download_button("download_map_png", "Map (PNG)"),
            ui.download_button("download_map_svg", "Map (SVG)"),
            ui.download_button("download_map_pdf", "Map (PDF)"),
            class_="d-flex gap-2",
        ),
        title="dnekit",
    )
