"""Write a specimen's interactive 3D page (rule view); plotly.min.js is already beside it."""

from dnekit import load_mesh
from dnekit.inspection.view import energy_figure, write_page
from dnekit.study.jobs import workflow_job

with workflow_job(snakemake, f"specimen {snakemake.wildcards.specimen}, view"):
    figure, _ = energy_figure(
        load_mesh(snakemake.input.mesh), snakemake.params.bandwidth, snakemake.params.distance
    )
    write_page(figure, snakemake.output[0], js="shared", write_library=False)
