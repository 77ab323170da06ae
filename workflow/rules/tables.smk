# The specimens as one table that the study-wide rules read: their text travels as a file,
# never as rule parameters (which Snakemake's report shows as they are).
rule specimen_table:
    output:
        SPECIMEN_TABLE,
    log:
        "logs/specimen_table.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        digest=specimen_digest(),
    run:
        write_logged(output[0], specimen_tsv().encode(), log[0])


rule tables:
    input:
        **every_experiment_output(),
        **({"phylo_diet": "results/phylo_diet.csv"} if PHYLOGENY else {}),
        sin=expand(
            "results/experiments/sin_surface/synthetic_sin_surfaces_{construction}.csv",
            construction=SIN_CONSTRUCTIONS,
        ),
        affected=expand(
            "results/experiments/sin_surface/affected_vertices_{construction}.csv",
            construction=SIN_CONSTRUCTIONS,
        ),
        paper_values=PAPER_VALUES,
        accuracy="results/diet_accuracy.csv",
        by_metric="results/diet_accuracy_by_metric.csv",
        predictions="results/diet_inference.csv",
        chosen="results/eps_selection_chosen.csv",
        specimens=SPECIMEN_TABLE,
        excluded="results/excluded_specimens.csv",
    output:
        TABLES,
        summary="results/summary.md",
    log:
        "logs/tables.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        config=config,
        config_hash=config_hash(),
    script:
        "../scripts/tables.py"
