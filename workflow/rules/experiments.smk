# One rule per registered experiment (dnekit.study.experiments.EXPERIMENTS), one job per specimen
# it runs on: a job computes all its variants and bandwidths.
for _name, _experiment in EXPERIMENTS.items():

    rule:
        name:
            _name
        input:
            **experiment_input(_name),
        output:
            **{output: experiment_path(_name, output) for output in _experiment.outputs},
        log:
            f"logs/{_name}/{{specimen}}.log",
        benchmark:
            f"results/benchmarks/{_name}/{{specimen}}.tsv"
        threads: 1
        resources:
            mem_mb=3000,
            runtime=_experiment.runtime_minutes,
        params:
            settings=experiment_settings(_name),
            distance=config["distance"],
            bandwidths=config["bandwidths"],
            seed=config["seed"],
            orient=config.get("orient", "cervix"),
            donor_ids=experiment_donor_ids(_name),
        script:
            "../scripts/experiment.py"


rule sin_surfaces:
    output:
        metrics="results/experiments/sin_surface/synthetic_sin_surfaces_{construction}.csv",
        affected="results/experiments/sin_surface/affected_vertices_{construction}.csv",
    log:
        "logs/sin_surfaces_{construction}.log",
    wildcard_constraints:
        construction="|".join(SIN_CONSTRUCTIONS),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        settings=config["experiments"]["sin_surface"],
        distance=config["distance"],
        seed=config["seed"],
    script:
        "../scripts/sin_surfaces.py"


rule diet_inference:
    input:
        profiles=expand(experiment_path("eps_profile"), specimen=SPECIMENS.specimen_id),
        diet=expand(experiment_path("diet"), specimen=SPECIMENS.specimen_id),
        specimens=SPECIMEN_TABLE,
    output:
        profile="results/eps_profile.csv",
        criteria="results/eps_selection.csv",
        chosen="results/eps_selection_chosen.csv",
        accuracy="results/diet_accuracy.csv",
        by_metric="results/diet_accuracy_by_metric.csv",
        confusion="results/diet_confusion.csv",
        predictions="results/diet_inference.csv",
        profile_figure=report(
            "results/figures/eps_profile.png", caption="../report/eps_profile.rst", category="Diet"
        ),
        selection_figure=report(
            "results/figures/eps_selection.png",
            caption="../report/eps_selection.rst",
            category="Diet",
        ),
    log:
        "logs/diet_inference.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        settings=config["diet_inference"],
        seed=config["seed"],
    script:
        "../scripts/diet_inference.py"
