# Beyond the paper: specimens with a second surface (the sample sheet's `edj_path`: the
# enamel-dentine junction under the outer enamel surface of `path`), their enamel thickness
# (doolkit's oedist) and every metric on both surfaces (docs/specimens.md).
PAIRS = paired_surfaces()
PAIRED_OUTPUTS = ["results/paired_surfaces.csv"] if PAIRS else []


if PAIRS:

    rule paired_surfaces:
        input:
            oes=[SPECIMENS.path[s] for s in PAIRS],
            edj=list(PAIRS.values()),
        output:
            table="results/paired_surfaces.csv",
        log:
            "logs/paired_surfaces.log",
        threads: 1
        resources:
            mem_mb=4000,
            runtime=30,
        params:
            specimens=list(PAIRS),
            orient=config.get("orient", "cervix"),
            bandwidth=0.08,
        script:
            "../scripts/paired_surfaces.py"
