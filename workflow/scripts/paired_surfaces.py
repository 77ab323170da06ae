"""Each specimen with a second surface (rule paired_surfaces): the enamel thickness of its
outer enamel surface over its enamel-dentine junction (doolkit's oedist, `dnekit
thickness`), and ariaDNE, DNE, RFI and OPCR of each surface (`dnekit metrics`), one row a
specimen."""

import pandas as pd

import dnekit
from dnekit.mesh.formats import load_mesh
from dnekit.mesh.rvcg import rvcg_read
from dnekit.metrics.thickness import thickness
from dnekit.study.jobs import workflow_job
from dnekit.writing import write_atomically

METRICS = ["ariadne", "dne", "rfi", "opcr"]

with workflow_job(snakemake, "paired surfaces") as log:
    rows = []
    params = snakemake.params
    for specimen, oes_path, edj_path in zip(
        params.specimens, snakemake.input.oes, snakemake.input.edj, strict=True
    ):
        # read as doolkit reads them (Rvcg), as `dnekit thickness` reads them
        result = thickness(*(rvcg_read(load_mesh(path)) for path in (oes_path, edj_path)))
        row = {
            "specimen_id": specimen,
            "thickness_mean": result.mean,
            "thickness_median": result.median,
            "thickness_max": result.maximum,
            "thickness_area_weighted_mean": result.area_weighted_mean,
            "thickness_times_area": result.weighted_area,
        }
        for surface, path in (("oes", oes_path), ("edj", edj_path)):
            measured = dnekit.measure(
                [path], METRICS, orient=params.orient, bandwidth=params.bandwidth
            )
            for column, value in measured.iloc[0].items():
                if column != "file":
                    row[f"{surface}_{column}"] = value
        log.info("%s: thickness %.6g over %s", specimen, result.mean, edj_path)
        rows.append(row)
    write_atomically(
        snakemake.output.table, pd.DataFrame(rows).to_csv(index=False, lineterminator="\n").encode()
    )
