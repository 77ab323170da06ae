# The ariaDNE robustness study: `snakemake --cores 2` runs it on the synthetic sample;
# list real specimens in config/specimens.tsv. See config/README.md for every setting.
from snakemake.utils import min_version, validate

min_version("8.0")


configfile: "config/config.yaml"


from dnekit.study.settings import check_settings

# Every problem of the settings at once, each with where it is; then the defaults filled in.
check_settings(
    config,
    "workflow/schemas/config.schema.yaml",
    "the configuration (config/config.yaml with any --config or --configfile)",
)
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/synthetic.smk"
include: "workflow/rules/prepare.smk"
include: "workflow/rules/experiments.smk"
include: "workflow/rules/phylogeny.smk"
include: "workflow/rules/paired.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"


# On a cluster these take seconds and run in the submitting Snakemake, not as jobs.
localrules:
    all,
    specimen_checks,
    plotly_js,
    specimen_table,
    tables,
    figures,


rule all:
    input:
        TABLES,
        PHYLOGENY_OUTPUTS,
        PAIRED_OUTPUTS,
        "results/specimen_checks.csv",
        "results/summary.md",
        expand("results/figures/{name}.png", name=FIGURES),
        expand("results/views/{specimen}.html", specimen=SPECIMENS.specimen_id),
