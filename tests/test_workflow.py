"""End to end: the Snakemake workflow on a small synthetic study (conftest's small_study).

Key tables are compared with golden values stored in tests/golden/workflow_small.json
(produced by this workflow; a change that moves them fails here and must be explained).
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

# One worker runs this module and the cluster test, so the study is built once.
pytestmark = pytest.mark.xdist_group("workflow")

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden" / "workflow_small.json"


def copy_workflow(folder: Path) -> None:
    for part in ("Snakefile", "workflow", "config"):
        source = ROOT / part
        if source.is_dir():
            shutil.copytree(source, folder / part, dirs_exist_ok=True)
        else:
            shutil.copy(source, folder / part)
    shutil.copy(ROOT / "tests" / "workflow_small.yaml", folder / "config" / "config.yaml")


def snakemake(
    folder: Path, *arguments: str, env: dict | None = None
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *arguments],
        cwd=folder,
        capture_output=True,
        text=True,
        env=None if env is None else {**os.environ, **env},
    )


@pytest.fixture(scope="module")
def studies(small_study, tmp_path_factory):
    """The regression study, and a copy of it given one published value (and a misspelt
    one), to see them printed beside ours: only the steps that read the published values
    rerun. The study from scratch a second time is the cluster test's SLURM run, compared
    byte for byte with this one (tests/cluster/test_slurm.py)."""
    second = tmp_path_factory.mktemp("second") / "study"
    shutil.copytree(small_study, second, symlinks=True)  # keeps times and .snakemake records
    values = second / "config" / "paper_values.yaml"
    text = values.read_text().replace(
        "ariadne_0.08: {triangle_count_teeth: 0.0117", "ariadne_0.08: {triangle_count_teeth: 0.0123"
    )
    values.write_text(text.replace("\ntable3:\n", "\ntable3:\n  Fo-X: {rfi: 0.5}\n"))  # misspelt
    done = snakemake(second, "--cores", "2")
    assert done.returncode == 0, done.stderr[-3000:]
    counts = job_counts(done.stdout + done.stderr)
    assert counts and not set(counts) & {"prepare", "triangle_count", "remeshing", "noise"}
    return small_study, second


def test_tables_are_written_and_byte_identical(studies):
    first, second = studies
    names = sorted(p.name for p in (first / "results").glob("*.csv"))
    assert names == sorted(
        [
            "metrics.csv",
            "table1_robustness_cv.csv",
            "anova.csv",
            "table3_tukey.csv",
            "table2_smoothing.csv",
            "supplementary_cv_triangle_count.csv",
            "supplementary_cv_remeshing.csv",
            "supplementary_cv_noise.csv",
            "smoothing_series.csv",
            "boundary_energy.csv",
            "remeshing_transfers.csv",
            "sin_surface_affected_vertices.csv",
            "claims.csv",
            "eps_profile.csv",
            "eps_selection.csv",
            "eps_selection_chosen.csv",
            "diet_accuracy.csv",
            "diet_confusion.csv",
            "diet_inference.csv",
            "robustness.csv",
            "diet_accuracy_by_metric.csv",
            "specimen_checks.csv",
            "excluded_specimens.csv",
            "protocol_agreement.csv",
            "protocol_diet.csv",
            "protocol_cv.csv",
            "remeshing_quality.csv",
            "remeshing_quality_transfers.csv",
            "phylo_diet.csv",
            "phylo_signal.csv",
            "phylo_taxa.csv",
        ]
    )
    for name in names:
        ours, again = ((study / "results" / name).read_bytes() for study in (first, second))
        if name == "claims.csv":
            # The second study was given a different published value; the claims' own
            # figures must still agree byte for byte.
            ours, again = (
                pd.read_csv(study / "results" / name).drop(columns="paper").to_csv().encode()
                for study in (first, second)
            )
        assert ours == again, name
    summary = (first / "results" / "summary.md").read_text()
    assert "every specimen here is synthetic" in summary
    # Every number the paper prints in Tables 1-3 (Table 2's raw = 1 apart), beside ours.
    assert "119 of its 139 cells are filled in" in summary
    # The claims come first, those that do not hold before those that do.
    assert summary.index("## The paper's findings, checked") < summary.index("## Table 1")


def test_claims_are_computed_from_the_tables(studies):
    results = studies[0] / "results"
    found = pd.read_csv(results / "claims.csv")
    assert list(found.columns) == [
        "claim_id",
        "claim",
        "paper",
        "ours",
        "holds",
        "n_holding",
        "n_tested",
    ]
    assert set(found.holds) <= {"yes", "no", "not applicable"}
    order = found.holds.map({"no": 0, "yes": 1, "not applicable": 2})
    assert order.is_monotonic_increasing
    # One claim recomputed here from the table it rests on.
    cv = pd.read_csv(results / "supplementary_cv_remeshing.csv")
    cv = cv[~cv.specimen_id.str.startswith("synthetic_sin_surface")].pivot(
        index="specimen_id", columns="metric", values="cv"
    )
    row = found.set_index("claim_id").loc["per_tooth_cv_remeshing_ariadne_0.08"]
    assert row.n_tested == 7 and row.n_holding == (cv["ariadne_0.08"] < cv.dne).sum()
    assert row.holds == ("yes" if row.n_holding == 7 else "no")


def test_the_diet_comparison_knows_the_tree(studies):
    from dnekit.study.compare import COLUMNS
    from dnekit.study.phylo_diet import SIGNAL_COLUMNS

    results = studies[0] / "results"
    compared = pd.read_csv(results / "phylo_diet.csv")
    anova = pd.read_csv(results / "anova.csv")
    assert list(compared.columns) == list(COLUMNS)
    assert list(pd.read_csv(results / "phylo_signal.csv").columns) == list(SIGNAL_COLUMNS)
    # Every metric and bandwidth of the diet table, over the genera the tree has: Saimiri,
    # the sample's one insectivore, is left out (a diet of one genus has nothing to test).
    assert sorted(compared.trait) == sorted(anova.metric)
    assert set(compared.n_taxa) == {6} and set(compared.n_groups) == {3}
    taxa = pd.read_csv(results / "phylo_taxa.csv")
    assert sorted(taxa.genus) == ["Alouatta", "Ateles", "Brachyteles", "Callicebus",
                                  "Chiropotes", "Pithecia"]  # fmt: skip
    # The genus means' ANOVA recomputed from the means themselves.
    from dnekit.study.phylo import one_way_anova

    row = compared.set_index("trait").loc["dne"]
    assert row.anova_f == pytest.approx(one_way_anova(taxa.dne.to_numpy(), list(taxa.diet))[0])
    assert 0 <= row["lambda"] <= 1 and 0 < row.blomberg_k_p <= 1 and 0 < row.phylo_anova_p <= 1
    tree = (results / "phylo_tree.nwk").read_text()
    assert "Saimiri" not in tree and tree.count(",") == 5
    claims = pd.read_csv(results / "claims.csv").set_index("claim_id")
    significant = set(anova.metric[anova.p < 0.05]) & set(compared.trait)
    for column in ("pgls_bm", "pgls_lambda"):
        claim = claims.loc[f"anova_survives_phylogeny_{column}"]
        tested = compared[compared.trait.isin(significant) & compared.trait.str.match(
            r"ariadne_|dne$|rfi$|opcr$")]  # fmt: skip
        assert claim.n_tested == len(tested)
        assert claim.n_holding == (tested[f"{column}_p"] < 0.05).sum()
    summary = (results / "summary.md").read_text()
    assert "## Beyond the paper: diet with the phylogeny" in summary


def test_correspondence_remeshing_uses_the_panel_of_donors(studies):
    results = studies[0] / "results"
    transfers = pd.read_csv(results / "remeshing_transfers.csv")
    # Panel of 3 (the first specimen of each of the first 3 genera): 3 x 2 + 4 x 3 transfers.
    panel = {"synthetic_alouatta_01", "synthetic_brachyteles_01", "synthetic_ateles_01"}
    assert set(transfers.donor_id) == panel and len(transfers) == 18
    assert (transfers.specimen_id != transfers.donor_id).all()
    # At 3,000 faces the tall synthetic cusps get few donor vertices from flat donors: the
    # distance is reported (and summarized), within 2 % on real molars (test_correspondence).
    distance = transfers.hausdorff_over_diagonal
    assert ((distance > 0) & (distance < 0.2)).all()
    above = int((distance > 0.02).sum())
    assert f"{above} of {len(transfers)} above 2 %" in (results / "summary.md").read_text()
    assert (transfers.n_folded_faces >= 0).all()
    # Each transferred mesh has its donor's faces.
    prepared = {p.stem: p for p in (studies[0] / "resources" / "prepared").glob("*.ply")}
    from dnekit import load_mesh

    for row in transfers.itertuples():
        assert row.n_faces == load_mesh(prepared[row.donor_id]).n_faces
    affected = pd.read_csv(results / "sin_surface_affected_vertices.csv")
    assert set(affected.specimen_id) == {"synthetic_sin_surface", "synthetic_sin_surface_trimmed"}
    assert (affected[affected.specimen_id.str.endswith("trimmed")].n_affected_vertices == 0).all()


def test_summary_prints_published_values_beside_ours(studies):
    summary = (studies[1] / "results" / "summary.md").read_text()
    table1 = summary.split("## Table 1")[1].split("## Table 2")[0]

    def split(line):
        return [cell.strip() for cell in line.strip().strip("|").split("|")]

    lines = [line for line in table1.splitlines() if line.startswith("|")]
    row = next(line for line in lines if line.startswith("| ariadne_0.08 |"))
    cells = dict(zip(split(lines[0]), split(row), strict=True))
    assert cells["triangle_count_teeth_paper"] == "0.0123"
    assert cells["noise_teeth_paper"] == "0.0039" and cells["noise_teeth"] not in ("-", "")
    assert cells["noise_sin_surface_paper"] == "-"
    assert "120 of its 140 cells are filled in" in summary
    unmatched = summary.split("Published values with no cell of ours beside them: ")[1]
    assert "table3: Fo-X / rfi;" in unmatched.split(". Not printed")[0]
    assert "| Saimiri ariadne_0.08 |" in summary and "| Fo-Fr |" in summary


def test_metrics_have_one_row_per_variant_metric_and_bandwidth(studies):
    metrics = pd.read_csv(studies[0] / "results" / "metrics.csv")
    counts = metrics.groupby("experiment").size().to_dict()
    from dnekit.metrics.registry import METRICS

    # Every variant of a tooth gets ariaDNE at each bandwidth and every other metric of the
    # registry (DNE, RFI, OPCR, OPC, slope, ARC, ...: 13 values); the sin-surfaces ariaDNE
    # and DNE only.
    others = sum(len(m.labels()) for m in METRICS.values() if m.name != "ariadne")
    assert others == 13
    per_variant = 1 + others
    # 7 specimens: 3 levels; re-meshing: itself and 18 transfers; noise: 2 replicates;
    # diet: 2 ariaDNE bandwidths; smoothing (one per genus): raw + 3 protocols; sin: 3
    # surfaces x 2 metrics x 2 constructions; smoothing series (one specimen): raw + 2;
    # protocols: 2; re-meshing quality (the first specimen): itself and its 2 panel donors
    # through 2 maps at 3 fold levels (tests/workflow_small.yaml).
    assert counts == {
        "triangle_count": 7 * 3 * per_variant,
        "remeshing": (7 + 18) * per_variant + 3 * 2 * 2,
        "noise": 7 * 2 * per_variant + 3 * 2 * 2,
        "diet": 7 * (2 + others),
        "smoothing": 7 * 4 * per_variant,
        "smoothing_series": 3 * per_variant,
        "eps_profile": 7 * 5,
        "protocols": 7 * 2 * per_variant,
        "remeshing_quality": (1 + 2 * 3 * 2) * per_variant,
    }
    series = pd.read_csv(studies[0] / "results" / "smoothing_series.csv")
    assert series[series.iterations == 0].over_raw.tolist() == [1.0] * per_variant
    boundary = pd.read_csv(studies[0] / "results" / "boundary_energy.csv")
    assert set(boundary.metric) == {"ariadne", "dne"} and (boundary.relative_energy >= 0).all()
    assert set(metrics.source) == {"synthetic"}


def test_every_metric_is_ranked_under_every_perturbation(studies):
    from dnekit.metrics.registry import METRICS

    results = studies[0] / "results"
    ranking = pd.read_csv(results / "robustness.csv")
    labels = {
        label
        for metric in METRICS.values()
        if metric.name != "ariadne"
        for label in metric.labels()
    } | {"ariadne_0.08"}
    assert set(ranking.perturbation) == {
        "triangle_count",
        "remeshing",
        "noise",
        "smoothing",
        "smoothing_series",
    }
    table1 = pd.read_csv(results / "table1_robustness_cv.csv").set_index("metric")
    for perturbation, group in ranking.groupby("perturbation"):
        assert labels <= set(group.metric), perturbation
        assert group["rank"].tolist() == list(range(1, len(group) + 1))
        assert group.mean_cv.abs().is_monotonic_increasing
        reference = group.set_index("metric").loc["ariadne_0.08"]
        assert reference.over_ariadne == 1.0
        if perturbation in ("triangle_count", "remeshing", "noise"):
            # The ranking is Table 1's teeth column, sorted.
            mine = group.set_index("metric").mean_cv
            assert np.allclose(mine, table1.loc[mine.index, f"{perturbation}_teeth"])
    # The paper's rows stay first in Table 1, the new metrics follow in the registry's order.
    assert list(table1.index[:4]) == ["ariadne_0.08", "dne", "rfi", "opcr"]
    summary = (results / "summary.md").read_text()
    assert summary.index("## Robustness of every metric") < summary.index(
        "## The paper's findings, checked"
    )
    by_metric = pd.read_csv(results / "diet_accuracy_by_metric.csv")
    assert labels - {"ariadne_0.08"} <= set(by_metric.metric)
    assert by_metric.accuracy.between(0, 1).all() and (by_metric.n == 7).all()


def test_protocols_are_compared_with_the_reference_and_summarized_first(studies):
    from dnekit.study.agreement import intraclass_correlation

    results = studies[0] / "results"
    metrics = pd.read_csv(results / "metrics.csv")
    rows = metrics[metrics.experiment == "protocols"]
    assert set(rows.variant) == {"shan2019", "devries2024"}
    found = pd.read_csv(results / "protocol_agreement.csv")
    labels = set(found.metric)
    assert len(labels) == 14 and len(found) == 2 * len(labels)
    assert set(found.compared_with) == {"shan2019", "all"}
    # One row recomputed here from metrics.csv.
    dne = rows[rows.metric == "dne"].pivot(index="specimen_id", columns="variant", values="value")
    pair = dne[["shan2019", "devries2024"]].to_numpy()
    row = found.set_index(["metric", "protocol"]).loc[("dne", "devries2024")]
    assert (row.icc_agreement, row.icc_consistency) == pytest.approx(
        intraclass_correlation(pair), rel=1e-12
    )
    assert row.cv == pytest.approx((pair.std(axis=1, ddof=1) / pair.mean(axis=1)).mean(), rel=1e-12)
    diet = pd.read_csv(results / "protocol_diet.csv")
    assert len(diet) == 2 * len(labels) and (diet.n_specimens == 7).all()
    assert not diet[diet.protocol == "shan2019"].conclusion_changes.any()
    cv = pd.read_csv(results / "protocol_cv.csv")
    assert len(cv) == 7 * len(labels) and (cv.n_protocols == 2).all()
    # The first lines of the summary say which metrics' diet conclusions depend on it.
    head = (results / "summary.md").read_text().split("## ")[0]
    assert "**Preparation protocols** (devries2024, each against shan2019)" in head


def test_remeshing_quality_starts_at_the_remeshing_and_folds_what_it_says(studies):
    results = studies[0] / "results"
    metrics = pd.read_csv(results / "metrics.csv")
    specimen = "synthetic_alouatta_01"
    ours = metrics[metrics.specimen_id == specimen]
    columns = ["replicate", "metric", "bandwidth", "value"]
    quality = ours[ours.experiment == "remeshing_quality"]
    unfolded = quality[quality.variant.isin(["self", "stretch@0"])][columns]
    remeshing = ours[
        (ours.experiment == "remeshing") & (ours.bandwidth.isna() | (ours.bandwidth == 0.08))
    ]
    pd.testing.assert_frame_equal(
        unfolded.reset_index(drop=True), remeshing[columns].reset_index(drop=True), check_exact=True
    )
    table = pd.read_csv(results / "remeshing_quality.csv")
    assert set(table.columns) >= {
        "specimen_id",
        "metric",
        "map",
        "fold_level",
        "fold_fraction",
        "hausdorff",
        "cv",
    }
    at_zero = table[(table["map"] == "stretch") & (table.fold_level == 0)].set_index("metric").cv
    cv = pd.read_csv(results / "supplementary_cv_remeshing.csv")
    cv = cv[cv.specimen_id == specimen].set_index("metric").cv
    assert at_zero.to_dict() == cv.loc[at_zero.index].to_dict()
    transfers = pd.read_csv(results / "remeshing_quality_transfers.csv")
    assert len(transfers) == 2 * 3 * 2
    requested = (transfers.fold_level * transfers.n_faces).round().astype(int)
    assert (transfers.n_injected_folds == requested).all()
    natural = transfers[transfers.fold_level == 0].set_index(["donor_id", "map"]).n_folded_faces
    for row in transfers[transfers.fold_level > 0].itertuples():
        # The folds made are the folded faces measured on the surface, beside the few the
        # map had already (a folded neighbour can unfold or a fold straddle two).
        extra = row.n_folded_faces - natural.loc[(row.donor_id, row.map)]
        assert abs(extra - row.n_injected_folds) <= 0.15 * row.n_injected_folds + 3, row
    summary = (results / "summary.md").read_text()
    claims = summary.split("## The paper's findings, checked")[1].split("## Table 1")[0]
    assert "### The re-meshing claim, degraded step by step" in claims
    assert "stretch map: " in claims and "harmonic map: " in claims


def test_key_values_match_the_golden_values(studies):
    table1 = pd.read_csv(studies[0] / "results" / "table1_robustness_cv.csv").set_index("metric")
    tukey = pd.read_csv(studies[0] / "results" / "table3_tukey.csv").set_index("diet_pair")
    observed = {"table1": table1.round(12).to_dict(), "tukey_rows": sorted(tukey.index)}
    if not GOLDEN.exists():
        GOLDEN.write_text(json.dumps(observed, indent=1, sort_keys=True))
        pytest.fail(f"wrote new golden values to {GOLDEN}; check and commit them")
    golden = json.loads(GOLDEN.read_text())
    assert (
        observed["tukey_rows"]
        == golden["tukey_rows"]
        == ["Fo-Fr", "Fo-H", "Fo-I", "Fr-H", "Fr-I", "H-I"]
    )
    # Every metric of the registry has a row; the golden file holds them all (a metric the
    # sin-surfaces do not measure has NaN in their columns).
    assert set(golden["table1"]["noise_teeth"]) == set(observed["table1"]["noise_teeth"])
    for column, values in golden["table1"].items():
        for metric, value in values.items():
            found = observed["table1"][column][metric]
            if value is None or math.isnan(value):
                assert math.isnan(found), (column, metric)
            else:
                # Exactly: the study's tables are the same bits on every processor
                # (docs/testing.md, "The same tables on every processor").
                assert found == value, (column, metric)


def test_figures_and_report(studies):
    folder = studies[0]
    figures = sorted(p.name for p in (folder / "results" / "figures").glob("*.png"))
    assert figures == sorted(
        f"{name}.png"
        for name in (
            "cv_bars",
            "triangle_count",
            "remeshing",
            "noise",
            "smoothing_series",
            "boundary",
            "diet",
            "energy_render",
            "table1_paper",
            "table2_paper",
            "claims",
            "eps_profile",
            "eps_selection",
            "robustness",
            "protocol_agreement",
            "remeshing_quality",
            "phylo_diet",
        )
    )
    for name in figures:
        assert (folder / "results" / "figures" / name).read_bytes()[:4] == b"\x89PNG"
    done = snakemake(folder, "--report", "results/report.html")
    assert done.returncode == 0, done.stderr[-2000:]
    report = (folder / "results" / "report.html").read_text(errors="ignore")
    for name in ("energy_render.png", "table1_paper.png", "claims.png", "excluded_specimens.csv"):
        assert name in report
    assert "results/views/SPECIMEN.html" in report


def test_every_specimen_has_its_interactive_page(studies):
    views = studies[0] / "results" / "views"
    pages = sorted(p.name for p in views.glob("*.html"))
    assert pages == sorted(
        f"synthetic_{g}_01.html"
        for g in (
            "alouatta",
            "brachyteles",
            "ateles",
            "callicebus",
            "chiropotes",
            "pithecia",
            "saimiri",
        )
    )
    assert (views / "plotly.min.js").stat().st_size > 1_000_000
    for page in pages:
        text = (views / page).read_text()
        assert 'src="plotly.min.js"' in text and "Plotly.newPlot" in text
        assert (views / page).stat().st_size < 3_000_000


def test_the_report_needs_nothing_beyond_the_declared_dependencies():
    # snakemake --report imports pygments, which snakemake does not require: dnekit must.
    from importlib.metadata import requires

    declared = {
        r.split(">")[0].split("=")[0].split("<")[0].strip().lower()
        for r in requires("dnekit")
        if "extra ==" not in r
    }
    assert {"pygments", "snakemake", "plotly", "matplotlib"} <= declared


def test_second_run_does_nothing(studies):
    done = snakemake(studies[0], "--cores", "2", "-n")
    assert done.returncode == 0
    assert "Nothing to be done" in done.stdout + done.stderr


def job_counts(snakemake_output: str) -> dict[str, int]:
    """The 'Job stats' table of a Snakemake dry run, as {rule: count}."""
    lines = snakemake_output.split("Job stats:")[1].splitlines()
    rows = [line.split() for line in lines[3:]]
    return {
        row[0]: int(row[1])
        for row in rows[: next(i for i, r in enumerate(rows) if r[0] == "total")]
    }


def test_adding_a_specimen_runs_only_its_jobs_and_the_aggregates(studies, tmp_path):
    from dnekit import save_ply
    from dnekit.study.synthetic import GENERA, synthetic_molar

    study = tmp_path / "study"
    shutil.copytree(studies[0], study, symlinks=True)  # keeps times and .snakemake records
    save_ply(study / "new.ply", synthetic_molar(GENERA["synthetic_saimiri"][1], 12_000, 3))
    (study / "config" / "specimens.tsv").write_text(
        "specimen_id\tpath\tgenus\tdiet\nnew\tnew.ply\tSaimiri\tinsectivore\n"
    )
    config = study / "config" / "config.yaml"
    config.write_text(config.read_text().replace("use: synthetic", "use: both"))
    done = snakemake(study, "--cores", "2", "-n")
    assert done.returncode == 0, done.stderr[-2000:]
    # The new specimen's jobs (a new genus, so its smoothing too), and what aggregates them.
    # The donor panel (first specimen of each of the first 3 genera) is unchanged, so no
    # other specimen's re-meshing reruns.
    assert job_counts(done.stdout + done.stderr) == {
        "all": 1,
        "diet": 1,
        "diet_inference": 1,
        "eps_profile": 1,
        "phylogeny": 1,
        "figures": 1,
        "noise": 1,
        "prepare": 1,
        "protocols": 1,
        "remeshing": 1,
        "smoothing": 1,
        # Every specimen's check, for which no other specimen's preparation reruns (they
        # wait for it as an ancient input).
        "specimen_checks": 1,
        "specimen_table": 1,
        "tables": 1,
        "triangle_count": 1,
        "view": 1,
    }


def test_bad_sample_sheet_is_reported_row_by_row(tmp_path):
    copy_workflow(tmp_path)
    assert snakemake(tmp_path, "--cores", "1", "-n").returncode == 0  # the sheet is the fault
    (tmp_path / "config" / "specimens.tsv").write_text(
        "specimen_id\tpath\tgenus\tdiet\n"
        "a\tnowhere.ply\tAlouatta\tfolivore\n"
        "a\tnowhere.ply\tAteles\tfrugivore\n"
        "b\tnowhere.ply\tPithecia\tseeds\n"
    )
    config = tmp_path / "config" / "config.yaml"
    config.write_text(config.read_text().replace("use: synthetic", "use: both"))
    done = snakemake(tmp_path, "--cores", "1", "-n")
    assert done.returncode != 0
    message = done.stdout + done.stderr
    assert "line 3 (a): duplicate specimen_id a" in message
    assert "line 4 (b): unknown diet 'seeds'" in message
    assert "line 2 (a): no such file nowhere.ply" in message


HEADER = (
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\n"
)
BAD_FILES = {
    "truncated": (
        HEADER + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
        "truncated",
    ),
    "nan": (
        HEADER + "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n",
        "NaN or infinite coordinates",
    ),
    "point_cloud": (HEADER + "end_header\n0 0 0\n1 0 0\n0 1 0\n", "no faces"),
}


def damaged_specimens(folder: Path) -> dict[str, str]:
    """Specimens a real collection brings, written into `folder`: {specimen id: the problem
    the study's check must name}, and a pinched fold (non-manifold: measured, no problem)."""
    import damaged
    from dnekit import save_ply

    for name, (text, _) in BAD_FILES.items():
        (folder / f"{name}.ply").write_text(text)
    save_ply(folder / "flipped.ply", damaged.flipped_tooth(0.05)[0])
    save_ply(folder / "mobius.ply", damaged.mobius())
    save_ply(folder / "folded.ply", damaged.folded_tooth())
    return {
        **{name: problem for name, (_, problem) in BAD_FILES.items()},
        "flipped": "or set prepare.repair: true",
        "mobius": "the surface is not orientable",
    }


def write_sheet(folder: Path, rows: list[str]) -> None:
    (folder / "config" / "specimens.tsv").write_text(
        "specimen_id\tpath\tgenus\tdiet\n" + "\n".join(rows) + "\n"
    )


def sheet_rows(folder: Path, ids) -> list[str]:
    genera = ["Alouatta", "Ateles", "Pithecia", "Saimiri", "Cebus", "Aotus"]
    return [
        f"{name}\t{folder / (name + '.ply')}\t{genera[k % len(genera)]}\tfrugivore"
        for k, name in enumerate(ids)
    ]


@pytest.mark.xdist_group("workflow_own_studies")
def test_a_study_with_broken_specimens_stops_before_any_job_naming_every_one(tmp_path):
    """Under specimens.on_problem: stop (the default) one step reads every mesh of the sheet
    before any preparation and names every problem of every specimen at once."""
    copy_workflow(tmp_path)
    problems = damaged_specimens(tmp_path)
    write_sheet(tmp_path, sheet_rows(tmp_path, [*problems, "folded"]))
    config = tmp_path / "config" / "config.yaml"
    config.write_text(config.read_text().replace("use: synthetic", "use: real"))
    done = snakemake(tmp_path, "--cores", "2")
    assert done.returncode != 0
    text = done.stdout + done.stderr
    assert f"{len(problems)} of {len(problems) + 1} specimens cannot be used" in text, text[-3000:]
    for specimen, problem in problems.items():
        line = next(line for line in text.splitlines() if line.startswith(f"  {specimen} ("))
        assert problem in line, line
    assert "folded (" not in text  # non-manifold: measured, with a warning
    assert "specimens.on_problem: exclude" in text
    # Nothing ran: no preparation, no result.
    assert not (tmp_path / "resources" / "prepared").exists()
    assert not (tmp_path / "results").exists()


@pytest.mark.xdist_group("workflow_own_studies")
def test_prepare_repair_repairs_each_specimen_first_and_records_it(tmp_path):
    """With prepare.repair, flipped faces are no problem for the check: every specimen is
    repaired first, every experiment reads the repair, and the changes are recorded."""
    import damaged
    from dnekit import load_mesh, save_ply
    from dnekit.metrics.dne import dne

    copy_workflow(tmp_path)
    flipped, count = damaged.flipped_tooth(0.05)
    save_ply(tmp_path / "flipped.ply", flipped)
    save_ply(tmp_path / "tooth.ply", damaged.tooth())
    save_ply(tmp_path / "folded.ply", damaged.folded_tooth())
    write_sheet(tmp_path, sheet_rows(tmp_path, ["flipped", "tooth", "folded"]))
    config = tmp_path / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["specimens"]["use"] = "real"
    settings["prepare"]["repair"] = True
    config.write_text(yaml.safe_dump(settings))
    prepared = [f"resources/prepared/{name}.ply" for name in ("flipped", "tooth")]
    done = snakemake(tmp_path, "--cores", "2", "results/specimen_checks.csv", *prepared)
    assert done.returncode == 0, done.stderr[-3000:]
    checks = pd.read_csv(tmp_path / "results" / "specimen_checks.csv").set_index("specimen_id")
    assert checks.loc["flipped", "repairs"] == f"{count:,} flipped faces turned back"
    assert checks.loc["folded", "repairs"].startswith("1 non-manifold edge split")
    assert checks.loc["tooth", "repairs"] == "nothing to repair"
    assert (checks.status == "used").all() and checks.loc["flipped", "measurable"] == 0
    # The flipped tooth, repaired and prepared, is the tooth prepared.
    first, second = (load_mesh(tmp_path / path) for path in prepared)
    assert dne(first).dne == pytest.approx(dne(second).dne, rel=1e-9)


@pytest.mark.xdist_group("workflow_own_studies")
def test_prepare_protocol_prepares_every_specimen_by_the_protocol(tmp_path):
    """prepare.protocol: each specimen's prepared mesh is the protocol's steps applied to the
    mesh as given; an unknown protocol stops the workflow before any job."""
    from conftest import data_mesh
    from dnekit import load_mesh, save_ply
    from dnekit.prep.protocols import apply_protocol

    copy_workflow(tmp_path)
    for name in ("signdne_high", "signdne_normal"):
        save_ply(tmp_path / f"{name}.ply", load_mesh(data_mesh(f"{name}.ply")))
    write_sheet(tmp_path, sheet_rows(tmp_path, ["signdne_high", "signdne_normal"]))
    config = tmp_path / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["specimens"]["use"] = "real"
    settings["prepare"]["protocol"] = "nobody2026"
    config.write_text(yaml.safe_dump(settings))
    prepared = [f"resources/prepared/{name}.ply" for name in ("signdne_high", "signdne_normal")]
    done = snakemake(tmp_path, "--cores", "2", *prepared)
    assert done.returncode != 0
    assert "prepare.protocol: unknown protocol 'nobody2026'; choose one of shan2019" in (
        done.stderr
    )
    assert not (tmp_path / "resources" / "prepared").exists()
    settings["prepare"]["protocol"] = "devries2024"
    config.write_text(yaml.safe_dump(settings))
    done = snakemake(tmp_path, "--cores", "2", *prepared)
    assert done.returncode == 0, done.stderr[-3000:]
    for name, path in zip(("signdne_high", "signdne_normal"), prepared, strict=True):
        expected, _ = apply_protocol(load_mesh(tmp_path / f"{name}.ply"), "devries2024")
        written = load_mesh(tmp_path / path)
        assert written.n_faces == expected.n_faces
        assert np.allclose(written.vertices, expected.vertices, rtol=0, atol=1e-6)


@pytest.mark.xdist_group("workflow_own_studies")
def test_prepare_cut_cuts_every_specimen_first_and_a_bad_plane_stops_the_study(tmp_path):
    """prepare.cut: each specimen is cut by the plane (`dnekit prep cut`) before it is
    cleaned and decimated; a plane that cannot be read stops the workflow before any job."""
    from conftest import data_mesh
    from dnekit import load_mesh, save_ply
    from dnekit.prep.cutting import kept_side

    copy_workflow(tmp_path)
    save_ply(tmp_path / "tooth.ply", load_mesh(data_mesh("molar_Tooth.ply")))
    write_sheet(tmp_path, sheet_rows(tmp_path, ["tooth"]))
    config = tmp_path / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["specimens"]["use"] = "real"
    settings["prepare"]["cut"] = {"plane": "q=1"}
    config.write_text(yaml.safe_dump(settings))
    prepared = tmp_path / "resources" / "prepared" / "tooth.ply"
    done = snakemake(tmp_path, "--cores", "2", "resources/prepared/tooth.ply")
    assert done.returncode != 0 and "prepare.cut: a plane is x=H" in done.stderr
    assert not prepared.exists()
    settings["prepare"]["cut"] = {"plane": "z=1.0", "keep": "above"}
    settings["prepare"]["analysis_faces"] = 100000  # no decimation: the cut itself
    config.write_text(yaml.safe_dump(settings))
    done = snakemake(tmp_path, "--cores", "2", "resources/prepared/tooth.ply")
    assert done.returncode == 0, done.stderr[-3000:]
    from dnekit import clean_mesh

    crown, _ = kept_side(load_mesh(tmp_path / "tooth.ply"), "z=1.0")
    written = load_mesh(prepared)
    assert written.vertices[:, 2].min() >= 1.0 - 1e-9
    # the prepared crown is the cut's, cleaned as every specimen is
    assert crown.n_faces > written.n_faces == clean_mesh(crown, warn_components=False).n_faces


@pytest.mark.xdist_group("workflow_own_studies")
def test_a_second_surface_in_the_sheet_gives_the_enamel_thickness_and_both_surfaces_metrics(
    tmp_path,
):
    """The sheet's `edj_path`: results/paired_surfaces.csv holds, for each specimen with one,
    `dnekit thickness`'s values and `dnekit metrics`' of both surfaces; a specimen without
    one has no row, and a missing second file is named before any job."""
    import dnekit
    from dnekit import load_mesh, save_ply
    from dnekit.mesh.rvcg import rvcg_read
    from dnekit.metrics.thickness import thickness

    copy_workflow(tmp_path)
    doolkit = ROOT / "tests" / "data" / "doolkit"
    oes = doolkit / "doolkit_Pongo_pygmaeus_SMF-1117_EM_50k.ply"
    edj = doolkit / "doolkit_Pongo_pygmaeus_SMF-1117_DE_50k.ply"
    save_ply(
        tmp_path / "other.ply", load_mesh(ROOT / "tests" / "data" / "meshes" / "molar_Tooth.ply")
    )
    sheet = tmp_path / "config" / "specimens.tsv"
    sheet.write_text(
        "specimen_id\tpath\tgenus\tdiet\tedj_path\n"
        f"pongo\t{oes}\tPongo\tfrugivore\t{tmp_path / 'missing.ply'}\n"
        f"other\t{tmp_path / 'other.ply'}\tAteles\tfrugivore\t\n"
    )
    config = tmp_path / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["specimens"]["use"] = "real"
    config.write_text(yaml.safe_dump(settings))
    done = snakemake(tmp_path, "--cores", "2", "results/paired_surfaces.csv")
    assert (
        done.returncode != 0
        and "no such file" in done.stderr
        and "missing.ply (edj_path)" in done.stderr
    )
    sheet.write_text(sheet.read_text().replace(str(tmp_path / "missing.ply"), str(edj)))
    done = snakemake(tmp_path, "--cores", "2", "results/paired_surfaces.csv")
    assert done.returncode == 0, done.stderr[-3000:]
    table = pd.read_csv(tmp_path / "results" / "paired_surfaces.csv")
    assert table.specimen_id.tolist() == ["pongo"]
    expected = thickness(rvcg_read(load_mesh(oes)), rvcg_read(load_mesh(edj)))
    assert table.thickness_mean[0] == pytest.approx(expected.mean, rel=1e-12)
    assert table.thickness_max[0] == pytest.approx(expected.maximum, rel=1e-12)
    both = dnekit.measure([oes, edj], ["ariadne", "dne", "rfi", "opcr"], orient="cervix")
    for k, surface in enumerate(("oes", "edj")):
        for column in ("ariadne_0.08", "dne", "rfi", "opcr"):
            assert table[f"{surface}_{column}"][0] == pytest.approx(
                float(both[column][k]), rel=1e-12
            )


REAL_SPECIMENS = {  # file of tests/data/meshes: (genus, diet)
    "Colobus_guereza_1938-9-9-4.ply": ("Colobus", "folivore"),
    "Theropithecus_gelada_1963-58.ply": ("Theropithecus", "folivore"),
    "Cercocebus_atys_89373.ply": ("Cercocebus", "hard-object"),
    "Cercopithecus_mitis_452554.ply": ("Cercopithecus", "frugivore"),
    "callicebus_ariadne.ply": ("Callicebus", "frugivore"),
    "molar_Tooth.ply": ("Chlorocebus", ""),  # diet left blank: to be classified
}


@pytest.mark.xdist_group("workflow_own_studies")
def test_real_specimens_from_the_sample_sheet_run_end_to_end(tmp_path):
    from conftest import data_mesh

    rows = [
        f"{name.split('.')[0]}\t{data_mesh(name)}\t{genus}\t{diet}"
        for name, (genus, diet) in REAL_SPECIMENS.items()
    ]
    copy_workflow(tmp_path)
    # A real collection's broken files beside them, left out (specimens.on_problem:
    # exclude) and listed with their reasons; every table is built from the six teeth.
    problems = damaged_specimens(tmp_path)
    write_sheet(tmp_path, rows + sheet_rows(tmp_path, problems))
    config = tmp_path / "config" / "config.yaml"
    # With a plugin of one's own (tests/plugins): a metric and an experiment registered on
    # import reach every table, with no other change to the workflow.
    settings = yaml.safe_load(config.read_text())
    settings["specimens"]["use"] = "real"
    settings["specimens"]["on_problem"] = "exclude"
    settings["plugins"] = ["dnekit_example_plugin"]
    settings["experiments"]["scaling"] = {"factors": [1.0, 3.0], "bandwidths": [0.08]}
    config.write_text(yaml.safe_dump(settings))
    done = snakemake(tmp_path, "--cores", "2", env={"PYTHONPATH": str(ROOT / "tests" / "plugins")})
    assert done.returncode == 0, done.stderr[-3000:]
    results = tmp_path / "results"
    table1 = pd.read_csv(results / "table1_robustness_cv.csv").set_index("metric")
    assert "scaling_teeth" in table1.columns and "crown_height" in table1.index
    # Height scales with size, the dimensionless metrics do not (to the decimation's noise).
    assert table1.loc["crown_height", "scaling_teeth"] == pytest.approx(
        np.std([1, 3], ddof=1) / 2, rel=1e-6
    )
    assert table1.loc["dne", "scaling_teeth"] < 1e-6
    scaling_cv = pd.read_csv(results / "supplementary_cv_scaling.csv")
    assert scaling_cv.specimen_id.nunique() == 6
    ranking = pd.read_csv(results / "robustness.csv")
    assert "scaling" in set(ranking.perturbation)
    # Every job wrote its log: the prepare and experiment scripts say what they did.
    log = (tmp_path / "logs" / "scaling" / "molar_Tooth.log").read_text()
    assert "specimen molar_Tooth, scaling: started" in log and "rows" in log
    assert "faces read" in (tmp_path / "logs" / "prepare" / "molar_Tooth.log").read_text()
    metrics = pd.read_csv(tmp_path / "results" / "metrics.csv")
    teeth = metrics[~metrics.specimen_id.str.startswith("synthetic_sin_surface")]
    assert set(teeth.source) == {"real"} and teeth.specimen_id.nunique() == 6
    assert np.isfinite(teeth.value).all() and (teeth.value > 0).all()
    # Real scans of ~10,000 faces decimated to 8k, 4k and 2k: DNE moves more than ariaDNE.
    cv = pd.read_csv(tmp_path / "results" / "supplementary_cv_triangle_count.csv")
    assert (cv.n == 3).all()
    by_metric = cv.pivot(index="specimen_id", columns="metric", values="cv")
    assert (by_metric.dne > by_metric["ariadne_0.08"]).all()
    tukey = pd.read_csv(tmp_path / "results" / "table3_tukey.csv")
    assert sorted(tukey.diet_pair) == ["Fo-Fr", "Fo-H", "Fr-H"]
    # The specimen of unknown diet has every metric, is left out of the fits, is classified.
    assert set(teeth[teeth.specimen_id == "molar_Tooth"].experiment) >= {
        "triangle_count",
        "remeshing",
        "noise",
        "diet",
        "eps_profile",
    }
    accuracy = pd.read_csv(tmp_path / "results" / "diet_accuracy.csv")
    assert (accuracy.n == 5).all() and len(accuracy) == 3
    predicted = pd.read_csv(tmp_path / "results" / "diet_inference.csv")
    assert set(predicted.specimen_id) == {"molar_Tooth"} and len(predicted) == 3
    assert set(predicted.predicted_diet) <= {"folivore", "frugivore", "hard-object"}
    probabilities = predicted[[c for c in predicted.columns if c.startswith("p_")]]
    np.testing.assert_allclose(probabilities.sum(axis=1), 1.0, rtol=1e-9)
    profile = pd.read_csv(tmp_path / "results" / "eps_profile.csv")
    assert profile.groupby("specimen_id").size().eq(5).all()
    assert "molar_Tooth" in summary_text(tmp_path)
    assert "real specimens from config/specimens.tsv" in summary_text(tmp_path)

    def text_table(name):  # a specimen may be called "nan"
        return pd.read_csv(results / name, dtype=str, keep_default_na=False)

    excluded = text_table("excluded_specimens.csv").set_index("specimen_id")
    assert set(excluded.index) == set(problems)
    for specimen, problem in problems.items():
        assert problem in excluded.loc[specimen, "problems"]
    checks = text_table("specimen_checks.csv").set_index("specimen_id")
    assert len(checks) == 6 + len(problems)
    assert set(checks.index[checks.status == "excluded"]) == set(problems)
    assert (checks.loc[checks.status == "used", "measurable"] == "1").all()
    summary = summary_text(tmp_path)
    assert f"**{len(problems)} specimens of the sample sheet are left out**" in summary
    assert summary.index("left out") < summary.index("## Robustness of every metric")


def summary_text(folder):
    return (folder / "results" / "summary.md").read_text()


def test_every_problem_of_the_configuration_is_reported_at_once(tmp_path):
    copy_workflow(tmp_path)
    config = tmp_path / "config" / "config.yaml"
    settings = yaml.safe_load(config.read_text())
    settings["experiments"]["noise"]["replicates"] = -1
    settings["distance"] = "manhattan"
    config.write_text(yaml.safe_dump(settings))
    done = snakemake(tmp_path, "-n")
    assert done.returncode != 0
    text = done.stdout + done.stderr
    assert "the configuration (config/config.yaml" in text and "2 problems" in text, text[-2000:]
    assert "distance: 'manhattan' is not one of ['geodesic', 'euclidean']" in text
    assert "experiments.noise.replicates: -1 is less than the minimum of" in text


def test_the_paper_profile_leaves_the_new_experiments_to_the_contrast_profile(tmp_path):
    copy_workflow(tmp_path)
    paper = snakemake(tmp_path, "--workflow-profile", "workflow/profiles/paper", "-n")
    assert paper.returncode == 0, paper.stderr[-2000:]
    counts = job_counts(paper.stdout + paper.stderr)
    assert counts["noise"] == 70 and "protocols" not in counts
    assert "remeshing_quality" not in counts
    contrast = snakemake(tmp_path, "--workflow-profile", "workflow/profiles/contrast", "-n")
    assert contrast.returncode == 0, contrast.stderr[-2000:]
    counts = job_counts(contrast.stdout + contrast.stderr)
    # Every specimen under every protocol; the sweep on the first of each of the 7 genera.
    assert counts["protocols"] == 70 and counts["remeshing_quality"] == 7
    assert counts["noise"] == 70
