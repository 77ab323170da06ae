"""results/summary.md and the tables it is built from, on a hand-made study (no workflow)."""

import numpy as np
import pandas as pd
import pytest

from dnekit import provenance
from dnekit.study import claims, summary, tables
from dnekit.study.experiments import AFFECTED_COLUMNS, METRIC_COLUMNS, TRANSFER_COLUMNS

SPECIMENS = pd.DataFrame(
    {
        "specimen_id": ["a", "b", "c", "d"],
        "path": ["a.ply", "b.ply", "c.ply", "d.ply"],
        "genus": ["Ga", "Gb", "Gc", "Gd"],
        "diet": ["folivore", "folivore", "frugivore", "unknown"],
        "source": ["real"] * 4,
    }
)
CONFIG = {
    "distance": "geodesic",
    "experiments": {
        "triangle_count": {"levels": [2000, 1000]},
        "remeshing": {"method": "isotropic", "replicates": 2},
        "noise": {"replicates": 2, "amplitude": 0.003, "frame": "unit_area"},
        "sin_surface": {"surfaces": 2, "noisy_copies": 2, "constructions": ["literal"]},
    },
}


def hand_made_rows() -> pd.DataFrame:
    rng = np.random.default_rng(3)
    rows = []
    variants = {
        "triangle_count": ["2000_faces", "1000_faces"],
        "remeshing": ["r0", "r1"],
        "noise": ["n0", "n1"],
        "diet": ["prepared"],
    }
    for k, specimen in enumerate(SPECIMENS.specimen_id):
        for experiment, names in variants.items():
            for replicate, variant in enumerate(names):
                for metric, bandwidth, base in (("ariadne", 0.08, 0.05), ("dne", np.nan, 200.0)):
                    value = base * (1 + 0.1 * k) * (1 + 0.01 * rng.standard_normal())
                    rows.append(
                        (specimen, experiment, variant, replicate, metric, bandwidth, value)
                    )
        for variant in ("raw", "hc_laplacian", "taubin"):
            for metric, bandwidth, base in (("ariadne", 0.08, 0.05), ("dne", np.nan, 200.0)):
                factor = 1.0 if variant == "raw" else (0.97 if metric == "ariadne" else 0.6)
                rows.append((specimen, "smoothing", variant, 0, metric, bandwidth, base * factor))
    for iterations in (0, 20, 40):
        for metric, bandwidth, base in (("ariadne", 0.08, 0.05), ("dne", np.nan, 200.0)):
            rows.append(
                (
                    "a",
                    "smoothing_series",
                    str(iterations),
                    0,
                    metric,
                    bandwidth,
                    base * (1 - 0.001 * iterations),
                )
            )
    return pd.DataFrame(rows, columns=METRIC_COLUMNS)


@pytest.fixture(scope="module")
def study():
    metrics = tables.combine_rows([hand_made_rows()], SPECIMENS)
    transfers = pd.DataFrame(columns=TRANSFER_COLUMNS)
    affected = pd.DataFrame(
        [("synthetic_sin_surface", "remeshing", 0, 0.08, 0.004, 0)], columns=AFFECTED_COLUMNS
    )
    boundary = pd.DataFrame(
        {
            "specimen_id": "a",
            "face": [0, 1, 0, 1],
            "metric": ["ariadne", "ariadne", "dne", "dne"],
            "relative_energy": [1.1, 0.9, 3.0, 0.2],
        }
    )
    return tables.study_tables(metrics, transfers, affected, boundary)


def test_every_table_of_results_is_built(study):
    assert {
        "metrics",
        "table1_robustness_cv",
        "supplementary_cv_triangle_count",
        "supplementary_cv_remeshing",
        "supplementary_cv_noise",
        "table2_smoothing",
        "smoothing_series",
        "robustness",
        "anova",
        "table3_tukey",
    } <= set(study)
    table1 = study["table1_robustness_cv"].set_index("metric")
    assert list(table1.columns) == ["triangle_count_teeth", "remeshing_teeth", "noise_teeth"]
    # The CV of a specimen is sd / mean over its variants, and Table 1 their mean.
    cv = study["supplementary_cv_noise"]
    rows = study["metrics"].query("experiment == 'noise' and metric == 'dne'")
    by_specimen = rows.groupby("specimen_id").value.agg(lambda v: v.std(ddof=1) / v.mean())
    assert cv[cv.metric == "dne"].set_index("specimen_id").cv.to_dict() == pytest.approx(
        by_specimen.to_dict()
    )
    assert table1.loc["dne", "noise_teeth"] == pytest.approx(by_specimen.mean())
    # The unknown diet is left out of the ANOVA: two diets, one F test per metric.
    assert set(study["anova"].metric) == {"ariadne_0.08", "dne"}
    assert (study["anova"].df_between == 1).all()
    assert list(study["table3_tukey"].diet_pair) == ["Fo-Fr"]


def test_the_summary_page_holds_every_section_and_the_provenance(study, tmp_path):
    paper = {
        "source": "Shan et al. (2019)",
        "table1": {"dne": {"noise_teeth": 0.5}},
        "table2": {},
        "table3": {"Fo-Fr": {"dne": None}},
    }
    table1 = study["table1_robustness_cv"].set_index("metric")
    tukey = study["table3_tukey"].set_index("diet_pair")
    findings = claims.all_claims(
        {},
        table1,
        study["table2_smoothing"],
        study["smoothing_series"],
        study["boundary_energy"],
        study["anova"],
        tukey,
        paper,
    )
    ours = {
        "table1": table1,
        "table2": tables.table2_by_genus(study["table2_smoothing"], SPECIMENS),
        "table3": tukey,
    }
    beside, note = summary.published_tables(ours, paper, "paper.yaml")
    assert "1 of its 2 cells are filled in" in note
    assert beside["table1"].set_index("metric").loc["dne", "noise_teeth_paper"] == 0.5
    diet = {
        "chosen": pd.DataFrame({"criterion": ["bic"], "bandwidth": [0.08]}),
        "accuracy": pd.DataFrame({"model": ["a"], "accuracy": [0.75]}),
        "by_metric": pd.DataFrame({"metric": ["dne"], "accuracy": [0.5]}),
        "predictions": pd.DataFrame({"specimen_id": ["d"], "predicted_diet": ["folivore"]}),
    }
    (tmp_path / "dnekit-lock.sha256").write_text("ab" * 32 + "\n")
    assert provenance.lock_digest(tmp_path) == "ab" * 32
    assert provenance.lock_digest(tmp_path / "absent").startswith("none")
    page = summary.summary_markdown(
        study, findings, beside, note, SPECIMENS, CONFIG, diet, provenance.provenance("0123")
    )
    for heading in (
        "# ariaDNE robustness study: summary",
        "## Robustness of every metric to mesh preparation",
        "## The paper's findings, checked",
        "## Table 1: mean coefficient",
        "## Table 3: Tukey HSD",
        "## Beyond the paper",
    ):
        assert heading in page, heading
    assert "Specimens: 4 (real); real specimens from config/specimens.tsv." in page
    assert "requirements.lock sha256" in page
    assert "config hash 0123." in page
    assert f"{(findings.holds == 'yes').sum()} of {len(findings)} claims hold" in page
    assert "| d | folivore |" in page


def test_the_config_hash_is_stable_and_sees_every_change():
    assert provenance.config_hash(CONFIG) == provenance.config_hash(dict(CONFIG))
    assert provenance.config_hash(CONFIG) != provenance.config_hash(
        {**CONFIG, "distance": "euclidean"}
    )
