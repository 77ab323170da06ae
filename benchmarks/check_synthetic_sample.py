"""Is the synthetic sample informative, and does smoothing act on it as on real teeth?
(issue 5, item 4; issue 9, item 4)

    ./run python benchmarks/check_synthetic_sample.py [--distance geodesic]

Generates the 70-molar synthetic sample (timed), decimates every molar to 20k, 16k, 12k,
8k, 4k and 2k faces, and computes ariaDNE (eps 0.08) and DNE (molar preset) at each level.
It then checks that a one-way ANOVA of ariaDNE on diet (at 20k faces) rejects equal means
(p < 1e-3), and that on every molar the coefficient of variation of DNE across the levels
exceeds that of ariaDNE. Then every molar as the workflow prepares it (10,000 faces) is
smoothed by 3 iterations of HC Laplacian and of MorphoTester's implicit fairing, and its
DNE after each over raw is checked to lie in the range the same two protocols give on the
shared real teeth (measured here, prepared by `compare_smoothing_on_real_teeth.py`).
It exits with status 1 when a check fails.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm

import dnekit

# The real teeth, prepared as the Avizo stand-in's comparison prepares them (same folder).
from compare_smoothing_on_real_teeth import MESHES, TEETH, prepared
from dnekit.metrics.dne import dne
from dnekit.prep import decimate, smooth
from dnekit.study.synthetic import synthetic_sample

LEVELS = (20_000, 16_000, 12_000, 8_000, 4_000, 2_000)
ANALYSIS_FACES = 10_000
PROTOCOLS = ("hc_laplacian", "implicit_fairing")


def smoothing_ratios(mesh) -> list[float]:
    """DNE after 3 iterations of each protocol over DNE raw."""
    raw = dne(mesh, preset="molar").dne
    return [dne(smooth(mesh, method, 3), preset="molar").dne / raw for method in PROTOCOLS]


def real_teeth_ranges() -> np.ndarray | None:
    """(protocol, [low, high]) of the ratios on the shared real teeth, or None."""
    names = [name for name in TEETH if (MESHES / name).is_file()]
    if not names:
        return None
    ratios = np.array([smoothing_ratios(prepared(name)) for name in names])
    return np.column_stack([ratios.min(axis=0), ratios.max(axis=0)])


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--distance", default="euclidean", choices=("euclidean", "geodesic"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    folder = Path(tempfile.mkdtemp(prefix="dnekit_synthetic_"))
    start = time.perf_counter()
    sheet = synthetic_sample(folder, seed=args.seed)
    print(
        f"generated 70 synthetic molars in {time.perf_counter() - start:.1f} s "
        f"(target <= 60 s) under {folder}"
    )

    specimens = pd.read_csv(sheet, sep="\t")
    rows = []
    smoothed = []
    start = time.perf_counter()
    for specimen in specimens.itertuples():
        mesh = dnekit.load_mesh(folder / specimen.path)
        hc, fairing = smoothing_ratios(decimate(mesh, ANALYSIS_FACES))
        smoothed.append(
            {
                "specimen_id": specimen.specimen_id,
                "diet": specimen.diet,
                "hc_laplacian": hc,
                "implicit_fairing": fairing,
            }
        )
        for level in LEVELS:
            mesh = decimate(mesh, level)
            (aria,) = dnekit.ariadne(mesh, 0.08, args.distance, workers=2)
            rows.append(
                {
                    "specimen_id": specimen.specimen_id,
                    "diet": specimen.diet,
                    "faces": level,
                    "ariadne": aria.total,
                    "dne": dne(mesh, preset="molar").dne,
                }
            )
    print(f"decimated and measured in {time.perf_counter() - start:.0f} s")
    values = pd.DataFrame(rows)

    at_20k = values[values.faces == 20_000]
    table = anova_lm(smf.ols("ariadne ~ C(diet)", data=at_20k).fit())
    p_value = table["PR(>F)"].iloc[0]
    print(
        f"one-way ANOVA of ariaDNE (eps 0.08, {args.distance}) on diet: "
        f"F = {table['F'].iloc[0]:.1f}, p = {p_value:.2e}"
    )

    spread = values.groupby("specimen_id")[["ariadne", "dne"]].agg(lambda x: x.std() / x.mean())
    dne_larger = spread.dne > spread.ariadne
    print(
        f"CV across {len(LEVELS)} decimation levels: ariaDNE mean {spread.ariadne.mean():.4f} "
        f"(max {spread.ariadne.max():.4f}), DNE mean {spread.dne.mean():.4f} "
        f"(min {spread.dne.min():.4f}); DNE varies more on {int(dne_larger.sum())} of "
        f"{len(spread)} molars"
    )
    if not dne_larger.all():
        print("molars where ariaDNE varies more:")
        print(spread[~dne_larger].to_string(float_format=lambda v: f"{v:.4f}"))
    by_diet = at_20k.groupby("diet")[["ariadne", "dne"]].mean()
    print(by_diet.to_string(float_format=lambda v: f"{v:.4f}"))
    smoothed = pd.DataFrame(smoothed)
    smoothed["genus"] = smoothed.specimen_id.str.rsplit("_", n=1).str[0]
    real = real_teeth_ranges()
    outside = 0
    print(f"DNE after 3 iterations over raw, {ANALYSIS_FACES} faces, range over each genus:")
    for protocol_index, protocol in enumerate(PROTOCOLS):
        by_genus = smoothed.groupby("genus")[protocol].agg(["min", "max"])
        cells = ", ".join(
            f"{genus[10:]} {row['min']:.2f}-{row['max']:.2f}" for genus, row in by_genus.iterrows()
        )
        line = f"  {protocol}: {cells}"
        if real is not None:
            low, high = real[protocol_index]
            out = int(((smoothed[protocol] < low) | (smoothed[protocol] > high)).sum())
            outside += out
            line += (
                f"; real teeth {low:.2f}-{high:.2f}: {len(smoothed) - out} of "
                f"{len(smoothed)} molars inside"
            )
        print(line)
    failed = not p_value < 1e-3 or not dne_larger.all() or outside > 0
    print("checks:", "FAILED" if failed else "passed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
