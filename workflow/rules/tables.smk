# The specimens as one table that the study-wide rules read: their text travels as a file,
# never as rule parameters (which Snakemake's report shows as they are).
rule specimen_table:
    output:
        SPECIMEN_TABLE,
    params:
        digest=specimen_digest(),
    log:
        "logs/specimen_table.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    run:
        from dnekit.io import write_atomically

        write_atomically(Path(output[0]), specimen_tsv().encode())


rule tables:
    input:
        experiments=expand("results/experiments/{experiment}/{specimen}.csv",
                           experiment=EXPERIMENTS, specimen=SPECIMENS.specimen_id),
        smoothing=expand("results/experiments/smoothing/{specimen}.csv", specimen=SMOOTHED),
        transfers=expand("results/experiments/remeshing_transfers/{specimen}.csv",
                         specimen=SPECIMENS.specimen_id),
        sin=expand("results/experiments/sin_surface/synthetic_sin_surfaces_{construction}.csv",
                   construction=SIN_CONSTRUCTIONS),
        affected=expand("results/experiments/sin_surface/affected_vertices_{construction}.csv",
                        construction=SIN_CONSTRUCTIONS),
        series=f"results/experiments/smoothing_series/{SERIES_SPECIMEN}.csv",
        boundary=expand("results/experiments/boundary/{specimen}.csv",
                        specimen=BOUNDARY_SPECIMENS),
        paper_values=PAPER_VALUES,
        diet_accuracy="results/diet_accuracy.csv",
        diet_by_metric="results/diet_accuracy_by_metric.csv",
        diet_inference="results/diet_inference.csv",
        eps_chosen="results/eps_selection_chosen.csv",
        specimens=SPECIMEN_TABLE,
    output:
        TABLES,
        summary="results/summary.md",
    params:
        config=config,
        config_hash=config_hash(),
    log:
        "logs/tables.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/tables.py"
