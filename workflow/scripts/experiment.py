"""Run one experiment on one specimen and write its rows (rules triangle_count, remeshing,
noise, smoothing, smoothing_series, boundary_energy, diet, eps_profile)."""

from pathlib import Path

import pandas as pd

from dnekit import load_mesh, study
from dnekit.errors import DnekitError
from dnekit.io import write_atomically

rule = snakemake.rule  # noqa: F821
specimen = snakemake.wildcards.specimen  # noqa: F821
settings = snakemake.params.settings  # noqa: F821
distance = snakemake.params.distance  # noqa: F821
orient = snakemake.params.orient  # noqa: F821
transfers = None
try:
    mesh = load_mesh(snakemake.input[0])  # noqa: F821
    if rule == "triangle_count":
        rows = study.triangle_count(mesh, specimen, settings["levels"], settings["bandwidths"],
                                    distance, orient=orient)
    elif rule == "remeshing" and settings["method"] == "correspondence":
        donors = {donor: load_mesh(path) for donor, path in
                  zip(snakemake.params.donor_ids, snakemake.input.donors, strict=True)}  # noqa: F821
        rows, transfers = study.correspondence_remeshing(mesh, specimen, donors,
                                                         settings["bandwidths"], distance,
                                                         orient=orient)
    elif rule == "remeshing":
        rows = study.remeshing(mesh, specimen, settings["replicates"], snakemake.params.seed,  # noqa: F821
                               settings["method"], settings["bandwidths"], distance,
                               orient=orient)
        transfers = pd.DataFrame(columns=study.TRANSFER_COLUMNS)
    elif rule == "noise":
        rows = study.noise(mesh, specimen, settings["replicates"], snakemake.params.seed,  # noqa: F821
                           settings["amplitude"], settings["frame"], settings["bandwidths"],
                           distance, orient=orient)
    elif rule == "smoothing_series":
        rows = study.smoothing_series(mesh, specimen, settings, settings["iterations"],
                                      settings["bandwidth"], distance, orient=orient)
    elif rule == "boundary_energy":
        table = study.boundary_energy(mesh, specimen, settings["bandwidth"], distance)
    elif rule == "smoothing":
        rows = study.smoothing(mesh, specimen, settings["protocols"], settings["bandwidth"],
                               distance, orient=orient)
    elif rule == "eps_profile":
        rows = study.eps_profile(mesh, specimen, settings["bandwidths"], distance)
    else:
        rows = study.diet(mesh, specimen, snakemake.params.bandwidths, distance,  # noqa: F821
                          orient=orient)
except DnekitError as error:
    raise SystemExit(f"specimen {specimen}, {rule}: {error}") from None
if rule != "boundary_energy":
    table = pd.DataFrame(rows, columns=study.METRIC_COLUMNS)


def write(frame: pd.DataFrame, path: str) -> None:
    # Whole or absent: a job killed while writing (scancel, out of memory) leaves no table.
    write_atomically(Path(path), frame.to_csv(index=False, float_format="%.17g").encode())


write(table, snakemake.output[0])  # noqa: F821
if transfers is not None:
    write(transfers, snakemake.output.transfers)  # noqa: F821
