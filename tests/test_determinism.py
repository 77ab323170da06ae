"""The same tables on every x86-64 processor.

NumPy picks its SIMD code by the processor when it is imported, OpenBLAS picks its kernels,
numba compiles for the processor it runs on: each could make the study's numbers differ in
the last bits between two machines, and the decimations of the study then turn a last bit
into a different mesh (the golden values failed on an AMD machine with AVX-512 this way).
Here the golden study's computations (tests/determinism_probe.py) run twice: as they are,
and with NumPy's dispatch narrowed to its baseline, OpenBLAS's kernels to the oldest it has
(Prescott's: SSE3, no fused multiply-add) and numba compiling for a generic x86-64. Every
step must give the same bits, but the few that `TOLERANCES` lists with the tolerance their
computation allows.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from determinism_probe import TOLERANCES, narrowed_environment

pytestmark = pytest.mark.slow

PROBE = Path(__file__).resolve().parent / "determinism_probe.py"


def probe(environment: dict[str, str]) -> dict:
    done = subprocess.run(
        [sys.executable, str(PROBE)], capture_output=True, text=True, env=environment
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


def test_the_golden_studys_computations_give_the_same_bits_on_an_older_processor(tmp_path):
    environments = [dict(os.environ), narrowed_environment(tmp_path / "numba")]
    with ThreadPoolExecutor(2) as pool:
        here, older = pool.map(probe, environments)
    steps = set(here["bits"])
    # Every experiment of the registry, the preparation, the sin-surfaces, the statistics.
    assert len(steps) >= 16 and steps == set(older["bits"])
    differ = sorted(step for step in steps if here["bits"][step] != older["bits"][step])
    assert set(differ) <= set(TOLERANCES), differ
    for step, tolerance in TOLERANCES.items():
        ours, theirs = (np.array(run["values"][step]) for run in (here, older))
        assert ours.shape == theirs.shape and len(ours) > 0, step
        assert np.allclose(ours, theirs, rtol=0, atol=tolerance, equal_nan=True), (
            step,
            float(np.nanmax(np.abs(ours - theirs))),
        )


# NumPy's arccos and an OpenBLAS product of random numbers, as bytes in hexadecimal.
PATHS_TAKEN = """
import numpy as np
x = np.random.default_rng(0).uniform(-1, 1, 100_000)
print(np.arccos(x).tobytes().hex()[:4000], (x[:5000].reshape(50, 100) @ x[:100]).tobytes().hex())
"""


def test_the_narrowed_environment_takes_other_code_paths(tmp_path):
    """The comparison above tests something only where the narrowed run computes otherwise:
    OpenBLAS's Prescott kernels add without fused multiply-adds (every x86-64 processor of
    the last decade has them), and on a processor with AVX-512 NumPy's arccos leaves Intel's
    SVML for the C library."""
    import numpy._core._multiarray_umath as umath

    def run(environment):
        done = subprocess.run(
            [sys.executable, "-c", PATHS_TAKEN], capture_output=True, text=True, env=environment
        )
        assert done.returncode == 0, done.stderr
        return done.stdout.split()

    (arccos, product), (older_arccos, older_product) = (
        run(environment)
        for environment in (dict(os.environ), narrowed_environment(tmp_path / "numba"))
    )
    if umath.__cpu_features__.get("FMA3"):
        assert product != older_product
    if umath.__cpu_features__.get("AVX512_SKX"):
        assert arccos != older_arccos
