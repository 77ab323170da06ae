from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dnekit import Mesh, ParameterError
from dnekit.mesh.shapes import grid, icosphere
from dnekit.metrics.registry import METRICS
from dnekit.study.experiments import measure, replicate_seed
from dnekit.study.experiments.perturbations import noise, triangle_count
from dnekit.study.tables import (
    anova_and_tukey,
    beside_published,
    coefficients_of_variation,
    count_published,
    robustness,
    robustness_wide,
    table1,
    table2,
    table2_by_genus,
    unmatched_published,
)


def rows(experiment, specimen, values, metric="dne", bandwidth=np.nan, variants=None):
    variants = variants or [f"v{i}" for i in range(len(values))]
    return [
        {
            "specimen_id": specimen,
            "experiment": experiment,
            "variant": v,
            "replicate": i,
            "metric": metric,
            "bandwidth": bandwidth,
            "value": x,
        }
        for i, (v, x) in enumerate(zip(variants, values, strict=True))
    ]


def test_replicate_seeds_are_stable_and_distinct():
    assert replicate_seed(5, "tooth", 0) == replicate_seed(5, "tooth", 0)
    seeds = {replicate_seed(5, s, r) for s in ("a", "b") for r in range(50)}
    assert len(seeds) == 100
    assert replicate_seed(5, "tooth", 0) != replicate_seed(6, "tooth", 0)


def test_coefficient_of_variation_and_percent_change_by_hand():
    metrics = pd.DataFrame(
        rows("noise", "t", [10.0, 12.0, 11.0])
        + rows("noise", "t", [1.0, 1.0, 1.0], "ariadne", 0.08)
    )
    cv = coefficients_of_variation(metrics, "noise").set_index("metric")
    assert cv.loc["dne", "cv"] == pytest.approx(1.0 / 11.0)  # sd 1 (n - 1), mean 11
    assert cv.loc["dne", "max_percent_change"] == pytest.approx(20.0)
    assert cv.loc["ariadne_0.08", "cv"] == 0
    assert list(table1(metrics).columns) == ["noise_teeth"]


def test_table2_divides_by_the_raw_value():
    metrics = pd.DataFrame(
        rows(
            "smoothing", "t", [10.0, 5.0, 8.0, 9.0], variants=["raw", "laplacian", "hc", "fairing"]
        )
    )
    row = table2(metrics).iloc[0]
    assert (row.raw, row.laplacian_over_raw, row.hc_over_raw) == (10.0, 0.5, 0.8)
    assert row.cov_smoothed == pytest.approx(np.std([5, 8, 9], ddof=1) / np.mean([5, 8, 9]))


def test_anova_and_tukey_layout_follows_table_3():
    rng = np.random.default_rng(0)
    values = pd.DataFrame(
        {
            "diet": np.repeat(["folivore", "frugivore", "hard-object", "insectivore"], 10),
            "metric_label": "dne",
            "value": np.repeat([5.0, 1.0, 1.02, 4.0], 10) + rng.normal(0, 0.3, 40),
        }
    )
    anova, tukey = anova_and_tukey(values)
    assert anova.loc[0, "p"] < 1e-10 and anova.loc[0, "df_between"] == 3
    assert list(tukey.index) == ["Fo-Fr", "Fo-H", "Fo-I", "Fr-H", "Fr-I", "H-I"]
    assert tukey.loc["Fr-H", "dne"] > 0.05 > tukey.loc["Fo-Fr", "dne"]


def test_noise_experiment_rows_are_seeded():
    mesh = Mesh(*icosphere(2), path="ball.ply")
    # A closed surface has no crown to turn upright: only the metrics that need no
    # orientation are measured on it, and the others are named in a warning.
    with pytest.warns(UserWarning, match="ball.ply: a closed surface: rfi, opcr, opc"):
        first = noise(mesh, "ball", 2, 3, 0.003, "unit_area", [0.1], "euclidean")
    again = noise(mesh, "ball", 2, 3, 0.003, "unit_area", [0.1], "euclidean")
    assert first == again
    free = {name for name, metric in METRICS.items() if not metric.needs_orientation}
    assert free == {"ariadne", "dne", "arc"}
    assert {r["metric"] for r in first} == free and len(first) == 2 * len(free)


def test_every_metric_of_the_registry_is_measured_on_an_open_crown():
    vertices, faces = grid(12)
    vertices[:, 2] = np.exp(-6 * ((vertices[:, 0] - 0.5) ** 2 + (vertices[:, 1] - 0.4) ** 2))
    vertices[:, 2] += 0.05 * np.sin(9 * vertices[:, 0])
    measured = measure(Mesh(vertices, faces), [0.06, 0.1], "euclidean")
    labels = [label for label, _, _ in measured]
    expected = [
        label
        for metric in METRICS.values()
        if metric.name != "ariadne"
        for label in metric.labels()
    ]
    assert labels == ["ariadne", "ariadne", *expected]
    assert all(np.isfinite(value) for _, _, value in measured)
    # The orientation-dependent ones are measured on the crown turned by its margin.
    turned = Mesh(vertices[:, [1, 0, 2]] * [1, 1, -1], faces)  # upside down, turned
    again = dict((label, value) for label, _, value in measure(turned, [0.1], "euclidean"))
    ours = dict((label, value) for label, _, value in measured)
    for label in ("slope", "rfi", "inclination", "gamma"):
        assert again[label] == pytest.approx(ours[label], rel=1e-6), label
    # A metric undefined on a mesh is NaN, said, and the others are still measured.
    gentle = Mesh(vertices * [1, 1, 0.1], faces, path="worn.ply")
    with pytest.warns(UserWarning, match="gamma is undefined here, left out .*worn.ply"):
        values = {label: value for label, _, value in measure(gentle, [0.1], "euclidean")}
    assert np.isnan(values["gamma"]) and np.isfinite(values["slope"])


def test_published_values_sit_beside_ours_and_missing_ones_stay_visible():
    ours = pd.DataFrame(
        {"noise_teeth": [0.01, 0.2], "extra": [1.0, 2.0]},
        index=pd.Index(["ariadne_0.08", "dne"], name="metric"),
    )
    published = {
        "ariadne_0.08": {"noise_teeth": 0.012},
        "dne": {"noise_teeth": None},
        "rfi": {"noise_teeth": 0.5},
    }
    table = beside_published(ours, published)
    assert list(table.columns) == ["noise_teeth", "noise_teeth_paper", "extra", "extra_paper"]
    assert table.loc["ariadne_0.08", "noise_teeth_paper"] == 0.012
    assert np.isnan(table.loc["dne", "noise_teeth_paper"])
    assert table.extra_paper.isna().all() and table.extra.tolist() == [1.0, 2.0]
    assert list(table.index) == ["ariadne_0.08", "dne"]
    assert count_published(published) == (2, 3)
    assert unmatched_published(ours, published) == ["rfi / noise_teeth"]


def test_table2_rows_are_named_by_genus_with_synthetic_genera_beside_real_ones():
    table = pd.DataFrame(
        {
            "specimen_id": ["synthetic_alouatta_01", "T1"],
            "metric": ["dne", "ariadne_0.08"],
            "cov_smoothed": [0.1, 0.2],
        }
    )
    specimens = pd.DataFrame(
        {"specimen_id": ["synthetic_alouatta_01", "T1"], "genus": ["synthetic_alouatta", "Saimiri"]}
    )
    named = table2_by_genus(table, specimens)
    assert list(named.index) == ["Alouatta dne", "Saimiri ariadne_0.08"]
    assert named.cov_smoothed.tolist() == [0.1, 0.2]


def test_the_shipped_paper_values_file_is_valid_and_names_our_rows():
    import yaml
    from snakemake.utils import validate

    root = Path(__file__).resolve().parents[1]
    paper = yaml.safe_load((root / "config" / "paper_values.yaml").read_text())
    validate(paper, str(root / "workflow" / "schemas" / "paper_values.schema.yaml"))
    assert set(paper["table3"]) == {"Fo-Fr", "Fo-H", "Fo-I", "Fr-H", "Fr-I", "H-I"}
    assert set(paper["table1"]) == {
        "ariadne_0.04",
        "ariadne_0.06",
        "ariadne_0.08",
        "ariadne_0.1",
        "dne",
    }
    assert len(paper["table2"]) == 14


def test_triangle_count_leaves_out_levels_above_the_mesh_and_says_so():
    mesh = Mesh(*icosphere(3))  # 1280 faces
    with pytest.warns(UserWarning, match=r"ball has 1280 faces: triangle-count levels \[2000\]"):
        rows = triangle_count(mesh, "ball", [2000, 1280, 640], [0.1], "euclidean")
    assert sorted({r["variant"] for r in rows}) == ["1280_faces", "640_faces"]
    with pytest.raises(ParameterError, match="ball has 1280 faces"):
        triangle_count(mesh, "ball", [5000, 640], [0.1], "euclidean")


def test_robustness_ranks_every_metric_under_every_perturbation_by_hand():
    table = pd.DataFrame(
        {"triangle_count_teeth": [0.02, 0.3, 0.001], "noise_teeth": [0.01, 0.05, np.nan]},
        index=pd.Index(["ariadne_0.08", "dne", "slope"], name="metric"),
    )
    smoothing = pd.DataFrame(
        {
            "specimen_id": ["a", "a", "b", "b"],
            "metric": ["ariadne_0.08", "dne"] * 2,
            "cov_smoothed": [0.01, 0.2, 0.03, 0.4],
        }
    )
    series = pd.DataFrame(
        {
            "specimen_id": "a",
            "metric": ["dne"] * 3 + ["ariadne_0.08"] * 3,
            "value": [1.0, 2.0, 3.0, 10.0, 10.0, 10.0],
        }
    )
    ranking = robustness(table, smoothing, series)
    triangle = ranking[ranking.perturbation == "triangle_count"]
    assert triangle.metric.tolist() == ["slope", "ariadne_0.08", "dne"]
    assert triangle.over_ariadne.tolist() == pytest.approx([0.05, 1.0, 15.0])
    # A metric a perturbation lacks (slope's noise) is left out of that ranking only.
    assert ranking[ranking.perturbation == "noise"].metric.tolist() == ["ariadne_0.08", "dne"]
    smoothed = ranking[ranking.perturbation == "smoothing"].set_index("metric").mean_cv
    assert smoothed["ariadne_0.08"] == pytest.approx(0.02) and smoothed["dne"] == pytest.approx(0.3)
    spread = ranking[ranking.perturbation == "smoothing_series"].set_index("metric").mean_cv
    assert spread["ariadne_0.08"] == 0 and spread["dne"] == pytest.approx(0.5)
    wide = robustness_wide(ranking).set_index("metric")
    assert list(wide.index) == ["ariadne_0.08", "dne", "slope"]
    assert wide.loc["ariadne_0.08", "mean_rank"] == pytest.approx((2 + 1 + 1 + 1) / 4)
    assert np.isnan(wide.loc["slope", "mean_rank"])  # not ranked under every perturbation
