"""Draw every figure of the study (rule figures)."""

import pandas as pd
import yaml

from dnekit import load_mesh
from dnekit.inspection.energies import face_energies
from dnekit.study import agreement, fold_sweep, plots, tables
from dnekit.study.jobs import workflow_job
from dnekit.study.sheet import read_specimen_table

with workflow_job(snakemake, "figures"):
    out = snakemake.output
    inputs = snakemake.input
    metrics = pd.read_csv(inputs.metrics)
    plots.cv_bars(pd.read_csv(inputs.table1), out.cv_bars)
    plots.triangle_count_curves(metrics, out.triangle_count)
    plots.replicate_boxes(metrics, "remeshing", out.remeshing)
    plots.replicate_boxes(metrics, "noise", out.noise)
    plots.smoothing_series_plot(pd.read_csv(inputs.series), out.smoothing_series)
    plots.boundary_histograms(pd.read_csv(inputs.boundary), out.boundary)
    plots.diet_boxes(metrics, out.diet)
    with open(inputs.paper_values) as stream:
        published = yaml.safe_load(stream)
    plots.table1_beside_paper(
        pd.read_csv(inputs.table1).set_index("metric"), published["table1"], out.table1_paper
    )
    table2 = tables.table2_by_genus(
        pd.read_csv(inputs.table2), read_specimen_table(snakemake.input.specimens)
    )
    plots.table2_beside_paper(table2, published["table2"], out.table2_paper)
    plots.claims_panel(pd.read_csv(inputs.claims), out.claims)
    plots.robustness_heatmap(tables.robustness_wide(pd.read_csv(inputs.robustness)), out.robustness)
    plots.protocol_heatmap(
        agreement.agreement_wide(pd.read_csv(inputs.protocol_agreement)),
        pd.read_csv(inputs.protocol_diet),
        out.protocol_agreement,
    )
    plots.fold_sweep_plot(
        fold_sweep.level_means(pd.read_csv(inputs.remeshing_quality)),
        published["table1"],
        out.remeshing_quality,
    )

    energies = face_energies(load_mesh(inputs.mesh), 0.08, snakemake.params.distance)
    plots.energy_render(
        energies.clean.vertices,
        energies.clean.faces,
        energies.ariadne,
        energies.dne,
        out.energy_render,
    )
