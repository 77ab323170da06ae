"""The CI regression study on a real one-node SLURM cluster, with faults, against a local run.

Marked `cluster`: `./run pytest -m "not cluster"` leaves it out. Skips, with the reason,
where the cluster cannot be had (no root, no apt, packages not installable, no executor).
One cluster for both tests, as most sites run it: slurmdbd on MariaDB, accounts enforced
(root's default account is the one the documentation says to give).

- status from squeue and no account given (as on a cluster without accounting, where
  sacct cannot answer; the jobs go to root's default account): the jobs of two specimens
  (one prepared there too) and the study's one-job experiments, every rule of the study
  but the synthetic sample's generator, run through SLURM on a copy of the local study;
  two jobs are made to fail meanwhile, one cancelled with scancel, the process of another
  killed; the run must name both with their SLURM logs and leave no output of theirs;
- the profile unchanged (status from sacct) with the account given: the node fails during
  the run (slurmd and every job process killed at once) and comes back once the controller
  has marked it down; the run must report the node failure and the jobs' NODE_FAIL state
  must be the cluster's own record.

Either way the rerun must complete with tables byte-identical to `--cores 2`.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from slurm_cluster import (  # noqa: E402
    ACCOUNT,
    Unavailable,
    fail_node,
    job_processes,
    node_state,
    one_node_cluster,
    start_slurmd,
)

from determinism_probe import narrowed_environment  # noqa: E402

# The local run it is compared with is tests/test_workflow.py's study (conftest's
# small_study, built once for the run by whichever worker asks first). The two tests run
# one after the other on one worker (their own group), beside the workflow's group.
pytestmark = [pytest.mark.cluster, pytest.mark.xdist_group("cluster")]

PROFILE = "workflow/profiles/slurm"
# As on a cluster without accounting: status from squeue (MinJobAge 600 s), no account
# given; a short first check keeps the small study's short jobs from idling.
CLUSTER_ARGUMENTS = [
    "--slurm-status-command",
    "squeue",
    "--slurm-no-account",
    "--slurm-init-seconds-before-status-checks",
    "2",
    "--configfile",
    "config/config.yaml",
]
# sacct shows the jobs since midnight unless told: every job of the test cluster.
SINCE = "2000-01-01T00:00:00"
# The jobs made to fail: (rule, how).
CANCELLED_RULE, KILLED_RULE = "triangle_count", "remeshing"


def tables(folder: Path) -> dict[str, bytes]:
    return {
        path.name: path.read_bytes()
        for path in sorted((folder / "results").glob("*.csv"))
        + sorted((folder / "results").glob("*.md"))
    }


def script_process(job_id: str) -> int | None:
    """The job's rule script (the Python process Snakemake starts for `script:`)."""
    for pid in job_processes(job_id):
        try:
            command = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ")
        except OSError:
            continue
        if b".snakemake/scripts/" in command:
            return pid
    return None


class FaultInjector(threading.Thread):
    """Cancels the first running job of one rule and kills the script of another's."""

    def __init__(self, cluster):
        super().__init__(daemon=True)
        self.cluster = cluster
        self.cancelled: dict[str, str] = {}  # job id -> comment (rule and wildcards)
        self.killed: dict[str, str] = {}
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.is_set() and not (self.cancelled and self.killed):
            try:
                running = [job for job in self.cluster.jobs() if job["state"] == "RUNNING"]
            except RuntimeError:
                running = []
            for job in running:
                rule = job["comment"]
                # A job seconds from its end might complete before the signal lands; each
                # job here runs for at least 5 s (its own Snakemake start).
                just_started = job["elapsed"] in ("0:00", "0:01", "0:02")
                if (
                    not self.cancelled
                    and just_started
                    and rule.startswith(f"rule_{CANCELLED_RULE}_")
                ):
                    self.cluster.command("scancel", job["jobid"])
                    self.cancelled[job["jobid"]] = rule
                elif not self.killed and rule.startswith(f"rule_{KILLED_RULE}_"):
                    pid = script_process(job["jobid"])
                    if pid is not None:
                        os.kill(pid, signal.SIGKILL)
                        self.killed[job["jobid"]] = rule
            time.sleep(0.1)


def snakemake(folder: Path, environment: dict, *arguments: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *arguments],
        cwd=folder,
        env=environment,
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def cluster():
    """The one-node cluster of both tests (with accounting), skipped with the reason where
    it cannot be had; exactly the daemons it started are gone after the last test."""
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        pytest.skip("snakemake-executor-plugin-slurm is not installed")
    context = one_node_cluster(accounting=True)
    try:
        started = context.__enter__()
    except Unavailable as reason:
        pytest.skip(str(reason))
    try:
        yield started
    finally:
        context.__exit__(None, None, None)
        for name, pid in started.pids.items():
            assert (
                not Path(f"/proc/{pid}").exists()
                or Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"
            ), name


def test_study_on_slurm_survives_faults_and_matches_the_local_run(cluster, small_study, tmp_path):
    local, remote = small_study, tmp_path / "slurm"
    shutil.copytree(local, remote, symlinks=True, ignore=_not_copied)
    rerun = without_outputs_of(remote, SLURM_SPECIMENS)
    assert len(rerun) > 20
    # Every job as on an older processor (NumPy's SIMD dispatch and OpenBLAS's kernels
    # narrowed, as tests/test_determinism.py narrows them): the tables
    # must still be the local run's, byte for byte (docs/testing.md, "The same tables on
    # every processor").
    older = narrowed_environment()
    environment = {
        **cluster.environment,
        **{key: older[key] for key in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")},
    }

    # First run: profile retries off, other jobs go on, two jobs made to fail.
    faults = FaultInjector(cluster)
    faults.start()
    first = snakemake(
        remote,
        environment,
        "--workflow-profile",
        PROFILE,
        *CLUSTER_ARGUMENTS,
        "--retries",
        "0",
        "--keep-going",
    )
    faults.stop.set()
    faults.join()
    log = first.stderr
    assert faults.cancelled and faults.killed, log[-3000:]
    assert first.returncode != 0
    for job_id, comment in (*faults.cancelled.items(), *faults.killed.items()):
        rule, specimen = comment.removeprefix("rule_").split("_wildcards_")
        # Reported as failed, with its SLURM log, which exists; no output of it is left.
        failed = f"SLURM-job '{job_id}' failed"
        assert failed in log, log[-3000:]
        report = log.split(failed, 1)[1].split("external_jobid", 1)[0]
        slurm_log = (
            remote / ".snakemake" / "slurm_logs" / f"rule_{rule}" / specimen / f"{job_id}.log"
        )
        assert str(slurm_log) in report and slurm_log.is_file()
        assert not (remote / "results" / "experiments" / rule / f"{specimen}.csv").exists()
    assert "CANCELLED" in log  # the scancelled job's state, as squeue gave it
    assert not (remote / "results" / "summary.md").exists()

    # The rerun completes only what is missing.
    second = snakemake(remote, environment, "--workflow-profile", PROFILE, *CLUSTER_ARGUMENTS)
    assert second.returncode == 0, second.stderr[-3000:]
    assert all(path.is_file() for path in rerun)
    ours, theirs = tables(remote), tables(local)
    assert len(ours) > 30 and sorted(ours) == sorted(theirs)
    for name in theirs:
        if name in PROCESSOR_DEPENDENT:
            assert_same_numbers(ours[name], theirs[name], name)
        elif name == "summary.md":  # its phylogeny section is the phylo tables' numbers
            (mine, my_phylo), (other, their_phylo) = (phylo_part(t[name]) for t in (ours, theirs))
            assert mine == other, name
            assert_same_numbers(my_phylo, their_phylo, name)
        else:
            assert ours[name] == theirs[name], name


# The specimens whose jobs the first test runs through SLURM, the first prepared there too.
SLURM_SPECIMENS = ("synthetic_saimiri_01", "synthetic_ateles_01")
# The experiments of one job for the whole study: all run through SLURM.
ONE_JOB_EXPERIMENTS = ("sin_surface", "smoothing_series", "boundary_energy", "remeshing_quality")


def without_outputs_of(study: Path, specimens: tuple[str, ...]) -> list[Path]:
    """Removes from a copy of the local study every output of `specimens` (the first one's
    prepared mesh too), the one-job experiments' and the summary (an output of the rule
    of the tables), so that a run makes them again: every rule of the study but the
    synthetic sample's generator then runs a job (the tables and figures, local rules,
    in the submitting Snakemake). The removed files, for the caller to check."""
    removed = [
        *(study / "resources" / "prepared").glob(f"{specimens[0]}.*"),
        *(study / "results" / "views" / f"{name}.html" for name in specimens),
        *(
            path
            for folder in (study / "results" / "experiments").iterdir()
            for path in folder.iterdir()
            if folder.name in ONE_JOB_EXPERIMENTS or path.stem.split(".")[0] in specimens
        ),
        study / "results" / "summary.md",
    ]
    for path in removed:
        path.unlink()
    return removed


# The phylogenetic comparison is statsmodels' GLS (issue 45), whose LAPACK and BLAS last bits
# follow the processor's kernels, and the ML lambda's search amplifies them on a flat
# likelihood: the same numbers to 1e-5 where the kernels are narrowed, the same bytes on one
# processor (docs/testing.md, "The same tables on every processor").
PROCESSOR_DEPENDENT = {"phylo_diet.csv", "phylo_signal.csv", "phylo_diet.md", "phylo_signal.md"}


def phylo_part(summary: bytes) -> tuple[bytes, bytes]:
    """summary.md without its section on the diet with the phylogeny, and that section."""
    start = summary.find(b"## Beyond the paper: diet with the phylogeny")
    if start < 0:
        return summary, b""
    end = summary.find(b"\nColumns ending in `_paper`", start)
    end = len(summary) if end < 0 else end
    return summary[:start] + summary[end:], summary[start:end]


def assert_same_numbers(ours: bytes, theirs: bytes, name: str) -> None:
    import re

    number = re.compile(rb"-?\d+\.?\d*(?:[eE][-+]?\d+)?|nan|inf")
    assert number.sub(b"#", ours) == number.sub(b"#", theirs), name  # the same text around
    mine, other = (np.array([float(x) for x in number.findall(t)]) for t in (ours, theirs))
    np.testing.assert_allclose(mine, other, rtol=1e-5, atol=1e-12, err_msg=name)


class NodeFailure(threading.Thread):
    """Fails the node while a job of `rule` runs, waits until the controller has marked it
    down, and brings it back (a repaired node), as happens on a real cluster."""

    def __init__(self, cluster, rule: str):
        super().__init__(daemon=True)
        self.cluster, self.rule = cluster, rule
        self.failed_jobs: list[str] = []
        self.marked_down = False
        self.stop = threading.Event()

    def run(self) -> None:
        while not self.stop.is_set() and not self.failed_jobs:
            running = [job for job in self.cluster.jobs() if job["state"] == "RUNNING"]
            if any(job["comment"].startswith(f"rule_{self.rule}_") for job in running):
                self.failed_jobs = fail_node(self.cluster)
            time.sleep(0.2)
        if not self.failed_jobs:
            return
        # SlurmdTimeout is 10 s on this cluster: the controller marks the node down and
        # its jobs NODE_FAIL within about half a minute.
        deadline = time.monotonic() + 120
        while not self.stop.is_set() and time.monotonic() < deadline:
            if node_state(self.cluster).startswith("down"):
                self.marked_down = True
                break
            time.sleep(0.5)
        start_slurmd(self.cluster)


def _not_copied(folder: str, names: list[str]) -> list[str]:
    """What a copy of the local study leaves out: another worker's Snakemake may be writing
    its report or holding its lock meanwhile (tests/test_workflow.py)."""
    return [name for name in names if name in ("locks", "incomplete", "log", "report.html")]


def last_job(cluster) -> int:
    """The largest job id the cluster has given so far (0 before any)."""
    out = cluster.command("sacct", "-X", "--noheader", "--parsable2", "-S", SINCE, "--format=JobID")
    return max((int(line.split("_")[0]) for line in out.split()), default=0)


def accounts_of_jobs_after(cluster, job: int) -> dict[str, str]:
    """{job id: its account} of every job after `job`, from the cluster's accounting."""
    out = cluster.command(
        "sacct", "-X", "--noheader", "--parsable2", "-S", SINCE, "--format=JobID,Account"
    )
    pairs = (line.split("|", 1) for line in out.split())
    return {jobid: account for jobid, account in pairs if int(jobid.split("_")[0]) > job}


def sacct_states(cluster, job_ids: list[str]) -> dict[str, str]:
    out = cluster.command(
        "sacct", "-X", "--noheader", "--parsable2", "--format=JobID,State", "-j", ",".join(job_ids)
    )
    return dict(line.split("|", 1) for line in out.splitlines())


def test_study_on_an_accounting_cluster_survives_a_node_failure(cluster, small_study, tmp_path):
    """The profile as it is (status from sacct, one retry, no SLURM requeue) with the account
    the docs say to give; the node fails during the run; the run reports the jobs' node
    failure (its resubmission, excluding the failed and only node, cannot be placed); once the
    node is back, a rerun completes the same tables.

    The study from scratch through SLURM is the test above; here the local study is copied
    (its times and .snakemake records kept) without the outputs of every `remeshing` job and
    the summary (an output of the rule of the tables), so that SLURM runs those jobs, the
    tables are made again from them, and the node fails under one of them."""
    local, remote = small_study, tmp_path / "slurm"
    shutil.copytree(local, remote, symlinks=True, ignore=_not_copied)
    rerun = [
        path
        for folder in (remote / "results" / "experiments").glob(f"{KILLED_RULE}*")
        for path in folder.glob("*.csv")
    ]
    assert len(rerun) >= 2
    for path in [*rerun, remote / "results" / "summary.md"]:
        path.unlink()
    arguments = [
        "--workflow-profile",
        PROFILE,
        "--default-resources",
        f"slurm_account={ACCOUNT}",
        # The small study's jobs take seconds: an earlier first check than the profile's.
        "--slurm-init-seconds-before-status-checks",
        "2",
        "--configfile",
        "config/config.yaml",
    ]
    before = last_job(cluster)
    failure = NodeFailure(cluster, KILLED_RULE)
    failure.start()
    first = snakemake(remote, cluster.environment, *arguments)
    failure.stop.set()
    failure.join()
    log = first.stderr
    assert failure.failed_jobs and failure.marked_down, log[-3000:]
    assert first.returncode != 0, log[-3000:]
    # The cluster's own record of the jobs, which the executor read through sacct; no job
    # was requeued by SLURM behind the executor's back.
    states = sacct_states(cluster, failure.failed_jobs)
    assert set(states.values()) == {"NODE_FAIL"}, (states, log[-3000:])
    reported = [
        job
        for job in failure.failed_jobs
        if f"SLURM-job '{job}' failed due to a node failure" in log
    ]
    assert reported, log[-3000:]
    assert not (remote / "results" / "summary.md").exists()
    # Every job of this test charged to the account given (the cluster's earlier jobs,
    # the test above's, went to root's default account).
    assert set(accounts_of_jobs_after(cluster, before).values()) == {ACCOUNT}

    # The node is back: the rerun completes only what is missing.
    second = snakemake(remote, cluster.environment, *arguments)
    assert second.returncode == 0, second.stderr[-3000:]
    assert all(path.is_file() for path in rerun)
    ours, theirs = tables(remote), tables(local)
    assert len(ours) > 30 and sorted(ours) == sorted(theirs)
    for name in theirs:
        assert ours[name] == theirs[name], name
