"""results/summary.md: the study's tables and findings as one Markdown page.

Pure functions of the tables (`dnekit.study.tables`), the claims (`dnekit.study.claims`) and the
configuration; the workflow's rule `tables` writes what they return.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .tables import REFERENCE_LABEL, beside_published, count_published, unmatched_published


def cell(value) -> str:
    """A table cell as the summary prints it: floats to 6 significant digits, NaN as '-'.

    Examples
    --------
    >>> cell(1 / 3), cell(float("nan")), cell("Fo-Fr")
    ('0.333333', '-', 'Fo-Fr')
    """
    if isinstance(value, float):
        return "-" if np.isnan(value) else f"{value:.6g}"
    return str(value)


def markdown(table: pd.DataFrame) -> str:
    """A table as a Markdown pipe table (its index left out).

    Examples
    --------
    >>> print(markdown(pd.DataFrame({"metric": ["dne"], "cv": [0.25]})), end="")
    | metric | cv |
    |---|---|
    | dne | 0.25 |
    """
    header = "| " + " | ".join(map(str, table.columns)) + " |"
    rule = "|" + "---|" * len(table.columns)
    body = ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join([header, rule, *body]) + "\n"


def published_tables(
    ours: dict[str, pd.DataFrame], paper: dict, paper_file: str
) -> tuple[dict[str, pd.DataFrame], str]:
    """Each of our tables with the paper's values beside it, and the note that says what
    was compared (how many published cells, which have no cell of ours)."""
    beside = {
        name: beside_published(table, paper[name]).reset_index() for name, table in ours.items()
    }
    unmatched = [
        f"{name}: {cell}"
        for name, table in ours.items()
        for cell in unmatched_published(table, paper[name])
    ]
    given, cells = map(sum, zip(*(count_published(paper[name]) for name in ours), strict=True))
    note = (
        f"Columns ending in `_paper` hold the values published in {paper['source']}, "
        f"from {paper_file}: {given} of its {cells} cells are filled in"
        + (
            ' ("-" where the paper has no value or it is not transcribed).'
            if given
            else "; **none has been transcribed yet**, so no comparison with the paper is made "
            "here."
        )
        + (f" Notes: {paper['notes']}" if paper.get("notes") else "")
        + (
            " Published values with no cell of ours beside them: " + "; ".join(unmatched) + "."
            if unmatched
            else ""
        )
        + "".join(
            f" Not printed by the paper: {item['cells']} ({item['reason']})."
            for item in paper.get("not_printed", [])
        )
    )
    return beside, note


def _counts_line(config: dict, transfers: pd.DataFrame) -> str:
    counts = config["experiments"]
    remeshing = counts["remeshing"]
    return (
        f"Counts used: triangle count levels {counts['triangle_count']['levels']}; "
        + (
            f"re-meshing by correspondence ({remeshing.get('donors', 'panel')} donors: "
            f"{len(transfers)} transfers) and "
            if remeshing["method"] == "correspondence"
            else f"{remeshing['replicates']} re-meshings ({remeshing['method']}) and "
        )
        + f"{counts['noise']['replicates']} noisy copies (U[-{counts['noise']['amplitude']}, "
        f"{counts['noise']['amplitude']}], {counts['noise']['frame']} frame) per specimen; "
        f"{counts['sin_surface']['surfaces']} sin-surfaces and "
        f"{counts['sin_surface']['noisy_copies']} noisy copies of one, constructions "
        f"{', '.join(counts['sin_surface']['constructions'])}; distance "
        f"{config['distance']}."
    )


def _transfers_paragraph(transfers: pd.DataFrame, method: str) -> str:
    if not len(transfers):
        return f"Method {method}: no donors."
    distance = transfers.hausdorff_over_diagonal
    return (
        f"{len(transfers)} transfers (method {method}); symmetric Hausdorff distance "
        f"over the bounding-box diagonal: median {distance.median():.4f}, largest "
        f"{distance.max():.4f}, {int((distance > 0.02).sum())} of {len(transfers)} "
        f"above 2 %; {int(transfers.n_folded_faces.sum())} folded faces in all (most in "
        f"one mesh: {int(transfers.n_folded_faces.max())}); "
        f"{int(transfers.reflected.astype(bool).sum())} donors mirrored. Per transfer: "
        "results/remeshing_transfers.csv."
    )


def _excluded_lines(excluded: pd.DataFrame | None) -> list[str]:
    """The specimens left out, with their reasons (none: nothing)."""
    if excluded is None or len(excluded) == 0:
        return []
    lines = [
        f"**{len(excluded)} specimens of the sample sheet are left out** (specimens.on_problem: "
        "exclude; results/excluded_specimens.csv): every table below is built without them.",
        "",
    ]
    for row in excluded.itertuples(index=False):
        lines.append(f"- {row.specimen_id} ({plain(row.path)}): {plain(row.problems)}")
    return [*lines, ""]


def plain(text: str) -> str:
    r"""Text from a file name or a message shown as it is in Markdown: its markup escaped.

    Examples
    --------
    >>> print(plain("a_b *c* <script>|`x`"))
    a\_b \*c\* &lt;script&gt;\|\`x\`
    """
    text = str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    for mark in "\\`*_[]|#":
        text = text.replace(mark, "\\" + mark)
    return text


def _quality_section(tables: dict[str, pd.DataFrame], contrast: dict | None) -> list[str]:
    """Under the re-meshing claim: the re-meshing quality experiment, where the paper's DNE
    CV arises (`dnekit.study.fold_sweep`)."""
    from .fold_sweep import contrast_lines, level_means

    quality = tables.get("remeshing_quality")
    if quality is None or quality.empty or contrast is None:
        return []
    means = level_means(quality)
    shown = means[means.metric.isin(["dne", "ariadne_0.08"])]
    return [
        "### The re-meshing claim, degraded step by step",
        "",
        f"Each donor's triangles carried onto {quality.specimen_id.nunique()} specimen(s) "
        "through each disk map, with a fraction of them turned over in the map before they "
        "land (a fold: the triangle's image is flipped on the surface; the connectivity stays "
        "the donor's). The CV is over the specimen's own mesh and its transfers, as in the "
        "re-meshing experiment (stretch at level 0 is that experiment); fold_fraction is the "
        "measured share of folded faces, hausdorff the distance over the bounding-box "
        "diagonal (results/remeshing_quality.csv, the figure "
        "results/figures/remeshing_quality.png).",
        "",
        *contrast_lines(contrast),
        "",
        markdown(shown),
    ]


def _protocol_lines(tables: dict[str, pd.DataFrame]) -> list[str]:
    from .agreement import dependence_lines

    lines = dependence_lines(tables.get("protocol_diet", pd.DataFrame()))
    return [*lines, ""] if lines else []


def _protocol_section(tables: dict[str, pd.DataFrame]) -> list[str]:
    """Preparation protocols: how far each metric moves from the reference protocol, whether
    the specimens keep their ranking, and the diet comparisons under each protocol."""
    from .agreement import agreement_wide, diet_wide

    agreement, diet = tables.get("protocol_agreement"), tables.get("protocol_diet")
    if agreement is None or agreement.empty:
        return []
    reference = agreement.compared_with[agreement.protocol != "all"].iloc[0]
    return [
        "## Preparation protocols",
        "",
        f"Every specimen's mesh as given, prepared by each registered protocol (dnekit prep "
        f"protocol --list) and measured with every metric at its default preset. For each "
        f"protocol against {reference}: the specimens' mean coefficient of variation of the "
        "pair (_cv) and the intraclass correlation ICC(A,1) of absolute agreement (_icc: 1, "
        "the values can be mixed; near 0, the specimens' differences are lost); _all_: every "
        "protocol together. results/protocol_agreement.csv also has the consistency ICC(C,1) "
        "(the ranking and spacing, a common shift allowed) and Spearman's rank correlation; "
        "results/protocol_cv.csv each specimen's between-protocol CV; the heat map is "
        "results/figures/protocol_agreement.png.",
        "",
        markdown(agreement_wide(agreement)),
        "The diet comparison under each protocol (specimens of known diet): the ANOVA's p "
        "and the Tukey HSD pairs at p < 0.05; _changes_ where either differs from "
        f"{reference}'s (results/protocol_diet.csv).",
        "",
        markdown(diet_wide(diet)),
    ]


def summary_markdown(
    tables: dict[str, pd.DataFrame],
    findings: pd.DataFrame,
    beside: dict[str, pd.DataFrame],
    published_note: str,
    specimens: pd.DataFrame,
    config: dict,
    diet: dict[str, pd.DataFrame],
    provenance_line: str,
    excluded: pd.DataFrame | None = None,
    remeshing_contrast: dict | None = None,
    phylo_diet: pd.DataFrame | None = None,
) -> str:
    """The whole page. `tables` is `dnekit.study.tables.study_tables`'s; `diet` holds the rule
    diet_inference's tables (chosen, accuracy, by_metric, predictions); `excluded` the
    specimens of the sheet the study left out (specimen_id, path, problems), first;
    `phylo_diet` the diet comparison with the tree (results/phylo_diet.csv), where there is
    one."""
    lines = [
        *_opening(tables, findings, specimens, config, provenance_line, excluded),
        *_quality_section(tables, remeshing_contrast),
        *_paper_tables(tables, beside, config),
        *_protocol_section(tables),
        *_beyond_the_paper(specimens, diet),
        *_phylogeny_section(tables["anova"], phylo_diet, config),
        published_note,
    ]
    return "\n".join(lines) + "\n"


def _opening(tables, findings, specimens, config, provenance_line, excluded) -> list[str]:
    """The specimens, the counts, the provenance, the robustness ranking and the claims."""
    from .tables import robustness_wide

    sources = sorted(set(specimens.source))
    ranked = robustness_wide(tables["robustness"]).sort_values("mean_rank", kind="mergesort")
    holds = findings.holds
    return [
        "# ariaDNE robustness study: summary",
        "",
        f"Specimens: {len(specimens)} ({', '.join(sources)}); "
        + (
            "**every specimen here is synthetic** (dnekit's generated sample), so these "
            "numbers are not the paper's platyrrhine molars."
            if sources == ["synthetic"]
            else "real specimens from config/specimens.tsv."
        ),
        _counts_line(config, tables["remeshing_transfers"]),
        "",
        *_protocol_lines(tables),
        *_excluded_lines(excluded),
        provenance_line,
        "",
        "## Robustness of every metric to mesh preparation",
        "",
        f"Each metric's mean coefficient of variation over the teeth under each perturbation, "
        f"its rank there (1: the most robust) and its ratio to {REFERENCE_LABEL}'s; sorted by "
        "the mean rank (results/robustness.csv has the ranking of each perturbation, the heat "
        "map is results/figures/robustness.png). A CV compares spread with the mean, so "
        "metrics measured from an arbitrary zero (inclination, elevation) are not comparable "
        "by it alone.",
        "",
        markdown(ranked),
        "## The paper's findings, checked",
        "",
        f"{(holds == 'yes').sum()} of {len(findings)} claims hold, {(holds == 'no').sum()} do "
        f"not, {(holds == 'not applicable').sum()} cannot be tested on this study "
        "(results/claims.csv; computed from the tables below, those that do not hold first).",
        "",
        markdown(findings[["holds", "claim", "paper", "ours"]]),
    ]


def _paper_tables(tables, beside, config) -> list[str]:
    """Tables 1 to 3 beside the paper's, and what the re-meshing and sin-surfaces did."""
    transfers, affected = tables["remeshing_transfers"], tables["sin_surface_affected_vertices"]
    boundary = tables["boundary_energy"]
    return [
        "## Table 1: mean coefficient of variation",
        "",
        markdown(beside["table1"]),
        "## Table 2: smoothing (value / raw, and COV over the smoothed surfaces)",
        "",
        markdown(beside["table2"]),
        "## Re-meshing: how the donors' triangles were carried over",
        "",
        _transfers_paragraph(transfers, config["experiments"]["remeshing"]["method"]),
        "",
        "## Sin-surfaces: vertices tilted by hull slivers",
        "",
        markdown(
            affected.assign(affected=affected.n_affected_vertices > 0)
            .groupby(["specimen_id", "experiment"])
            .agg(
                meshes=("replicate", "nunique"),
                meshes_affected=("affected", "sum"),
                largest_curvature=("max_curvature", "max"),
            )
            .reset_index()
        ),
        "## Boundary faces: energy relative to the mean face",
        "",
        markdown(boundary.groupby("metric").relative_energy.describe().reset_index()),
        "## ANOVA of each metric on diet",
        "",
        markdown(tables["anova"]),
        "## Table 3: Tukey HSD p-values for the diet pairs",
        "",
        markdown(beside["table3"]),
    ]


def _beyond_the_paper(specimens, diet) -> list[str]:
    """The bandwidth chosen by model selection, and the diet inference."""
    predictions = diet["predictions"]
    return [
        "## Beyond the paper: the bandwidth by model selection, and diet inference",
        "",
        f"Fitted on the {int((specimens.diet != 'unknown').sum())} specimens of known diet; "
        f"{int((specimens.diet == 'unknown').sum())} of unknown diet are classified. The "
        "bandwidth each criterion chooses (AIC and BIC of the one-way diet model of "
        "standardized ariaDNE, least squares as statsmodels' OLS defines them, with correctly "
        "rounded sums; leave-one-out accuracy of an LDA on ariaDNE, "
        "scikit-learn), with the 2.5-97.5 % range of its choice over a bootstrap of "
        "specimens:",
        "",
        markdown(diet["chosen"]),
        "Linear discriminant analysis (features standardized inside each cross-validation "
        "fold; LDA assumes normal features within each diet with one covariance matrix shared "
        "by all diets, and the diets' shares of the sample as priors); accuracy against "
        "chance (the largest diet's share):",
        "",
        markdown(diet["accuracy"]),
        "Each metric alone (an LDA on that one feature, the same validation):",
        "",
        markdown(diet["by_metric"]),
        "Specimens of unknown diet (results/diet_inference.csv; one row per model):",
        "",
        markdown(predictions) if len(predictions) else "None in this study.\n",
    ]


def _phylogeny_section(anova: pd.DataFrame, phylo_diet, config: dict) -> list[str]:
    """Each metric's diet effect over specimens (the paper's ANOVA) beside the same over
    genus means with the tree, and whether it survives it."""
    if phylo_diet is None:
        return []
    settings = config.get("phylogeny", {})
    if phylo_diet.empty:
        return [
            "## Beyond the paper: diet with the phylogeny",
            "",
            f"No diet comparison with the tree {settings.get('tree')}: it does not hold enough "
            "of this study's taxa in enough diets (results/phylo_diet.md and "
            "logs/phylogeny.log say which; docs/phylogeny.md).",
            "",
        ]
    significance = 0.05
    by_metric = anova.set_index("metric").p
    table = pd.DataFrame(
        {
            "metric": phylo_diet.trait,
            "anova_p (specimens)": phylo_diet.trait.map(by_metric),
            "anova_p (genus means)": phylo_diet.anova_p,
            "pgls_bm_p": phylo_diet.pgls_bm_p,
            "pgls_lambda_p": phylo_diet.pgls_lambda_p,
            "lambda": phylo_diet["lambda"],
            "blomberg_k": phylo_diet.blomberg_k,
            "blomberg_k_p": phylo_diet.blomberg_k_p,
            "phylo_anova_p": phylo_diet.phylo_anova_p,
            "survives (BM, lambda)": [
                "/".join("yes" if p < significance else "no" for p in pair)
                if specimens < significance
                else "not significant"
                for specimens, pair in zip(
                    phylo_diet.trait.map(by_metric),
                    zip(phylo_diet.pgls_bm_p, phylo_diet.pgls_lambda_p, strict=True),
                    strict=True,
                )
            ],
        }
    )
    n_taxa = int(phylo_diet.n_taxa.iloc[0])
    return [
        "## Beyond the paper: diet with the phylogeny",
        "",
        f"Over the means of {n_taxa} genera with the tree {settings.get('tree')} "
        "(results/phylo_diet.csv, results/phylo_signal.csv; docs/phylogeny.md): the "
        "ordinary one-way ANOVA of genus means beside PGLS of metric ~ diet by GLS with the "
        "tree's Brownian covariance and at the maximum-likelihood Pagel's lambda (F tests of "
        "diet), each metric's phylogenetic signal (Pagel's lambda; Blomberg's K with a "
        f"permutation p over {settings.get('permutations', 1000)} shuffles) and Garland et "
        "al.'s phylogenetic ANOVA by Brownian simulation. A diet of one genus is left out "
        "(logs/phylogeny.log). 'survives' answers, for each diet effect the paper's ANOVA "
        "of specimens finds (p < 0.05), whether the PGLS keeps it (p < 0.05). With a "
        "handful of genera these tests have little power (docs/phylogeny.md).",
        "",
        markdown(table),
    ]
