"""What the phylogenetic comparison costs (issue 45's figures, docs/performance.md).

    ./run python benchmarks/bench_compare.py [--rounds 3] [--study]

- `dnekit compare` of a table of the 301 species of the 10kTrees consensus tree (two
  specimens each), 20 traits and three diets by clade, with 1,000 permutations and 1,000
  Brownian simulations: a fresh process each round (import included), median and best;
- with --study: the default study (config/config.yaml) from scratch in a copy of the
  workflow, with its `phylogeny:` and without it, one after the other, and the phylogeny
  rule's own time (its Snakemake benchmark file).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from side_by_side import machine

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / "tests" / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"


def trait_table(path: Path) -> None:
    from dnekit.study.trees import read_tree, tip_labels

    rng = np.random.default_rng(1)
    labels = tip_labels(read_tree(TREE))  # in the tree's order: thirds are clades
    diets = np.array_split(np.arange(len(labels)), 3)
    diet_of = {labels[k]: "abc"[d] for d, part in enumerate(diets) for k in part}
    lines = ["species,diet," + ",".join(f"m{k}" for k in range(20))]
    for label in labels:
        for _ in range(2):
            values = ",".join(repr(float(v)) for v in rng.normal(size=20))
            lines.append(f"{label},{diet_of[label]},{values}")
    path.write_text("\n".join(lines) + "\n")


def time_compare(folder: Path, rounds: int) -> list[float]:
    table = folder / "table.csv"
    trait_table(table)
    command = [sys.executable, "-m", "dnekit", "compare", str(table), "--tree", str(TREE),
               "--taxon", "species", "--group", "diet", "--permutations", "1000",
               "--output", str(folder / "out.csv")]  # fmt: skip
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def time_study(folder: Path, with_tree: bool) -> tuple[float, float | None]:
    study = folder / ("with" if with_tree else "without")
    study.mkdir()
    for part in ("Snakefile", "workflow", "config"):
        source = ROOT / part
        (shutil.copytree if source.is_dir() else shutil.copy)(source, study / part)
    if not with_tree:
        config = study / "config" / "config.yaml"
        text = config.read_text()
        config.write_text(text[: text.index("\n# Beyond the paper: the diet comparison")] + "\n")
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "-q"], cwd=study,
                   check=True, capture_output=True)  # fmt: skip
    total = time.perf_counter() - start
    rule = study / "results" / "benchmarks" / "phylogeny.tsv"
    own = float(rule.read_text().splitlines()[1].split("\t")[0]) if rule.exists() else None
    return total, own


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--study", action="store_true")
    args = parser.parse_args()
    print(machine())
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        times = time_compare(folder, args.rounds)
        print(f"dnekit compare, 301 taxa x 20 traits, 1,000 permutations: median "
              f"{statistics.median(times):.2f} s, best {min(times):.2f} s "
              f"({args.rounds} fresh processes)")  # fmt: skip
        if args.study:
            without, _ = time_study(folder, with_tree=False)
            with_tree, own = time_study(folder, with_tree=True)
            print(f"default study from scratch: without the phylogeny {without:.0f} s, with it "
                  f"{with_tree:.0f} s; the phylogeny rule itself {own:.2f} s")  # fmt: skip


if __name__ == "__main__":
    main()
