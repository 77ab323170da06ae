rule prepare:
    input:
        raw_mesh,
    output:
        "resources/prepared/{specimen}.ply",
    log:
        "logs/prepare/{specimen}.log",
    benchmark:
        "results/benchmarks/prepare/{specimen}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        analysis_faces=config["prepare"]["analysis_faces"],
        staged_above_faces=config["prepare"].get("staged_above_faces"),
    script:
        "../scripts/prepare.py"
