# Beyond the paper: the diet comparison with the tree (`phylogeny:` in config.yaml;
# docs/phylogeny.md). Its table feeds the claims and summary.md (rule tables).
PHYLOGENY = config.get("phylogeny")
PHYLOGENY_OUTPUTS = (
    [f"results/{name}.{ext}" for name in ("phylo_diet", "phylo_signal") for ext in ("csv", "md")]
    + ["results/figures/phylo_diet.png"]
    if PHYLOGENY
    else []
)


if PHYLOGENY:

    # Seconds: in the submitting Snakemake on a cluster.
    localrules:
        phylogeny,

    rule phylogeny:
        input:
            rows=expand(experiment_path("diet"), specimen=experiment_specimens("diet")),
            specimens=SPECIMEN_TABLE,
            tree=PHYLOGENY["tree"],
        output:
            diet="results/phylo_diet.csv",
            diet_md="results/phylo_diet.md",
            signal="results/phylo_signal.csv",
            signal_md="results/phylo_signal.md",
            taxa="results/phylo_taxa.csv",
            tree="results/phylo_tree.nwk",
            figure=report(
                "results/figures/phylo_diet.png",
                caption="../report/phylo_diet.rst",
                category="Figures",
            ),
        log:
            "logs/phylogeny.log",
        benchmark:
            "results/benchmarks/phylogeny.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        params:
            settings=PHYLOGENY,
            seed=config["seed"],
        script:
            "../scripts/phylogeny.py"
