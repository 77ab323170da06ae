"""eps-profiles, model selection over the bandwidth and diet inference (rule diet_inference)."""

import pandas as pd

from dnekit.metrics.registry import label_order
from dnekit.study import diet, plots
from dnekit.study.jobs import workflow_job
from dnekit.study.sheet import read_specimen_table
from dnekit.writing import write_csv


def read_all(paths) -> pd.DataFrame:
    return pd.concat([pd.read_csv(path) for path in paths], ignore_index=True)


with workflow_job(snakemake, "diet inference"):
    out = snakemake.output
    settings = snakemake.params.settings
    specimens = read_specimen_table(snakemake.input.specimens)
    specimens = specimens[["specimen_id", "genus", "diet"]]
    profile = read_all(snakemake.input.profiles).merge(specimens, on="specimen_id")
    profile = (
        profile[["specimen_id", "genus", "diet", "bandwidth", "value"]]
        .rename(columns={"value": "ariadne"})
        .sort_values(["specimen_id", "bandwidth"], kind="mergesort")
    )
    write_csv(out.profile, profile)

    known = profile[profile.diet != diet.UNKNOWN]
    criteria, chosen = diet.bandwidth_selection(known, snakemake.params.seed, settings["bootstrap"])
    write_csv(out.criteria, criteria)
    write_csv(out.chosen, chosen)

    columns = {b: f"ariadne_{b:g}" for b in sorted(profile.bandwidth.unique())}
    wide = profile.pivot_table(index="specimen_id", columns="bandwidth", values="ariadne")
    wide.columns = [columns[b] for b in wide.columns]
    others = read_all(snakemake.input.diet).pivot_table(
        index="specimen_id", columns="metric", values="value", aggfunc="first"
    )
    others = others[label_order([c for c in others.columns if not c.startswith("ariadne")])]
    features = specimens.set_index("specimen_id").join(wide).join(others).reset_index()
    selected = chosen.set_index("criterion").bandwidth[settings["choose_by"]]
    groups = None if settings["validation"] == "leave_one_out" else "genus"
    accuracy, confusion, predictions = diet.diet_models(
        features,
        list(columns.values()),
        columns[selected],
        components=settings["components"],
        groups=groups,
    )
    by_metric = diet.single_metric_accuracy(features, [columns[selected], *others.columns], groups)
    write_csv(out.by_metric, by_metric)
    accuracy.insert(1, "bandwidth", selected)
    write_csv(out.accuracy, accuracy)
    write_csv(out.confusion, confusion)
    write_csv(out.predictions, predictions)
    plots.eps_profiles(profile, out.profile_figure)
    plots.eps_selection(criteria, chosen, out.selection_figure)
