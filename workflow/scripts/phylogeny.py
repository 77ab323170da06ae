"""The diet comparison with the tree (rule phylogeny): results/phylo_diet.csv,
results/phylo_signal.csv, the genus means, the pruned tree and its figure."""

from pathlib import Path

import pandas as pd

from dnekit.study import summary, tables
from dnekit.study.compare import MODELS, CompareError
from dnekit.study.jobs import workflow_job
from dnekit.study.phylo_diet import no_comparison, phylo_diet_tables
from dnekit.study.phylo_plots import no_comparison_figure, phylo_dot_plot
from dnekit.study.sheet import read_specimen_table
from dnekit.writing import write_all_atomically

with workflow_job(snakemake, "phylogeny") as log:
    inputs, out = snakemake.input, snakemake.output
    rows = pd.concat([pd.read_csv(path) for path in inputs.rows], ignore_index=True)
    metrics = tables.combine_rows([rows], read_specimen_table(inputs.specimens))
    settings = {**snakemake.params.settings, "tree": inputs.tree}
    try:
        found = phylo_diet_tables(metrics, settings, snakemake.params.seed)
    except CompareError as error:
        # An analysis beyond the paper whose tree does not fit this study's taxa (real teeth
        # of other genera beside the default tree) is said, not the end of the study.
        log.warning("no diet comparison with the tree: %s", error)
        found = no_comparison(str(error))
    csv = {"float_format": "%.17g", "index": False}
    models = "\nModels:\n\n" + "".join(f"- `{k}`: {v}\n" for k, v in MODELS.items())
    files = [
        (Path(out.diet), found["phylo_diet"].to_csv(**csv).encode()),
        (
            Path(out.diet_md),
            (found["reason"] or summary.markdown(found["phylo_diet"]) + models).encode(),
        ),
        (Path(out.signal), found["phylo_signal"].to_csv(**csv).encode()),
        (Path(out.signal_md), summary.markdown(found["phylo_signal"]).encode()),
        (Path(out.taxa), found["phylo_taxa"].to_csv(**csv).encode()),
        (Path(out.tree), (found["tree"] + "\n").encode()),
    ]
    if found["phylogeny"] is None:
        no_comparison_figure(found["reason"], out.figure)
    else:
        phylo_dot_plot(
            found["phylogeny"], found["phylo_taxa"], settings.get("taxon", "genus"),
            found["phylo_diet"], out.figure,
        )  # fmt: skip
    write_all_atomically(files)
    for diet, taxon in found["dropped"].items():
        log.info("%s left out: the only %s taxon", taxon, diet)
    log.info("%d metrics compared over %d taxa", len(found["phylo_diet"]), len(found["phylo_taxa"]))
