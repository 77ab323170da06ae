"""The golden study's computations, step by step, each reduced to a digest of its bits.

Run as a script (``python tests/determinism_probe.py``) it prints one JSON object:
"bits", {step: sha256 of the step's result}, and "values", the numbers of the steps that
`TOLERANCES` lists. tests/test_determinism.py runs it as it is and with NumPy's SIMD
dispatch, OpenBLAS's kernels and numba's target narrowed to older processors, and asks
for the same digests (and those values within their tolerances): the same tables on every
x86-64 processor.

The steps are those of tests/workflow_small.yaml on one of its synthetic molars, with a
second one prepared as its re-meshing donor: the sample, the preparation, every registered
experiment with the study's settings (every metric of the registry on every variant), the
sin-surfaces, and the statistics of the tables (ANOVA, Tukey, the diet models) on a sample
drawn from the configuration's seed.
"""

from __future__ import annotations

import hashlib
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "tests" / "workflow_small.yaml"
SPECIMEN, DONOR = "synthetic_alouatta_01", "synthetic_chiropotes_01"
# Steps that cannot be bit-stable, with the tolerance their computation allows.
# The diet models' posterior probabilities: scikit-learn's LDA standardizes the features
# and takes LAPACK's SVD of the within-class scatter, whose sums OpenBLAS orders by the
# processor. With n <= 70 specimens and p <= 7 features each value carries a rounding of
# about n p eps = 1e-13 relative, amplified by the scatter's condition number (below 1e3
# for standardized tooth metrics): 1e-10 absolute on a probability. (Measured between
# OpenBLAS's SkylakeX and Prescott kernels: 2.5e-14.)
TOLERANCES = {"statistics/predictions": 1e-10}


def narrowed_environment(numba_cache: Path | None = None) -> dict[str, str]:
    """The environment of an older processor: every SIMD target NumPy dispatches to on this
    machine switched off, OpenBLAS's Prescott kernels (SSE3, no fused multiply-add) and,
    given a cache folder for the kernels it compiles, numba's generic x86-64."""
    import os

    import numpy._core._multiarray_umath as umath

    found = [name for name in umath.__cpu_dispatch__ if umath.__cpu_features__.get(name)]
    environment = {
        **os.environ,
        "NPY_DISABLE_CPU_FEATURES": " ".join(found),
        "OPENBLAS_CORETYPE": "Prescott",
    }
    if numba_cache is not None:
        # Kernels compiled for the generic processor stay out of the package's cache.
        environment.update(NUMBA_CPU_NAME="generic", NUMBA_CACHE_DIR=str(numba_cache))
    return environment


def digest(value) -> str:
    """sha256 of a mesh's arrays, a table's CSV at 17 digits, or an array's bytes."""
    if isinstance(value, pd.DataFrame):
        data = value.to_csv(index=False, float_format="%.17g").encode()
    elif hasattr(value, "faces"):
        data = value.vertices.tobytes() + value.faces.tobytes()
    else:
        data = np.ascontiguousarray(value).tobytes()
    return hashlib.sha256(data).hexdigest()


def study_steps() -> dict[str, str]:
    from dnekit import Mesh, clean_mesh
    from dnekit.prep import decimate
    from dnekit.study.experiments import EXPERIMENTS, Context
    from dnekit.study.experiments.perturbations import sin_surfaces
    from dnekit.study.synthetic import GENERA, Roughness, individual, synthetic_molar

    config = yaml.safe_load(CONFIG.read_text())
    seed, synthetic = config["seed"], config["specimens"]["synthetic"]
    steps: dict[str, str] = {}
    meshes = {}  # specimen: (the synthetic molar, the prepared mesh)
    for genus_number, genus in enumerate(GENERA):
        specimen = f"{genus}_01"
        if specimen not in (SPECIMEN, DONOR):
            continue
        # As dnekit.study.synthetic.synthetic_sample draws each molar.
        rng = np.random.default_rng([seed, genus_number, 1])
        shape = individual(GENERA[genus][1], rng)
        raw = synthetic_molar(
            shape,
            synthetic["faces"],
            seed=int(rng.integers(2**31)),
            roughness=Roughness(**synthetic["roughness"]),
        )
        steps[f"{specimen}/synthetic"] = digest(raw)
        # As workflow/scripts/prepare.py prepares it.
        clean = clean_mesh(raw, warn_components=False)
        cleaned = Mesh(clean.vertices / clean.scale + clean.center, clean.faces)
        prepared = decimate(cleaned, config["prepare"]["analysis_faces"])
        steps[f"{specimen}/prepared"] = digest(prepared)
        meshes[specimen] = (raw, prepared)
    raw, mesh = meshes[SPECIMEN]
    context = Context(
        distance=config["distance"],
        orient=config["orient"],
        seed=seed,
        bandwidths=tuple(config["bandwidths"]),
        donors={DONOR: meshes[DONOR][1]},
    )
    for name, experiment in EXPERIMENTS.items():
        settings = config["experiments"].get(experiment.settings_key, {})
        given = raw if experiment.reads == "raw" else mesh
        for output, table in experiment.run(given, SPECIMEN, settings, context).items():
            steps[f"{SPECIMEN}/{name}/{output}"] = digest(table)
    sin = config["experiments"]["sin_surface"]
    for construction in sin["constructions"]:
        rows, affected = sin_surfaces(
            construction,
            sin["points"],
            sin["surfaces"],
            sin["noisy_copies"],
            sin["amplitude"],
            seed,
            sin["bandwidths"],
            config["distance"],
        )
        steps[f"sin_surface/{construction}"] = digest(pd.DataFrame(rows))
        steps[f"sin_surface/{construction}/affected"] = digest(affected)
    return steps


def statistics_steps(numbers: dict) -> dict[str, str]:
    """The tables' statistics on a sample of 28 specimens in four diets (values drawn from
    the configuration's seed): what rule tables and rule diet_inference fit. The numbers of
    the steps in `TOLERANCES` go to `numbers`."""
    from dnekit.study import diet, tables

    config = yaml.safe_load(CONFIG.read_text())
    rng = np.random.default_rng(config["seed"])
    diets = np.repeat(["folivore", "frugivore", "hard_object", "insectivore"], 7)
    bandwidths = (0.04, 0.06, 0.08, 0.1, 0.12)
    specimens = [f"s{k:02d}" for k in range(len(diets))]
    shift = {d: k for k, d in enumerate(sorted(set(diets)))}
    profile = pd.DataFrame(
        [
            {
                "specimen_id": s,
                "genus": f"g{k // 4}",
                "diet": d,
                "bandwidth": b,
                "ariadne": 0.1 + 0.02 * shift[d] + b * rng.uniform(0.5, 1.5),
            }
            for k, (s, d) in enumerate(zip(specimens, diets, strict=True))
            for b in bandwidths
        ]
    )
    values = profile.rename(columns={"bandwidth": "metric_label", "ariadne": "value"})
    values["metric_label"] = values.metric_label.map(lambda b: f"ariadne_{b:g}")
    anova, tukey = tables.anova_and_tukey(values)
    steps = {"statistics/anova": digest(anova), "statistics/tukey": digest(tukey.reset_index())}
    criteria, chosen = diet.bandwidth_selection(profile, config["seed"], 20)
    steps["statistics/criteria"] = digest(criteria)
    steps["statistics/chosen"] = digest(chosen)
    wide = profile.pivot_table(index="specimen_id", columns="bandwidth", values="ariadne")
    wide.columns = [f"ariadne_{b:g}" for b in wide.columns]
    features = (
        profile.drop_duplicates("specimen_id")[["specimen_id", "genus", "diet"]]
        .set_index("specimen_id")
        .join(wide)
        .reset_index()
    )
    for name in ("dne", "rfi", "opcr"):
        features[name] = rng.uniform(0.5, 1.5, len(features)) + 0.1 * features.diet.map(shift)
    features.loc[features.index[-2:], "diet"] = diet.UNKNOWN
    accuracy, confusion, predictions = diet.diet_models(
        features, list(wide.columns), "ariadne_0.08", components=2
    )
    fitted = {"accuracy": accuracy, "confusion": confusion, "predictions": predictions}
    for name, table in fitted.items():
        step = f"statistics/{name}"
        steps[step] = digest(table)
        if step in TOLERANCES:
            numbers[step] = table.select_dtypes("number").to_numpy().ravel().tolist()
    return steps


def main() -> None:
    warnings.simplefilter("ignore")
    numbers: dict[str, list[float]] = {}
    steps = study_steps() if "--statistics-only" not in sys.argv else {}
    steps.update(statistics_steps(numbers))
    json.dump({"bits": steps, "values": numbers}, sys.stdout, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
