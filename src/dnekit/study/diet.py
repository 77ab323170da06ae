"""Beyond the paper: choosing the bandwidth by model selection, and inferring diets.

The paper's last suggestion is to characterize teeth by ariaDNE over a range of bandwidths
and to choose the bandwidth by model-selection criteria. Here:

- `bandwidth_selection`: for each bandwidth of an eps-profile, the one-way diet model of
  ariaDNE (least squares on the standardized values, so that AIC and BIC compare the same
  response across bandwidths; in closed form with correctly rounded sums, the same bits on
  every processor) and the leave-one-out accuracy of a linear discriminant
  analysis on it (scikit-learn); the bandwidth each criterion prefers, and how sure that
  choice is (a seeded bootstrap over specimens);
- `diet_models`: linear discriminant analysis on (a) ariaDNE at a chosen bandwidth, (b) the
  eps-profile reduced to a few principal components, (c) those plus DNE, RFI and OPCR; each
  evaluated by leave-one-out (or leave-one-genus-out) cross-validation, then fitted on every
  specimen of known diet to give each specimen of unknown diet its predicted diet and
  posterior probabilities.

LDA assumes that within each diet the features are multivariate normal with one covariance
matrix shared by all diets, and takes the diets' shares of the training sample as prior
probabilities. Features are standardized (and the profile's components found) inside each
cross-validation fold, so no held-out specimen informs its own prediction.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

UNKNOWN = "unknown"
CRITERIA = ("aic", "bic", "loo_accuracy")
# The metrics model (c) adds to the eps-profile: those the paper's comparison used.
MODEL_C_METRICS = ("dne", "rfi", "opcr")


def _lda():
    from sklearn.discriminant_analysis import LinearDiscriminantAnalysis

    return LinearDiscriminantAnalysis()


def _pipeline(*steps):
    from sklearn.pipeline import make_pipeline

    return make_pipeline(*steps)


def _scaler():
    from sklearn.preprocessing import StandardScaler

    return StandardScaler()


def cross_validated(
    model, features: np.ndarray, diets: np.ndarray, groups: np.ndarray | None = None
) -> np.ndarray:
    """Each specimen's predicted diet from a model fitted without it (leave-one-out), or
    without its whole group (leave-one-group-out) when `groups` is given."""
    from sklearn.model_selection import LeaveOneGroupOut, LeaveOneOut

    splitter = LeaveOneOut() if groups is None else LeaveOneGroupOut()
    predicted = np.empty(len(diets), dtype=object)
    for train, test in splitter.split(features, diets, groups):
        if len(np.unique(diets[train])) < 2:
            predicted[test] = diets[train][0] if len(train) else ""
            continue
        model.fit(features[train], diets[train])
        predicted[test] = model.predict(features[test])
    return predicted


def one_way_information(values: np.ndarray, groups: np.ndarray) -> tuple[float, float]:
    """AIC and BIC of the one-way Gaussian model value ~ C(group) fitted by least squares
    (what statsmodels' OLS gives for an intercept and one indicator per other group), in
    closed form: the fitted values are the groups' means. Every sum is math.fsum, correctly
    rounded and so independent of the order and of the processor's kernels (OpenBLAS's
    products change their last bits with the processor: issue 44)."""
    import math

    values = np.asarray(values, dtype=float)
    n = len(values)
    residuals = np.empty(n)
    labels = pd.Series(groups).to_numpy()
    names = pd.unique(labels)
    for name in names:
        members = labels == name
        inside = values[members]
        residuals[members] = inside - math.fsum(inside) / len(inside)
    ssr = math.fsum(residuals * residuals)
    if ssr == 0:  # every group constant: a perfect fit, as statsmodels says (-inf)
        return -math.inf, -math.inf
    log_likelihood = -n / 2 * (math.log(2 * math.pi) + math.log(ssr / n) + 1)
    parameters = len(names)  # the intercept and one indicator per other group
    return -2 * log_likelihood + 2 * parameters, -2 * log_likelihood + math.log(n) * parameters


def _criteria(values: np.ndarray, diets: np.ndarray) -> tuple[float, float, float]:
    import math

    values = np.asarray(values, dtype=float)
    mean = math.fsum(values) / len(values)
    spread = math.sqrt(math.fsum((values - mean) ** 2) / (len(values) - 1))
    standardized = (values - mean) / (spread if spread > 0 else 1.0)
    aic, bic = one_way_information(standardized, diets)
    model = _pipeline(_scaler(), _lda())
    accuracy = float((cross_validated(model, values[:, None], diets) == diets).mean())
    return aic, bic, accuracy


def _choices(table: pd.DataFrame) -> dict[str, float]:
    return {
        "aic": float(table.bandwidth[table.aic.idxmin()]),
        "bic": float(table.bandwidth[table.bic.idxmin()]),
        # Ties go to the smallest bandwidth, the most local one.
        "loo_accuracy": float(table.bandwidth[table.loo_accuracy.idxmax()]),
    }


def bandwidth_selection(
    profile: pd.DataFrame, seed: int, replicates: int = 100
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Model selection over the bandwidths of an eps-profile.

    Parameters
    ----------
    profile : columns specimen_id, diet, bandwidth, ariadne (specimens of known diet)
    seed : seeds the bootstrap over specimens
    replicates : bootstrap samples

    Returns
    -------
    criteria : per bandwidth: n, aic, bic (of the one-way model on standardized ariaDNE,
        as statsmodels' OLS defines them) and loo_accuracy (LDA, scikit-learn, leave-one-out)
    chosen : per criterion: the bandwidth chosen on the whole sample, the 2.5 and 97.5
        percentiles of the bandwidth chosen over the bootstrap (specimens resampled within
        each diet), the share of bootstrap samples choosing the same bandwidth, and how many
        samples could be fitted
    """
    wide = profile.pivot_table(
        index=["specimen_id", "diet"], columns="bandwidth", values="ariadne"
    ).reset_index()
    bandwidths = [c for c in wide.columns if c not in ("specimen_id", "diet")]
    diets = wide.diet.to_numpy()

    def table_of(rows: np.ndarray) -> pd.DataFrame:
        return pd.DataFrame(
            [
                {
                    "bandwidth": float(b),
                    "n": len(rows),
                    **dict(
                        zip(CRITERIA, _criteria(wide[b].to_numpy()[rows], diets[rows]), strict=True)
                    ),
                }
                for b in bandwidths
            ]
        )

    criteria = table_of(np.arange(len(wide)))
    chosen = _choices(criteria)
    rng = np.random.default_rng(seed)
    picks = {criterion: [] for criterion in CRITERIA}
    members = [np.flatnonzero(diets == d) for d in np.unique(diets)]
    for _ in range(replicates):
        # Resampled within each diet, so that every diet keeps its number of specimens.
        rows = np.concatenate([rng.choice(group, len(group)) for group in members])
        try:
            choices = _choices(table_of(rows))
        except (ValueError, IndexError, np.linalg.LinAlgError):
            # A sample of repeated specimens with no spread within any diet: LDA cannot
            # be fitted, and the sample is left out (bootstrap_samples counts those kept).
            continue
        for criterion, value in choices.items():
            picks[criterion].append(value)
    summary = pd.DataFrame(
        [
            {
                "criterion": criterion,
                "bandwidth": chosen[criterion],
                "bootstrap_low": np.percentile(picks[criterion], 2.5)
                if picks[criterion]
                else np.nan,
                "bootstrap_high": np.percentile(picks[criterion], 97.5)
                if picks[criterion]
                else np.nan,
                "bootstrap_share": (
                    np.mean(np.isclose(picks[criterion], chosen[criterion]))
                    if picks[criterion]
                    else np.nan
                ),
                "bootstrap_samples": len(picks[criterion]),
            }
            for criterion in CRITERIA
        ]
    )
    return criteria, summary


def single_metric_accuracy(
    features: pd.DataFrame, columns: Sequence[str], groups: str | None = None
) -> pd.DataFrame:
    """For each metric alone, the cross-validated accuracy of an LDA of diet on it
    (standardized inside each fold), against chance (the largest diet's share), on the
    specimens of known diet: how well each metric of the registry separates the diets.

    Examples
    --------
    >>> table = pd.DataFrame({"diet": ["a"] * 4 + ["b"] * 4,
    ...                       "x": [1.0, 1.1, 0.9, 1.2, 3.0, 3.1, 2.9, 3.2]})
    >>> single_metric_accuracy(table, ["x"]).accuracy.tolist()
    [1.0]
    """
    known = features[features.diet != UNKNOWN].reset_index(drop=True)
    diets = known.diet.to_numpy()
    chance = pd.Series(diets).value_counts(normalize=True).max() if len(diets) else np.nan
    rows = []
    for column in columns:
        if column not in known.columns:
            continue
        values = known[[column]].to_numpy(dtype=float)
        usable = np.isfinite(values[:, 0])
        predicted = cross_validated(
            _pipeline(_scaler(), _lda()),
            values[usable],
            diets[usable],
            None if groups is None else known[groups].to_numpy()[usable],
        )
        rows.append(
            {
                "metric": column,
                "n": int(usable.sum()),
                "validation": "leave-one-out" if groups is None else f"leave-one-{groups}-out",
                "accuracy": float((predicted == diets[usable]).mean()),
                "chance": float(chance),
            }
        )
    return pd.DataFrame(rows, columns=["metric", "n", "validation", "accuracy", "chance"])


def _models(profile_columns, chosen_column: str, others: list[str], n_components: int) -> dict:
    """The three LDA models: {name: (their columns, a function that builds the pipeline)}."""
    from sklearn.compose import make_column_transformer
    from sklearn.decomposition import PCA

    def profile_pipeline():
        return _pipeline(_scaler(), PCA(n_components=n_components))

    return {
        "a: ariaDNE at the chosen bandwidth": (
            [chosen_column],
            lambda: _pipeline(_scaler(), _lda()),
        ),
        f"b: eps-profile, {n_components} principal components": (
            list(profile_columns),
            lambda: _pipeline(profile_pipeline(), _lda()),
        ),
        f"c: eps-profile components + {', '.join(others).upper()}": (
            list(profile_columns) + others,
            lambda: _pipeline(
                make_column_transformer(
                    (profile_pipeline(), list(range(len(profile_columns)))),
                    (
                        _scaler(),
                        list(range(len(profile_columns), len(profile_columns) + len(others))),
                    ),
                ),
                _lda(),
            ),
        ),
    }


def _predictions(model, unknown: pd.DataFrame, columns: list[str], name: str) -> list[dict]:
    """The fitted model's diet of each unknown specimen, with the posterior of every diet."""
    probabilities = model.predict_proba(unknown[columns].to_numpy(dtype=float))
    return [
        {
            "specimen_id": specimen.specimen_id,
            "genus": specimen.genus,
            "model": name,
            "predicted_diet": model.classes_[probabilities[row].argmax()],
            **{
                f"p_{diet}": float(p)
                for diet, p in zip(model.classes_, probabilities[row], strict=True)
            },
        }
        for row, specimen in enumerate(unknown.itertuples())
    ]


def diet_models(
    features: pd.DataFrame,
    profile_columns: Sequence[str],
    chosen_column: str,
    other_columns: Sequence[str] = MODEL_C_METRICS,
    components: int = 3,
    groups: str | None = None,
):
    """Evaluate the three LDA models and predict the diet of every unknown specimen.

    Parameters
    ----------
    features : one row per specimen: specimen_id, genus, diet (``unknown`` for specimens
        to classify), the eps-profile columns, and DNE, RFI, OPCR
    profile_columns : the eps-profile's columns
    chosen_column : the profile column at the chosen bandwidth (model a)
    components : principal components kept of the profile (models b and c)
    groups : a column to leave out whole in cross-validation (``genus``), or None for
        leave-one-out

    Returns
    -------
    accuracy : per model: n, cross-validated accuracy, chance (the largest diet's share)
    confusion : per model, true diet and predicted diet: counts
    predictions : per unknown specimen and model: the predicted diet and one posterior
        probability column per diet
    """
    known = features[features.diet != UNKNOWN].reset_index(drop=True)
    unknown = features[features.diet == UNKNOWN].reset_index(drop=True)
    n_components = int(min(components, len(profile_columns), max(len(known) - 2, 1)))

    others = [c for c in other_columns if c in features.columns]
    models = _models(profile_columns, chosen_column, others, n_components)
    diets = known.diet.to_numpy()
    chance = pd.Series(diets).value_counts(normalize=True).max() if len(diets) else np.nan
    accuracy, confusion, predictions = [], [], []
    for name, (columns, build) in models.items():
        x = known[columns].to_numpy(dtype=float)
        predicted = cross_validated(
            build(), x, diets, None if groups is None else known[groups].to_numpy()
        )
        accuracy.append(
            {
                "model": name,
                "n": len(known),
                "validation": "leave-one-out" if groups is None else f"leave-one-{groups}-out",
                "accuracy": float((predicted == diets).mean()),
                "chance": float(chance),
            }
        )
        table = pd.crosstab(pd.Series(diets, name="diet"), pd.Series(predicted, name="predicted"))
        confusion += [
            {"model": name, "diet": d, "predicted": p, "count": int(table.loc[d, p])}
            for d in table.index
            for p in table.columns
        ]
        if len(unknown):
            predictions += _predictions(build().fit(x, diets), unknown, columns, name)
    prediction_columns = (
        None if predictions else ["specimen_id", "genus", "model", "predicted_diet"]
    )
    return (
        pd.DataFrame(accuracy),
        pd.DataFrame(confusion),
        pd.DataFrame(predictions, columns=prediction_columns),
    )
