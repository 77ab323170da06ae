"""What the benchmarks that time this checkout beside a baseline commit share: the commit
checked out beside it (`git worktree`, removed afterwards) and the runs alternated, so that
the machine's drift falls on both."""

from __future__ import annotations

import os
import platform
import subprocess
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(function, rounds: int) -> tuple[float, float]:
    """(median, best) seconds of `rounds` calls of `function`, in this process."""
    import statistics
    import time

    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def machine() -> str:
    return (
        f"machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores, "
        f"Python {platform.python_version()}"
    )


@contextmanager
def sources(baseline: str | None, folder: Path) -> Iterator[dict[str, Path]]:
    """{'baseline': its checkout, 'this': this checkout} (only 'this' without a baseline)."""
    if not baseline:
        yield {"this": ROOT}
        return
    checkout = folder / "baseline"
    subprocess.run(
        ["git", "worktree", "add", "--detach", str(checkout), baseline],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    try:
        yield {"baseline": checkout, "this": ROOT}
    finally:
        subprocess.run(
            ["git", "worktree", "remove", "--force", str(checkout)],
            cwd=ROOT,
            check=False,
            capture_output=True,
        )


def alternated(
    labelled: dict[str, Path], run: Callable[[Path], object], rounds: int
) -> tuple[dict[str, list], list[tuple[str, object]]]:
    """Each source's results of `rounds` runs, in the order A, B, B, A, A, B, ..., and every
    (label, result) in the order run."""
    results: dict[str, list] = {label: [] for label in labelled}
    order = []
    for r in range(rounds):
        for label in labelled if r % 2 == 0 else reversed(list(labelled)):
            results[label].append(run(labelled[label]))
            order.append((label, results[label][-1]))
    return results, order
