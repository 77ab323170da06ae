# One job per specimen and experiment: a job computes all its variants and bandwidths.
rule triangle_count:
    input:
        raw_mesh,
    output:
        "results/experiments/triangle_count/{specimen}.csv",
    params:
        settings=config["experiments"]["triangle_count"],
        distance=config["distance"],
        orient=config.get("orient", "cervix"),
    log:
        "logs/triangle_count/{specimen}.log",
    benchmark:
        "results/benchmarks/triangle_count/{specimen}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/experiment.py"


rule remeshing:
    input:
        mesh="resources/prepared/{specimen}.ply",
        donors=lambda wildcards: expand("resources/prepared/{donor}.ply",
                                        donor=remeshing_donors(wildcards.specimen)),
    output:
        metrics="results/experiments/remeshing/{specimen}.csv",
        transfers="results/experiments/remeshing_transfers/{specimen}.csv",
    params:
        settings=config["experiments"]["remeshing"],
        distance=config["distance"],
        orient=config.get("orient", "cervix"),
        seed=config["seed"],
        donor_ids=lambda wildcards: remeshing_donors(wildcards.specimen),
    log:
        "logs/remeshing/{specimen}.log",
    benchmark:
        "results/benchmarks/remeshing/{specimen}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=240,
    script:
        "../scripts/experiment.py"


for _experiment in ("noise", "diet", "eps_profile"):

    rule:
        name:
            _experiment
        input:
            "resources/prepared/{specimen}.ply",
        output:
            f"results/experiments/{_experiment}/{{specimen}}.csv",
        params:
            settings=config["experiments"].get(_experiment, {}),
            distance=config["distance"],
            bandwidths=config["bandwidths"],
            seed=config["seed"],
            orient=config.get("orient", "cervix"),
        log:
            f"logs/{_experiment}/{{specimen}}.log",
        benchmark:
            f"results/benchmarks/{_experiment}/{{specimen}}.tsv"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=120,
        script:
            "../scripts/experiment.py"


rule smoothing_series:
    input:
        "resources/prepared/{specimen}.ply",
    output:
        "results/experiments/smoothing_series/{specimen}.csv",
    params:
        settings=config["experiments"]["smoothing_series"],
        distance=config["distance"],
        orient=config.get("orient", "cervix"),
    log:
        "logs/smoothing_series/{specimen}.log",
    threads: 1
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/experiment.py"


rule boundary_energy:
    input:
        "resources/prepared/{specimen}.ply",
    output:
        "results/experiments/boundary/{specimen}.csv",
    params:
        settings=config["experiments"]["boundary"],
        distance=config["distance"],
        orient=config.get("orient", "cervix"),
    log:
        "logs/boundary/{specimen}.log",
    threads: 1
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/experiment.py"


rule smoothing:
    input:
        "resources/prepared/{specimen}.ply",
    output:
        "results/experiments/smoothing/{specimen}.csv",
    params:
        settings=config["experiments"]["smoothing"],
        distance=config["distance"],
        orient=config.get("orient", "cervix"),
    log:
        "logs/smoothing/{specimen}.log",
    benchmark:
        "results/benchmarks/smoothing/{specimen}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/experiment.py"


rule sin_surfaces:
    output:
        metrics="results/experiments/sin_surface/synthetic_sin_surfaces_{construction}.csv",
        affected="results/experiments/sin_surface/affected_vertices_{construction}.csv",
    params:
        settings=config["experiments"]["sin_surface"],
        distance=config["distance"],
        seed=config["seed"],
    wildcard_constraints:
        construction="|".join(SIN_CONSTRUCTIONS),
    log:
        "logs/sin_surfaces_{construction}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/sin_surfaces.py"


rule diet_inference:
    input:
        profiles=expand("results/experiments/eps_profile/{specimen}.csv",
                        specimen=SPECIMENS.specimen_id),
        diet=expand("results/experiments/diet/{specimen}.csv", specimen=SPECIMENS.specimen_id),
        specimens=SPECIMEN_TABLE,
    output:
        profile="results/eps_profile.csv",
        criteria="results/eps_selection.csv",
        chosen="results/eps_selection_chosen.csv",
        accuracy="results/diet_accuracy.csv",
        by_metric="results/diet_accuracy_by_metric.csv",
        confusion="results/diet_confusion.csv",
        predictions="results/diet_inference.csv",
        profile_figure=report("results/figures/eps_profile.png",
                              caption="../report/eps_profile.rst", category="Diet"),
        selection_figure=report("results/figures/eps_selection.png",
                                caption="../report/eps_selection.rst", category="Diet"),
    params:
        settings=config["diet_inference"],
        seed=config["seed"],
    log:
        "logs/diet_inference.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/diet_inference.py"
