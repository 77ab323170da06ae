"""The CI regression study on a real one-node SLURM cluster, with faults, against a local run.

Marked `cluster`: `./run pytest -m "not cluster"` leaves it out. Skips, with the reason,
where the cluster cannot be had (no root, no apt, packages not installable, no executor).
Two jobs are made to fail while the study runs: one is cancelled with scancel, the
process of another is killed; the run must name both with their SLURM logs and leave no
output of theirs, and the rerun must complete with tables byte-identical to `--cores 2`.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from slurm_cluster import Unavailable, one_node_cluster  # noqa: E402

from test_workflow import copy_workflow  # noqa: E402

# The local run it is compared with is tests/test_workflow.py's study (conftest's
# small_study), built once by the worker of this group.
pytestmark = [pytest.mark.cluster, pytest.mark.xdist_group("workflow")]

PROFILE = "workflow/profiles/slurm"
# No accounting on the test cluster: squeue answers (MinJobAge 600 s), there are no
# accounts, and a short first check keeps the small study's short jobs from idling.
CLUSTER_ARGUMENTS = [
    "--slurm-status-command",
    "squeue",
    "--slurm-no-account",
    "--slurm-init-seconds-before-status-checks",
    "2",
    "--configfile",
    "config/config.yaml",
]
# The jobs made to fail: (rule, how).
CANCELLED_RULE, KILLED_RULE = "triangle_count", "remeshing"


def tables(folder: Path) -> dict[str, bytes]:
    return {
        path.name: path.read_bytes()
        for path in sorted((folder / "results").glob("*.csv"))
        + sorted((folder / "results").glob("*.md"))
    }


def job_processes(job_id: str) -> list[int]:
    """Pids of the processes running inside SLURM job `job_id` (from their environment)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environment = (entry / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if f"SLURM_JOB_ID={job_id}".encode() in environment:
            found.append(int(entry.name))
    return found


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
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        pytest.skip("snakemake-executor-plugin-slurm is not installed")
    context = one_node_cluster()
    try:
        started = context.__enter__()
    except Unavailable as reason:
        pytest.skip(str(reason))
    try:
        yield started
    finally:
        context.__exit__(None, None, None)
        # Exactly the daemons started are gone.
        for name, pid in started.pids.items():
            assert (
                not Path(f"/proc/{pid}").exists()
                or Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"
            ), name


def test_study_on_slurm_survives_faults_and_matches_the_local_run(cluster, small_study, tmp_path):
    local, remote = small_study, tmp_path / "slurm"
    remote.mkdir()
    copy_workflow(remote)

    # First run: profile retries off, other jobs go on, two jobs made to fail.
    faults = FaultInjector(cluster)
    faults.start()
    first = snakemake(
        remote,
        cluster.environment,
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
    second = snakemake(
        remote, cluster.environment, "--workflow-profile", PROFILE, *CLUSTER_ARGUMENTS
    )
    assert second.returncode == 0, second.stderr[-3000:]
    ours, theirs = tables(remote), tables(local)
    assert len(ours) > 30 and sorted(ours) == sorted(theirs)
    for name in theirs:
        assert ours[name] == theirs[name], name
