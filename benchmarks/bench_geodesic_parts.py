"""What the geodesic ariaDNE kernel spends its time on at the paper's settings, part by part.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_geodesic_parts.py [--repeats 5]

The mesh is what the paper profile measures: a synthetic molar of the default sample
(`dnekit.study.synthetic`, 60,000 raw faces) prepared as the study prepares it (cleaned, MeshLab's
quadric to 10,000 faces), ariaDNE at the paper's four bandwidths (0.04, 0.06, 0.08, 0.10)
by geodesic distance, one thread. Each part of the lane patches is timed cumulatively over
every patch (the centre and its reach; the window's Dijkstra from the centre; the sources'
seed Dijkstras; the forward and backward sweeps; the worklist; the sources' rows of squared
distances and offsets), each the best of `--repeats`; the weights and the moments are then
timed alone on buffers as long as every (source, bandwidth) prefix the kernel sums. The
whole kernel (`kernels.geodesic_sums`) is timed beside them, and the pair work is counted:
window entries and pair-bandwidth terms. Last, what fewer terms would buy: the whole
ariaDNE call on the sample's first three molars with the weights cut at 1e-16 (the
default), 1e-12 and 1e-8, and how far each moves the totals.
"""

from __future__ import annotations

import argparse
import math
import platform
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from numba import njit

from bench_ariadne import best_of
from bench_fold_sweep import prepared
from dnekit import clean_mesh, kernels, load_mesh
from dnekit.kernels import patches
from dnekit.kernels.dijkstra import _pair_buffers, dijkstra_scratch
from dnekit.kernels.vector import LANES, _moments, _weights
from dnekit.metrics.ariadne import ariadne
from dnekit.study.synthetic import synthetic_sample

PAPER_BANDWIDTHS = (0.04, 0.06, 0.08, 0.10)
TOLERANCES = (1e-16, 1e-12, 1e-8)
PARTS = (
    "centre and reach",
    "window Dijkstra from the centre",
    "seed Dijkstras of the sources",
    "forward and backward sweeps",
    "worklist",
    "window rows (squared distances, coordinates)",
    "sources' offsets",
)


# Not cached: numba's cache of a function is keyed on its own file only, so a cached copy
# would keep calling the kernels as they were when it was compiled.
@njit
def _parts(vertices, indptr, indices, lengths, radii, width, last_part, ends_out):
    """Every patch's parts up to `last_part` (0-6, as PARTS); the lanes are reset after
    each patch. From last_part 5 on it also records each patch's bandwidth ends."""
    n = len(vertices)
    radius = radii.max()
    dijkstra = dijkstra_scratch(n, indptr, indices, patches.patch_buckets(radius, width))
    patch = patches.patch_scratch(n, len(radii))
    _, px, py, pz, _ = _pair_buffers(n)
    for p in range(0, -(-n // LANES)):
        first = p * LANES
        count = min(LANES, n - first)
        centre, reach = patches._patch_centre(
            first, count, vertices, indptr, indices, lengths, radius, width, dijkstra, patch
        )
        if reach == np.inf or last_part < 1:
            continue
        n_window = patches._window(
            centre, reach, radius, width, indptr, indices, lengths, dijkstra, patch
        )
        if last_part >= 2:
            patches._seed_lanes(
                first, count, reach, indptr, indices, lengths, width, dijkstra, patch
            )
        if last_part >= 3:
            n_queued = patches._sweeps(n_window, indptr, indices, lengths, patch)
            if last_part >= 4:
                patches._worklist(n_queued, n_window, indptr, indices, lengths, radius, patch)
            else:
                patch.queued[:] = False
        if last_part >= 5:
            # `_patch_moments` without its weights and moments (it resets the lanes).
            patches._window_rows(first, count, n_window, reach, vertices, radii, patch)
            ends_out[p, :] = patch.ends
            if last_part < 6:
                continue
            for k in range(count):
                patches._source_offsets(
                    vertices, first + k, n_window, patch.coordinates, px, py, pz
                )
            continue
        for i in range(n_window):
            base = np.intp(patch.window[i]) * LANES
            patch.d[base : base + LANES] = np.inf


@njit
def _weights_and_moments(ends, counts, coefficients, log_threshold, squared, px, py, pz, part):
    """The kernel's weights (part 0) or moments (part 1) over each patch's prefixes, on
    buffers of the longest prefix."""
    weights = np.empty(len(squared))
    out = np.zeros(10)
    for p in range(len(ends)):
        for _ in range(counts[p]):
            for b in range(len(coefficients)):
                if part == 0:
                    _weights(squared, ends[p, b], coefficients[b], log_threshold, weights)
                else:
                    _moments(squared, px, py, pz, ends[p, b], out)
    return out


def best(function, repeats):
    """The best of `repeats` timings after one untimed call (numba compiles on it)."""
    function()
    return best_of(function, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    arguments = parser.parse_args()
    warnings.simplefilter("ignore")

    with tempfile.TemporaryDirectory() as folder:
        sheet = Path(synthetic_sample(folder, 20190401, individuals=1))
        table = pd.read_csv(sheet, sep="\t")
        molars = [clean_mesh(prepared(load_mesh(sheet.parent / path))) for path in table.path[:3]]
    mesh = molars[0]
    captured = {}
    geodesic_sums = kernels.geodesic_sums

    def capture(*args, **keywords):
        captured["arguments"] = args
        return geodesic_sums(*args, **keywords)

    kernels.geodesic_sums = capture
    try:
        ariadne(mesh, list(PAPER_BANDWIDTHS), "geodesic")
    finally:
        kernels.geodesic_sums = geodesic_sums
    args = captured["arguments"]
    vertices, indptr, indices, lengths, coefficients, radii, log_threshold, width = args
    n = len(vertices)
    n_patches = -(-n // LANES)
    counts = np.array([min(LANES, n - p * LANES) for p in range(n_patches)])

    whole = best(lambda: geodesic_sums(*args, workers=1), arguments.repeats)
    ends = np.zeros((n_patches, len(radii)), dtype=np.int64)
    cumulative = []
    for part in range(len(PARTS)):
        cumulative.append(
            best(
                lambda part=part: _parts(
                    vertices, indptr, indices, lengths, radii, width, part, ends
                ),
                arguments.repeats,
            )
        )
    longest = int(ends.max())
    rng = np.random.default_rng(0)
    squared = rng.uniform(0, radii.max() ** 2, longest)
    px, py, pz = rng.normal(size=(3, longest)) * 0.1
    weights_time, moments_time = (
        best(
            lambda part=part: _weights_and_moments(
                ends, counts, coefficients, log_threshold, squared, px, py, pz, part
            ),
            arguments.repeats,
        )
        for part in (0, 1)
    )
    terms = int((ends * counts[:, None]).sum())
    entries = int((ends.max(axis=1) * counts).sum())

    print(f"machine: {platform.machine()}, Python {platform.python_version()}")
    print(
        f"a prepared synthetic molar: {n:,} vertices, bandwidths "
        f"{', '.join(f'{b:g}' for b in PAPER_BANDWIDTHS)}, geodesic, one thread"
    )
    print(f"window entries {entries:.3e}, pair-bandwidth terms {terms:.3e}")
    previous = 0.0
    rows = []
    for name, seconds in zip(PARTS, cumulative, strict=True):
        rows.append((name, seconds - previous))
        previous = seconds
    rows.append(("weights (the exponential, 8 at a time)", weights_time))
    rows.append(("moments (ten sums, 8 lanes)", moments_time))
    total = sum(seconds for _, seconds in rows)
    for name, seconds in rows:
        print(f"  {name}: {seconds:.4f} s ({seconds / total:.0%})")
    print(
        f"sum of the parts {total:.3f} s; the whole kernel {whole:.3f} s; "
        f"weights {weights_time / terms * 1e9:.2f} ns and moments "
        f"{moments_time / terms * 1e9:.2f} ns a term"
    )
    if math.isfinite(total):
        print(f"the window Dijkstra is {rows[1][1] / whole:.0%} of the whole kernel")
    print("ariaDNE (the whole call) with fewer pair terms: seconds, largest relative change")
    for molar in molars:
        cells = []
        reference = None
        for tolerance in TOLERANCES:

            def call(tolerance=tolerance, molar=molar):
                return ariadne(molar, list(PAPER_BANDWIDTHS), "geodesic", tolerance=tolerance)

            seconds = best(call, arguments.repeats)
            totals = np.array([result.total for result in call()])
            reference = totals if reference is None else reference
            change = float(np.max(np.abs(totals / reference - 1)))
            cells.append(f"{tolerance:g}: {seconds:.3f} s, {change:.1e}")
        print(f"  {Path(molar.path).name if molar.path else 'molar'}: " + " | ".join(cells))


if __name__ == "__main__":
    main()
