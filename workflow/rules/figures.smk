FIGURES = [
    "cv_bars",
    "triangle_count",
    "remeshing",
    "noise",
    "smoothing_series",
    "boundary",
    "diet",
    "energy_render",
    "table1_paper",
    "table2_paper",
    "claims",
    "robustness",
    "protocol_agreement",
    "remeshing_quality",
]


rule figures:
    input:
        metrics="results/metrics.csv",
        table1="results/table1_robustness_cv.csv",
        table2="results/table2_smoothing.csv",
        claims="results/claims.csv",
        robustness="results/robustness.csv",
        protocol_agreement="results/protocol_agreement.csv",
        protocol_diet="results/protocol_diet.csv",
        remeshing_quality="results/remeshing_quality.csv",
        series="results/smoothing_series.csv",
        boundary="results/boundary_energy.csv",
        mesh=f"resources/prepared/{SERIES_SPECIMEN}.ply",
        paper_values=PAPER_VALUES,
        specimens=SPECIMEN_TABLE,
    output:
        **{
            name: report(
                f"results/figures/{name}.png", caption=f"../report/{name}.rst", category="Figures"
            )
            for name in FIGURES
        },
    log:
        "logs/figures.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        distance=config["distance"],
    script:
        "../scripts/figures.py"


# One interactive 3D page per specimen; plotly's JavaScript is written once beside them.
rule plotly_js:
    output:
        "results/views/plotly.min.js",
    log:
        "logs/views/plotly_js.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    run:
        write_logged(output[0], plotly_javascript(), log[0])


rule view:
    input:
        mesh="resources/prepared/{specimen}.ply",
        library="results/views/plotly.min.js",
    output:
        "results/views/{specimen}.html",
    log:
        "logs/views/{specimen}.log",
    benchmark:
        "results/benchmarks/view/{specimen}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        distance=config["distance"],
        bandwidth=config["experiments"]["smoothing"]["bandwidth"],
    script:
        "../scripts/view.py"
