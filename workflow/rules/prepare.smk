# Every specimen's check (the study's own sample's, and the sheet's, read before any job by
# common.smk), with the reasons of those left out: rule prepare waits for it.
rule specimen_checks:
    input:
        meshes=list(SPECIMENS.path),
        excluded=EXCLUDED_TABLE,
        repairs=(
            expand("resources/repaired/{specimen}.txt", specimen=SPECIMENS.specimen_id)
            if REPAIR
            else []
        ),
    output:
        checks="results/specimen_checks.csv",
        excluded=report(
            "results/excluded_specimens.csv",
            caption="../report/excluded_specimens.rst",
            category="Specimens",
        ),
    log:
        "logs/specimen_checks.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        specimens=list(SPECIMENS.specimen_id),
        repair=REPAIR,
        experiments={s: experiments_on(s, SPECIMENS) for s in SPECIMENS.specimen_id},
    script:
        "../scripts/specimen_checks.py"


# With prepare.repair, each specimen's full mesh as `dnekit prep repair` repairs it; the
# changes are recorded in results/specimen_checks.csv.
rule repair:
    input:
        given_mesh,
    output:
        mesh="resources/repaired/{specimen}.ply",
        report="resources/repaired/{specimen}.txt",
    log:
        "logs/repair/{specimen}.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/repair.py"


rule prepare:
    input:
        mesh=raw_mesh,
        checked=CHECKED,
    output:
        **({"donor_map": donor_map_path("{specimen}")} if makes_donor_maps() else {}),
        mesh="resources/prepared/{specimen}.ply",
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
        protocol=PROTOCOL,
        cut=CUT,
    script:
        "../scripts/prepare.py"
