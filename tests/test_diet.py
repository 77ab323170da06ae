"""Model selection over eps and diet inference on the synthetic sample, some diets blanked."""

import numpy as np
import pandas as pd
import pytest

from dnekit.mesh.orient import cervix_orientation
from dnekit.metrics.ariadne import ariadne
from dnekit.metrics.dne import dne
from dnekit.metrics.opc import opcr
from dnekit.metrics.rfi import rfi
from dnekit.prep import decimate
from dnekit.study.diet import UNKNOWN, bandwidth_selection, diet_models
from dnekit.study.synthetic import GENERA, individual, synthetic_molar

# One worker builds the sample once for the whole module.
pytestmark = pytest.mark.xdist_group("diet")
GRID = (0.04, 0.06, 0.08, 0.10, 0.12, 0.14)
BLANKED = ("synthetic_alouatta_2", "synthetic_pithecia_0", "synthetic_saimiri_1")


@pytest.fixture(scope="module")
def sample():
    """3 individuals of each synthetic genus (decimated to 4,000 faces): eps-profile
    (Euclidean), DNE, RFI, OPCR."""
    rows, profile = [], []
    for number, (genus, (diet, params)) in enumerate(GENERA.items()):
        for k in range(3):
            shape = individual(params, np.random.default_rng([3, number, k]))
            mesh = decimate(synthetic_molar(shape, 12_000, seed=k), 4_000)
            upright = cervix_orientation(mesh).apply(mesh)
            specimen = f"{genus}_{k}"
            row = {
                "specimen_id": specimen,
                "genus": genus,
                "diet": UNKNOWN if specimen in BLANKED else diet,
                "true_diet": diet,
                "dne": dne(mesh).dne,
                "rfi": rfi(upright).rfi,
                "opcr": opcr(upright).opcr,
            }
            for result in ariadne(mesh, GRID, "euclidean"):
                row[f"ariadne_{result.bandwidth:g}"] = result.total
                profile.append(
                    {
                        "specimen_id": specimen,
                        "diet": row["diet"],
                        "bandwidth": result.bandwidth,
                        "ariadne": result.total,
                    }
                )
            rows.append(row)
    return pd.DataFrame(rows), pd.DataFrame(profile)


def test_model_selection_picks_a_bandwidth_of_the_grid_and_is_seeded(sample):
    _, profile = sample
    known = profile[profile.diet != UNKNOWN]
    criteria, chosen = bandwidth_selection(known, seed=7, replicates=4)
    assert list(criteria.bandwidth) == list(GRID) and (criteria.n == 18).all()
    assert set(chosen.criterion) == {"aic", "bic", "loo_accuracy"}
    assert chosen.bandwidth.isin(GRID).all()
    assert (chosen.bootstrap_samples >= 1).all()
    assert (min(GRID) <= chosen.bootstrap_low).all() and (chosen.bootstrap_high <= max(GRID)).all()
    assert (chosen.bootstrap_low <= chosen.bootstrap_high).all()
    # AIC and BIC differ by the same penalty at every bandwidth: they agree.
    assert (
        chosen.set_index("criterion").bandwidth["aic"]
        == chosen.set_index("criterion").bandwidth["bic"]
    )
    again_criteria, again = bandwidth_selection(known, seed=7, replicates=4)
    pd.testing.assert_frame_equal(again, chosen)
    pd.testing.assert_frame_equal(again_criteria, criteria)


def test_blanked_specimens_are_classified_and_accuracy_beats_chance(sample):
    features, _ = sample
    profile_columns = [f"ariadne_{b:g}" for b in GRID]
    accuracy, confusion, predictions = diet_models(features, profile_columns, "ariadne_0.08")
    assert (accuracy.n == 18).all() and (accuracy.validation == "leave-one-out").all()
    # 4 diets, the largest (folivores, frugivores, hard-object feeders) 5 or 6 of 18.
    assert (accuracy.chance < 0.34).all()
    assert accuracy.accuracy.max() > accuracy.chance.max() + 0.2
    assert confusion.groupby("model")["count"].sum().eq(18).all()
    assert sorted(predictions.specimen_id.unique()) == sorted(BLANKED)
    assert len(predictions) == 3 * len(BLANKED)
    probabilities = predictions[[c for c in predictions.columns if c.startswith("p_")]]
    np.testing.assert_allclose(probabilities.sum(axis=1), 1.0, rtol=1e-9)
    truth = features.set_index("specimen_id").true_diet
    best = accuracy.model[accuracy.accuracy.idxmax()]
    hits = predictions[predictions.model == best]
    assert (hits.predicted_diet.to_numpy() == truth[hits.specimen_id].to_numpy()).sum() >= 2


def test_leave_one_genus_out_never_predicts_a_genus_from_itself(sample):
    features, _ = sample
    profile_columns = [f"ariadne_{b:g}" for b in GRID]
    grouped, _, _ = diet_models(features, profile_columns, "ariadne_0.08", groups="genus")
    plain, _, _ = diet_models(features, profile_columns, "ariadne_0.08")
    assert (grouped.validation == "leave-one-genus-out").all()
    # Harder than leave-one-out: the insectivore's only genus can never be predicted.
    assert (grouped.accuracy <= plain.accuracy + 1e-12).all()


def test_the_one_way_criteria_are_statsmodels_and_do_not_depend_on_the_order():
    import statsmodels.api as sm

    from dnekit.study.diet import one_way_information

    rng = np.random.default_rng(44)
    groups = np.array(["browse", "fruit", "insect"] * 9 + ["fruit"] * 4)
    values = rng.normal(size=len(groups)) + (groups == "insect") * 1.5
    design = pd.get_dummies(pd.Series(groups), drop_first=True, dtype=float).to_numpy()
    fit = sm.OLS(values, sm.add_constant(design, has_constant="add")).fit()
    aic, bic = one_way_information(values, groups)
    assert aic == pytest.approx(fit.aic, rel=1e-12) and bic == pytest.approx(fit.bic, rel=1e-12)
    # The correctly rounded sums: any order of the specimens gives the same bits.
    for _ in range(5):
        order = rng.permutation(len(values))
        assert one_way_information(values[order], groups[order]) == (aic, bic)
    # Two groups: the penalty counts two parameters.
    two = np.where(groups == "insect", "insect", "other")
    fit = sm.OLS(values, sm.add_constant((two == "other").astype(float))).fit()
    assert one_way_information(values, two)[0] == pytest.approx(fit.aic, rel=1e-12)
    constant = np.where(groups == "insect", 1.0, 2.0)
    assert one_way_information(constant, groups) == (-np.inf, -np.inf)
