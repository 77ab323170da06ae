"""Re-meshing of controlled quality: fold injection makes the folds it is asked for, and the
sweep's tables on constructed rows."""

import math

import numpy as np
import pandas as pd
import pytest

from conftest import data_mesh
from dnekit import Mesh, clean_mesh, load_mesh
from dnekit.mesh.geometry import boundary_edges
from dnekit.prep import decimate
from dnekit.prep.correspondence import _signed_areas, best_turn, crown_map, inject_folds, transfer
from dnekit.study.fold_sweep import crossing, one_outlier_factor, paper_contrast, quality_table


def prepared(name):
    clean = clean_mesh(load_mesh(data_mesh(name)), warn_components=False)
    return Mesh(clean.vertices / clean.scale + clean.center, clean.faces, path=name)


@pytest.fixture(scope="module")
def pair():
    target = prepared("callicebus_ariadne.ply")
    donor = decimate(prepared("Cercocebus_atys_89373.ply"), 6000)
    return target, donor


@pytest.mark.parametrize("count", [0, 1, 7, 60, 180])
def test_inject_folds_flips_exactly_the_requested_triangles_and_never_the_rim(pair, count):
    _, donor = pair
    disk = crown_map(donor, "donor")
    rim = np.zeros(len(disk.uv), dtype=bool)
    rim[boundary_edges(disk.faces).reshape(-1)] = True
    moved, made = inject_folds(disk.uv, disk.faces, count, seed=5, fixed=rim)
    orientation = np.sign(_signed_areas(disk.uv, disk.faces).sum())
    before = orientation * _signed_areas(disk.uv, disk.faces) <= 0
    after = orientation * _signed_areas(moved, disk.faces) <= 0
    assert made == count == int(after.sum() - before.sum())
    assert np.array_equal(moved[rim], disk.uv[rim])
    assert (np.linalg.norm(moved, axis=1) <= 1 + 1e-12).all()
    again, _ = inject_folds(disk.uv, disk.faces, count, seed=5, fixed=rim)
    assert np.array_equal(moved, again)  # seeded
    if count == 0:
        assert np.array_equal(moved, disk.uv)


@pytest.mark.parametrize("method", ["stretch", "harmonic"])
def test_injected_folds_are_folded_on_the_surface(pair, method):
    target, donor = pair
    target_map, donor_map = crown_map(target, "target", method), crown_map(donor, "donor", method)
    turn = best_turn(donor_map, target_map)
    plain = transfer(donor_map, target_map, turn=turn)
    assert plain.n_injected_folds == 0
    # The same transfer as without a turn given (the re-meshing experiment's).
    assert np.array_equal(plain.mesh.vertices, transfer(donor_map, target_map).mesh.vertices)
    for fraction in (0.003, 0.01, 0.03):
        folds = round(fraction * donor.n_faces)
        moved = transfer(donor_map, target_map, folds=folds, seed=3, turn=turn)
        assert moved.n_injected_folds == folds
        assert moved.mesh.n_faces == donor.n_faces
        extra = moved.n_folded_faces - plain.n_folded_faces
        assert abs(extra - folds) <= 0.15 * folds + 3, (fraction, extra)


def quality_rows():
    """One specimen, one metric; its own mesh 10, two donors at two levels of one map."""
    rows = [("self", 0, 10.0), ("stretch@0", 1, 11.0), ("stretch@0", 2, 9.0)]
    rows += [("stretch@0.01", 1, 20.0), ("stretch@0.01", 2, 40.0)]
    metrics = pd.DataFrame(
        [
            {
                "specimen_id": "a",
                "experiment": "remeshing_quality",
                "variant": variant,
                "replicate": replicate,
                "metric": "dne",
                "bandwidth": np.nan,
                "value": value,
            }
            for variant, replicate, value in rows
        ]
    )
    transfers = pd.DataFrame(
        {
            "specimen_id": "a",
            "donor_id": ["b", "c", "b", "c"],
            "map": "stretch",
            "fold_level": [0, 0, 0.01, 0.01],
            "fold_fraction": [0.0, 0.002, 0.011, 0.013],
            "hausdorff_over_diagonal": [0.01, 0.03, 0.02, 0.04],
        }
    )
    return metrics, transfers


def test_quality_table_takes_the_cv_over_the_own_mesh_and_the_transfers():
    table = quality_table(*quality_rows()).set_index("fold_level")
    assert table.loc[0].cv == pytest.approx(np.std([10, 11, 9], ddof=1) / 10, rel=1e-15)
    assert table.loc[0.01].cv == pytest.approx(np.std([10, 20, 40], ddof=1) / 70 * 3, rel=1e-15)
    assert table.loc[0.01].fold_fraction == pytest.approx(0.012)
    assert table.loc[0.01].hausdorff == pytest.approx(0.03)
    assert list(table.n) == [3, 3]


def test_crossing_interpolates_between_levels_or_says_none():
    curve = pd.DataFrame({"fold_fraction": [0.0, 0.01, 0.03], "cv": [0.1, 0.5, 2.5]})
    assert crossing(curve, 1.5) == pytest.approx(0.02)
    assert crossing(curve, 0.05) == 0.0
    assert crossing(curve, 3.0) is None


def test_one_outlier_factor_gives_back_the_cv():
    for n, cv in ((3, 0.4), (70, 2.3075), (10, 1.0)):
        r = one_outlier_factor(n, cv)
        values = np.r_[np.ones(n - 1), r]
        assert values.std(ddof=1) / values.mean() == pytest.approx(cv, rel=1e-12)
    assert one_outlier_factor(4, 2.5) == math.inf  # above sqrt(4)


def test_paper_contrast_says_where_dne_reaches_the_paper():
    metrics, transfers = quality_rows()
    aria = metrics.assign(metric="ariadne", bandwidth=0.08, value=metrics.value / 100 + 1)
    quality = quality_table(pd.concat([metrics, aria]), transfers)
    contrast = paper_contrast(quality, dne_paper=0.5, ariadne_paper=0.03)
    found = contrast["maps"]["stretch"]
    dne = quality[quality.metric == "dne"].sort_values("fold_level")
    expected = 0.001 + (0.5 - dne.cv.iloc[0]) / (dne.cv.iloc[1] - dne.cv.iloc[0]) * 0.011
    assert found["fold_fraction"] == pytest.approx(expected, rel=1e-12)
    assert contrast["n"] == 3
    # ariaDNE's own curve there and at the largest level, not DNE's.
    aria_curve = quality[quality.metric == "ariadne_0.08"].sort_values("fold_level")
    assert len(aria_curve) == len(dne) and not np.allclose(aria_curve.cv, dne.cv)
    there = np.interp(expected, aria_curve.fold_fraction, aria_curve.cv)
    assert found["ariadne_cv_there"] == pytest.approx(there, rel=1e-12)
    assert found["ariadne_cv_largest"] == pytest.approx(aria_curve.cv.iloc[-1], rel=1e-12)
    assert found["dne_cv_largest"] == pytest.approx(dne.cv.iloc[-1], rel=1e-12)
    none = paper_contrast(quality, dne_paper=5.0, ariadne_paper=0.03)
    assert none["maps"]["stretch"]["fold_fraction"] is None
