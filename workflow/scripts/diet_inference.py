"""eps-profiles, model selection over the bandwidth and diet inference (rule diet_inference)."""

import pandas as pd

from dnekit import diet, plots
from dnekit.metrics import label_order
from dnekit.sheet import read_specimen_table

out = snakemake.output  # noqa: F821
settings = snakemake.params.settings  # noqa: F821
specimens = read_specimen_table(snakemake.input.specimens)[["specimen_id", "genus", "diet"]]  # noqa: F821


def read_all(paths) -> pd.DataFrame:
    return pd.concat([pd.read_csv(path) for path in paths], ignore_index=True)


profile = read_all(snakemake.input.profiles).merge(specimens, on="specimen_id")  # noqa: F821
profile = profile[["specimen_id", "genus", "diet", "bandwidth", "value"]].rename(
    columns={"value": "ariadne"}).sort_values(["specimen_id", "bandwidth"], kind="mergesort")
profile.to_csv(out.profile, index=False, float_format="%.17g")

known = profile[profile.diet != diet.UNKNOWN]
criteria, chosen = diet.bandwidth_selection(known, snakemake.params.seed,  # noqa: F821
                                            settings["bootstrap"])
criteria.to_csv(out.criteria, index=False, float_format="%.17g")
chosen.to_csv(out.chosen, index=False, float_format="%.17g")

columns = {b: f"ariadne_{b:g}" for b in sorted(profile.bandwidth.unique())}
wide = profile.pivot_table(index="specimen_id", columns="bandwidth", values="ariadne")
wide.columns = [columns[b] for b in wide.columns]
others = read_all(snakemake.input.diet).pivot_table(  # noqa: F821
    index="specimen_id", columns="metric", values="value", aggfunc="first")
others = others[label_order([c for c in others.columns if not c.startswith("ariadne")])]
features = specimens.set_index("specimen_id").join(wide).join(others).reset_index()
selected = chosen.set_index("criterion").bandwidth[settings["choose_by"]]
groups = None if settings["validation"] == "leave_one_out" else "genus"
accuracy, confusion, predictions = diet.diet_models(
    features, list(columns.values()), columns[selected], components=settings["components"],
    groups=groups)
by_metric = diet.single_metric_accuracy(features, [columns[selected], *others.columns], groups)
by_metric.to_csv(out.by_metric, index=False, float_format="%.17g")
accuracy.insert(1, "bandwidth", selected)
accuracy.to_csv(out.accuracy, index=False, float_format="%.17g")
confusion.to_csv(out.confusion, index=False)
predictions.to_csv(out.predictions, index=False, float_format="%.17g")
plots.eps_profiles(profile, out.profile_figure)
plots.eps_selection(criteria, chosen, out.selection_figure)
