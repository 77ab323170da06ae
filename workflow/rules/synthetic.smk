rule synthetic_sample:
    output:
        sheet="resources/synthetic/synthetic_specimens.tsv",
        meshes=[p for p in SPECIMENS.path if p.startswith("resources/synthetic/")],
    log:
        "logs/synthetic_sample.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        seed=config["seed"],
        individuals=config["specimens"]["synthetic"]["individuals"],
        faces=config["specimens"]["synthetic"]["faces"],
        roughness=config["specimens"]["synthetic"].get("roughness"),
    script:
        "../scripts/synthetic_sample.py"
