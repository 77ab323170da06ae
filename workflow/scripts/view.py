"""Write a specimen's interactive 3D page (rule view); plotly.min.js is already beside it."""

from dnekit import load_mesh
from dnekit.view import energy_figure, write_page

figure, _ = energy_figure(load_mesh(snakemake.input.mesh), snakemake.params.bandwidth,  # noqa: F821
                          snakemake.params.distance)  # noqa: F821
write_page(figure, snakemake.output[0], js="shared", write_library=False)  # noqa: F821
