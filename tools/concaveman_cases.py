"""Write tests/data/conformance/concaveman_1.1.1_cases.json: point sets built to hit the
concave hull's hard cases, and the hull mapbox's JavaScript concaveman 1.1.1 draws for each
(the indices of its ring, closed), as the independent numbers of tests/test_concave_hull.py.

Run once by hand, where Node.js and npm are:

    npm install --prefix /tmp/concaveman concaveman@1.1.1
    ./run python tools/concaveman_cases.py /tmp/concaveman

(concaveman 1.1.1 is the release R's concaveman package bundles, the one doolkit 1.42.2 calls.)
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

OUTPUT = Path(__file__).resolve().parents[1] / "tests/data/conformance/concaveman_1.1.1_cases.json"

RUNNER = """
const concaveman = require(process.argv[2] + '/node_modules/concaveman');
const cases = JSON.parse(require('fs').readFileSync(process.argv[3]));
const out = {};
for (const [name, points] of Object.entries(cases)) {
  const index = new Map(points.map((p, i) => [p, i]));
  out[name] = concaveman(points).map(p => index.get(p));
}
console.log(JSON.stringify(out));
"""


def cases() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(20261221)
    angles = rng.random(300) * 2 * np.pi
    radii = 1 + 0.1 * rng.random(300)
    base = rng.random((80, 2))
    lattice = np.array([[i, j] for i in range(12) for j in range(12)], float) * 0.25
    star = rng.random(400) * 2 * np.pi
    return {
        "one_point": np.array([[1.5, -2.0]]),
        "two_points": np.array([[0.0, 0.0], [3.0, 1.0]]),
        "one_point_repeated": np.array([[2.0, 2.0]] * 4),
        "collinear": np.column_stack([np.arange(15.0), 0.5 * np.arange(15.0)]),
        "collinear_and_one_off": np.vstack(
            [np.column_stack([np.arange(10.0), np.zeros(10)]), [[4.5, 3.0]]]
        ),
        "repeated_points": base[np.r_[np.arange(80), np.arange(0, 80, 3), np.arange(0, 80, 7)]],
        "two_clusters": np.vstack([rng.random((150, 2)), rng.random((150, 2)) + [4.0, 0.5]]),
        "ring": np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]),
        "lattice": lattice,
        "lattice_with_notch": lattice[~((lattice[:, 0] > 1.0) & (lattice[:, 1] > 0.9))],
        "u_shape": np.array(
            [[0.0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3], [1.5, 0.5]]
        ),
        "star": np.column_stack(
            [(2 + np.sin(5 * star)) * np.cos(star), (2 + np.sin(5 * star)) * np.sin(star)]
        ),
    }


def main(prefix: str) -> None:
    sets = {name: points.tolist() for name, points in cases().items()}
    with tempfile.TemporaryDirectory() as folder:
        runner = Path(folder) / "run.js"
        runner.write_text(RUNNER)
        data = Path(folder) / "cases.json"
        data.write_text(json.dumps(sets))
        done = subprocess.run(
            ["node", str(runner), prefix, str(data)], capture_output=True, text=True, check=True
        )
    hulls = json.loads(done.stdout)
    table = {name: {"points": sets[name], "hull": hulls[name]} for name in sets}
    OUTPUT.write_text(json.dumps(table, indent=1) + "\n")
    print(f"wrote {OUTPUT} ({len(table)} cases)")


if __name__ == "__main__":
    main(sys.argv[1])
