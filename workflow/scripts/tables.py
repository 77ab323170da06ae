"""Build every table and summary.md from the experiments' rows (rule tables)."""

from importlib.metadata import version
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dnekit import claims, study
from dnekit.sheet import read_specimen_table

out = {Path(p).name: Path(p) for p in snakemake.output}  # noqa: F821
specimens = read_specimen_table(snakemake.input.specimens)  # noqa: F821
inputs = [*snakemake.input.experiments, *snakemake.input.smoothing,  # noqa: F821
          *snakemake.input.sin, snakemake.input.series]  # noqa: F821
metrics = pd.concat([pd.read_csv(path) for path in inputs], ignore_index=True)
info = specimens[["specimen_id", "genus", "diet", "source"]]
metrics = metrics.merge(info, on="specimen_id", how="left")
is_sin = metrics.specimen_id.str.startswith(study.SIN_PREFIX)
metrics.loc[is_sin, "source"] = "synthetic"
metrics = metrics.sort_values(["specimen_id", "experiment", "variant", "replicate", "metric",
                               "bandwidth"], kind="mergesort").reset_index(drop=True)


def cell(value) -> str:
    if isinstance(value, float):
        return "-" if np.isnan(value) else f"{value:.6g}"
    return str(value)


def markdown(table: pd.DataFrame) -> str:
    header = "| " + " | ".join(map(str, table.columns)) + " |"
    rule = "|" + "---|" * len(table.columns)
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join([header, rule, *body]) + "\n"


def write(name: str, table: pd.DataFrame) -> None:
    table.to_csv(out[f"{name}.csv"], index=False, float_format="%.17g")
    out[f"{name}.md"].write_text(markdown(table))


def read_all(paths) -> pd.DataFrame:
    return pd.concat([pd.read_csv(path) for path in paths], ignore_index=True)


write("metrics", metrics)
teeth_cv = {}
for experiment in ("triangle_count", "remeshing", "noise"):
    cv = study.coefficients_of_variation(metrics, experiment)
    write(f"supplementary_cv_{experiment}", cv)
    teeth_cv[experiment] = cv[~cv.specimen_id.str.startswith(study.SIN_PREFIX)]
transfers = read_all(snakemake.input.transfers)  # noqa: F821
write("remeshing_transfers", transfers)
affected = read_all(snakemake.input.affected)  # noqa: F821
write("sin_surface_affected_vertices", affected)
table1 = study.table1(metrics).reset_index()
write("table1_robustness_cv", table1)
table2 = study.table2(metrics)
write("table2_smoothing", table2)
series = study.smoothing_series_table(metrics)
write("smoothing_series", series)
ranking = study.robustness(table1.set_index("metric"), table2, series)
write("robustness", ranking)
ranked = study.robustness_wide(ranking).sort_values("mean_rank", kind="mergesort")
boundary = read_all(snakemake.input.boundary)  # noqa: F821
write("boundary_energy", boundary)
diet_rows = study.labelled(metrics, "diet")
anova, tukey = study.anova_and_tukey(diet_rows[diet_rows.diet != "unknown"])
write("anova", anova)
table3 = tukey.reset_index()
write("table3_tukey", table3)

with open(snakemake.input.paper_values) as stream:  # noqa: F821
    paper = yaml.safe_load(stream)
findings = claims.all_claims(teeth_cv, table1.set_index("metric"), table2, series, boundary,
                             anova, tukey, paper)
write("claims", findings)
ours = {"table1": table1.set_index("metric"),
        "table2": study.table2_by_genus(table2, specimens), "table3": tukey}
beside = {name: study.beside_published(table, paper[name]).reset_index()
          for name, table in ours.items()}
unmatched = [f"{name}: {cell}" for name, table in ours.items()
             for cell in study.unmatched_published(table, paper[name])]
given, cells = map(sum, zip(*(study.count_published(paper[name]) for name in ours),
                            strict=True))
published_note = (
    f"Columns ending in `_paper` hold the values published in {paper['source']}, "
    f"from {snakemake.input.paper_values}: {given} of its {cells} cells are filled in"  # noqa: F821
    + (" (\"-\" where the paper has no value or it is not transcribed)." if given else
       "; **none has been transcribed yet**, so no comparison with the paper is made here.")
    + (f" Notes: {paper['notes']}" if paper.get("notes") else "")
    + (" Published values with no cell of ours beside them: " + "; ".join(unmatched) + "."
       if unmatched else "")
    + "".join(f" Not printed by the paper: {item['cells']} ({item['reason']})."
              for item in paper.get("not_printed", [])))

config = snakemake.params.config  # noqa: F821
sources = sorted(set(specimens.source))
counts = config["experiments"]
summary = [
    "# ariaDNE robustness study: summary",
    "",
    f"Specimens: {len(specimens)} ({', '.join(sources)}); "
    + ("**every specimen here is synthetic** (dnekit's generated sample), so these numbers "
       "are not the paper's platyrrhine molars." if sources == ["synthetic"] else
       "real specimens from config/specimens.tsv."),
    f"Counts used: triangle count levels {counts['triangle_count']['levels']}; "
    + (f"re-meshing by correspondence ({counts['remeshing'].get('donors', 'panel')} donors: "
       f"{len(transfers)} transfers) and " if counts["remeshing"]["method"] == "correspondence"
       else f"{counts['remeshing']['replicates']} re-meshings ({counts['remeshing']['method']}) "
       "and ")
    + f"{counts['noise']['replicates']} noisy copies (U[-{counts['noise']['amplitude']}, "
    f"{counts['noise']['amplitude']}], {counts['noise']['frame']} frame) per specimen; "
    f"{counts['sin_surface']['surfaces']} sin-surfaces and "
    f"{counts['sin_surface']['noisy_copies']} noisy copies of one, constructions "
    f"{', '.join(counts['sin_surface']['constructions'])}; distance "
    f"{config['distance']}.",
    "",
    "Provenance: dnekit " + version("dnekit") + ", pymeshlab " + version("pymeshlab")
    + ", snakemake " + version("snakemake") + f", config hash {snakemake.params.config_hash}.",  # noqa: F821
    "",
    "## Robustness of every metric to mesh preparation", "",
    f"Each metric's mean coefficient of variation over the teeth under each perturbation, its "
    f"rank there (1: the most robust) and its ratio to {study.REFERENCE_LABEL}'s; sorted by "
    "the mean rank (results/robustness.csv has the ranking of each perturbation, the heat "
    "map is results/figures/robustness.png). A CV compares spread with the mean, so metrics "
    "measured from an arbitrary zero (inclination, elevation) are not comparable by it "
    "alone.", "",
    markdown(ranked),
    "## The paper's findings, checked", "",
    f"{(findings.holds == 'yes').sum()} of {len(findings)} claims hold, "
    f"{(findings.holds == 'no').sum()} do not, {(findings.holds == 'not applicable').sum()} "
    "cannot be tested on this study (results/claims.csv; computed from the tables below, "
    "those that do not hold first).", "",
    markdown(findings[["holds", "claim", "paper", "ours"]]),
    "## Table 1: mean coefficient of variation", "",
    markdown(beside["table1"]),
    "## Table 2: smoothing (value / raw, and COV over the smoothed surfaces)", "",
    markdown(beside["table2"]),
    "## Re-meshing: how the donors' triangles were carried over", "",
    (f"{len(transfers)} transfers (method {counts['remeshing']['method']}); symmetric "
     f"Hausdorff distance over the bounding-box diagonal: median "
     f"{transfers.hausdorff_over_diagonal.median():.4f}, largest "
     f"{transfers.hausdorff_over_diagonal.max():.4f}, "
     f"{int((transfers.hausdorff_over_diagonal > 0.02).sum())} of {len(transfers)} above 2 %; "
     f"{int(transfers.n_folded_faces.sum())} folded faces in all "
     f"(most in one mesh: {int(transfers.n_folded_faces.max())}); "
     f"{int(transfers.reflected.astype(bool).sum())} donors mirrored. Per transfer: "
     "results/remeshing_transfers.csv." if len(transfers) else
     f"Method {counts['remeshing']['method']}: no donors."), "",
    "## Sin-surfaces: vertices tilted by hull slivers", "",
    markdown(affected.assign(affected=affected.n_affected_vertices > 0)
             .groupby(["specimen_id", "experiment"])
             .agg(meshes=("replicate", "nunique"), meshes_affected=("affected", "sum"),
                  largest_curvature=("max_curvature", "max")).reset_index()),
    "## Boundary faces: energy relative to the mean face", "",
    markdown(boundary.groupby("metric").relative_energy.describe().reset_index()),
    "## ANOVA of each metric on diet", "", markdown(anova),
    "## Table 3: Tukey HSD p-values for the diet pairs", "",
    markdown(beside["table3"]),
    "## Beyond the paper: the bandwidth by model selection, and diet inference", "",
    f"Fitted on the {int((specimens.diet != 'unknown').sum())} specimens of known diet; "
    f"{int((specimens.diet == 'unknown').sum())} of unknown diet are classified. The "
    "bandwidth each criterion chooses (AIC and BIC of the one-way diet model of standardized "
    "ariaDNE, statsmodels OLS; leave-one-out accuracy of an LDA on ariaDNE, scikit-learn), "
    "with the 2.5-97.5 % range of its choice over a bootstrap of specimens:", "",
    markdown(pd.read_csv(snakemake.input.eps_chosen)),  # noqa: F821
    "Linear discriminant analysis (features standardized inside each cross-validation fold; "
    "LDA assumes normal features within each diet with one covariance matrix shared by all "
    "diets, and the diets' shares of the sample as priors); accuracy against chance (the "
    "largest diet's share):", "",
    markdown(pd.read_csv(snakemake.input.diet_accuracy)),  # noqa: F821
    "Each metric alone (an LDA on that one feature, the same validation):", "",
    markdown(pd.read_csv(snakemake.input.diet_by_metric)),  # noqa: F821
    "Specimens of unknown diet (results/diet_inference.csv; one row per model):", "",
    (markdown(predictions) if len(predictions := pd.read_csv(
        snakemake.input.diet_inference)) else "None in this study.\n"),  # noqa: F821
    published_note,
]
out["summary.md"].write_text("\n".join(summary) + "\n")
