"""Raw-scan sizes: time and peak memory of each command at 128k, 512k and 2M faces.

Run from the repository root, after `./run true` has built the environment:

    ./run python benchmarks/bench_scale.py [--sizes 128k 512k 2M] [--limit SECONDS]
        [--only COMMAND ...] [--baseline REF]

Builds the surfaces itself (the shared `signdne_normal` tooth Loop-subdivided 2, 3 and 4
times by MeshLab: 127,984, 511,936 and 2,047,744 faces) and runs each command as a user
would (`dnekit ...` in a fresh process, reading and cleaning included) under
/usr/bin/time, printing wall seconds and peak resident memory. The direct ariaDNE engine
runs beside the Gauss transform where the cost model expects it within `--limit` seconds;
beyond, the model's refusal (with its estimate) is printed instead, as is the geodesic
engine's. Both ariaDNE engines use the machine's cores (`--workers`, default all).
`--only` keeps the lines whose command (first word: prep, dne, rfi, opcr, ariadne, metrics,
or a metric-suite command) is named; `--baseline REF` runs each command with commit REF's
package too, just before this tree's.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
from contextlib import ExitStack
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_commands import baseline_environment  # noqa: E402
from bench_engines import subdivided  # noqa: E402
from dnekit.metrics.registry import METRICS  # noqa: E402

SIZES = {"128k": 2, "512k": 3, "2M": 4}
# Every registered metric but ariaDNE (timed on its own above) in one `dnekit metrics` row,
# and the metric suite's own commands.
SUITE_METRICS = [name for name in METRICS if name != "ariadne"]
SUITE_COMMANDS = "opc slope arc angularity inclination elevation relief-rate shape-indices".split()
DNEKIT = [sys.executable, "-m", "dnekit"]


def run(command: list[str], limit: float, env: dict | None = None) -> str:
    """'12.3 s, 0.45 GB', or the command's refusal or failure, one line."""
    timed = ["/usr/bin/time", "-f", "TIME %e %M", *command]
    done = subprocess.run(timed, capture_output=True, text=True, timeout=limit * 4 + 600, env=env)
    lines = done.stderr.strip().splitlines()
    seconds, kilobytes = lines[-1].split()[1:3]
    if done.returncode != 0:
        message = next((line for line in lines if "error" in line), lines[0])
        return f"exit {done.returncode} after {float(seconds):.1f} s: {message[-300:]}"
    return f"{float(seconds):.1f} s, {int(kilobytes) / 1e6:.2f} GB"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--limit", type=float, default=900.0)
    parser.add_argument("--only", nargs="+")
    parser.add_argument("--baseline")
    arguments = parser.parse_args()
    with ExitStack() as stack:
        baseline = (
            stack.enter_context(baseline_environment(arguments.baseline))
            if arguments.baseline
            else None
        )
        measure(arguments, baseline)


def measure(arguments: argparse.Namespace, baseline: dict | None) -> None:
    machine = f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores"
    print(f"# {machine}, Python {platform.python_version()}")
    folder = Path(tempfile.mkdtemp(prefix="dnekit-bench-scale-"))
    budget = ["--max-seconds", str(arguments.limit)]
    ours = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    for size in arguments.sizes:
        mesh = str(subdivided(SIZES[size], folder))
        out = str(folder / "out.csv")
        commands = {
            "prep decimate --method quadric (to 10,000)": [
                "prep",
                "decimate",
                mesh,
                str(folder / "q.ply"),
                "--faces",
                "10000",
            ],
            "prep decimate --method staged (to 10,000)": [
                "prep",
                "decimate",
                mesh,
                str(folder / "s.ply"),
                "--faces",
                "10000",
                "--method",
                "staged",
            ],
            "dne": ["dne", mesh, "--output", out],
            "rfi": ["rfi", mesh, "--output", out],
            "opcr": ["opcr", mesh, "--output", out],
            "rfi --orient cervix": ["rfi", mesh, "--orient", "cervix", "--output", out],
            "opcr --orient cervix": ["opcr", mesh, "--orient", "cervix", "--output", out],
            **{name: [name, mesh, "--output", out] for name in SUITE_COMMANDS},
            "metrics (every metric but ariaDNE)": [
                "metrics",
                mesh,
                "--metrics",
                ",".join(SUITE_METRICS),
                "--output",
                out,
            ],
            "ariadne euclidean 0.08 --engine direct": [
                "ariadne",
                mesh,
                "--distance",
                "euclidean",
                "--engine",
                "direct",
                *budget,
                "--output",
                out,
            ],
            "ariadne euclidean 0.08 --engine nufft": [
                "ariadne",
                mesh,
                "--distance",
                "euclidean",
                "--engine",
                "nufft",
                *budget,
                "--output",
                out,
            ],
            "ariadne euclidean six bandwidths --engine direct": [
                "ariadne",
                mesh,
                "--distance",
                "euclidean",
                "--engine",
                "direct",
                "-e",
                "0.02",
                "0.04",
                "0.06",
                "0.08",
                "0.1",
                "0.12",
                *budget,
                "--output",
                out,
            ],
            "ariadne euclidean six bandwidths (auto)": [
                "ariadne",
                mesh,
                "--distance",
                "euclidean",
                "-e",
                "0.02",
                "0.04",
                "0.06",
                "0.08",
                "0.1",
                "0.12",
                *budget,
                "--output",
                out,
            ],
            "ariadne geodesic 0.08": ["ariadne", mesh, *budget, "--output", out],
            "metrics ariadne (euclidean, six) dne rfi opcr": [
                "metrics",
                mesh,
                "--metrics",
                "ariadne,dne,rfi,opcr",
                "--distance",
                "euclidean",
                "-e",
                "0.02",
                "0.04",
                "0.06",
                "0.08",
                "0.1",
                "0.12",
                *budget,
                "--output",
                out,
            ],
        }
        print(f"\n## {size} ({Path(mesh).name})", flush=True)
        for name, command in commands.items():
            if arguments.only and name.split()[0] not in arguments.only:
                continue
            if baseline is not None:
                print(f"{name:52s} baseline {run(DNEKIT + command, arguments.limit, baseline)}")
            print(f"{name:52s} {run(DNEKIT + command, arguments.limit, ours)}", flush=True)


if __name__ == "__main__":
    main()
