"""A real one-node SLURM cluster on localhost, for the scale-out test and its benchmark.

Debian's packages (slurmctld, slurmd, slurm-client, munge; Slurm 22.05) are installed with
apt where they are missing. Everything the cluster writes (its configuration, munge key
and socket, state, spool, logs, pid files) lives in one temporary folder, and it listens on
ports chosen free at start, so it neither reads nor disturbs a system's own SLURM or munge.
Exactly the daemons started here are stopped, by the pids their pid files hold.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from debian_packages import Unavailable  # noqa: F401 (the cluster test catches it from here)
from debian_packages import ensure_installed as ensure_debian_packages

PACKAGES = ["slurmctld", "slurmd", "slurm-client", "munge"]
PROGRAMS = ["slurmctld", "slurmd", "sbatch", "srun", "squeue", "scancel", "sinfo", "munged"]


def ensure_installed() -> None:
    """Install the four Debian packages where a program of theirs is missing."""
    ensure_debian_packages(PACKAGES, PROGRAMS)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _node_line() -> str:
    """This machine's node definition as slurmd itself detects it, memory lowered a little."""
    detected = subprocess.run(
        ["slurmd", "-C"], capture_output=True, text=True, check=True
    ).stdout.splitlines()[0]
    fields = dict(item.split("=", 1) for item in detected.split())
    # Leave room for the system, as a real node does; slurmd drains a node that has less.
    fields["RealMemory"] = str(int(int(fields["RealMemory"]) * 0.8))
    return " ".join(f"{key}={value}" for key, value in fields.items()) + " NodeAddr=127.0.0.1"


@dataclass
class Cluster:
    """A started cluster: its folder, the environment its clients need, its daemons' pids."""

    folder: Path
    environment: dict[str, str]
    node: str
    pids: dict[str, int] = field(default_factory=dict)

    def command(self, *arguments: str, check: bool = True) -> str:
        done = subprocess.run(list(arguments), capture_output=True, text=True, env=self.environment)
        if check and done.returncode != 0:
            raise RuntimeError(f"{' '.join(arguments)}: {done.stderr.strip()}")
        return done.stdout

    def jobs(self) -> list[dict[str, str]]:
        """Jobs the controller knows (running, pending and recently ended)."""
        out = self.command("squeue", "--noheader", "--states=all", "--format=%i|%j|%T|%M|%k")
        rows = []
        for line in out.splitlines():
            jobid, name, state, elapsed, comment = line.split("|", 4)
            rows.append(
                {
                    "jobid": jobid,
                    "name": name,
                    "state": state,
                    "elapsed": elapsed,
                    "comment": comment,
                }
            )
        return rows

    def log(self, daemon: str) -> str:
        path = self.folder / f"{daemon}.log"
        return path.read_text(errors="replace") if path.exists() else ""


def _write_configuration(folder: Path) -> Path:
    node = _node_line()
    name = node.split()[0].split("=", 1)[1]
    conf = folder / "slurm.conf"
    conf.write_text(
        "\n".join(
            [
                "ClusterName=dnekit-test",
                f"SlurmctldHost={name}(127.0.0.1)",
                "SlurmUser=root",
                "SlurmdUser=root",
                f"SlurmctldPort={_free_port()}",
                f"SlurmdPort={_free_port()}",
                "AuthType=auth/munge",
                "CredType=cred/munge",
                f"AuthInfo=socket={folder}/munge/munge.socket",
                f"StateSaveLocation={folder}/state",
                f"SlurmdSpoolDir={folder}/spool",
                f"SlurmctldPidFile={folder}/slurmctld.pid",
                f"SlurmdPidFile={folder}/slurmd.pid",
                f"SlurmctldLogFile={folder}/slurmctld.log",
                f"SlurmdLogFile={folder}/slurmd.log",
                "ProctrackType=proctrack/linuxproc",
                "TaskPlugin=task/none",
                "SelectType=select/cons_tres",
                "SelectTypeParameters=CR_Core_Memory",
                # No slurmdbd: sacct cannot answer, so the executor asks squeue, which sees a job
                # until MinJobAge after it ends.
                "AccountingStorageType=accounting_storage/none",
                "JobAcctGatherType=jobacct_gather/none",
                "MinJobAge=600",
                "MpiDefault=none",
                "ReturnToService=2",
                "SchedulerType=sched/backfill",
                "SlurmctldTimeout=30",
                "SlurmdTimeout=30",
                node + " State=UNKNOWN",
                f"PartitionName=normal Nodes={name} Default=YES MaxTime=INFINITE State=UP",
                "",
            ]
        )
    )
    return conf


def _wait_for(condition, seconds: float, what: str, cluster: Cluster | None = None) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.2)
    logs = (
        ""
        if cluster is None
        else "\n".join(
            f"--- {daemon}.log\n{cluster.log(daemon)[-2000:]}" for daemon in ("slurmctld", "slurmd")
        )
    )
    raise RuntimeError(f"timed out after {seconds:.0f} s waiting for {what}\n{logs}")


def _read_pid(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie child of ours is gone for every purpose here.
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _stop(pid: int, seconds: float = 15) -> None:
    if not _alive(pid):
        return
    os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + seconds
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    if _alive(pid):
        os.kill(pid, signal.SIGKILL)


@contextmanager
def one_node_cluster():
    """Install (where needed), start, yield a Cluster, and stop exactly its daemons."""
    ensure_installed()
    # munged wants every folder above its socket searchable by all and none writable by
    # others, so the folder is made by hand (a pytest tmp_path is private to root).
    folder = Path(tempfile.mkdtemp(prefix="dnekit-slurm-"))
    folder.chmod(0o755)
    for part in ("munge", "state", "spool"):
        (folder / part).mkdir(mode=0o755)
    key = folder / "munge" / "munge.key"
    key.write_bytes(os.urandom(128))
    key.chmod(0o600)
    conf = _write_configuration(folder)
    environment = {**os.environ, "SLURM_CONF": str(conf)}
    for variable in [
        name
        for name in environment
        if name.startswith("SBATCH_") or name.startswith("SLURM_") and name != "SLURM_CONF"
    ]:
        del environment[variable]
    # The executor's job step drops every SLURM_ variable, SLURM_CONF too, before it calls
    # srun inside the job; a real cluster's srun finds /etc/slurm/slurm.conf (or its
    # configless cache), ours is told where its configuration is by this wrapper.
    (folder / "bin").mkdir(mode=0o755)
    wrapper = folder / "bin" / "srun"
    wrapper.write_text(f'#!/bin/sh\nSLURM_CONF={conf} exec {shutil.which("srun")} "$@"\n')
    wrapper.chmod(0o755)
    environment["PATH"] = f"{folder / 'bin'}{os.pathsep}{environment.get('PATH', '')}"
    node = conf.read_text().split("\nNodeName=", 1)[1].split()[0]
    cluster = Cluster(folder, environment, node)
    daemons = {
        "munged": (
            [
                "munged",
                f"--socket={folder}/munge/munge.socket",
                f"--pid-file={folder}/munged.pid",
                f"--log-file={folder}/munged.log",
                f"--seed-file={folder}/munge/seed",
                f"--key-file={key}",
            ],
            folder / "munged.pid",
        ),
        "slurmctld": (["slurmctld", "-f", str(conf), "-i"], folder / "slurmctld.pid"),
        "slurmd": (["slurmd", "-f", str(conf)], folder / "slurmd.pid"),
    }
    try:
        for name, (command, pid_file) in daemons.items():
            # Each daemon forks into the background and writes its pid file.
            started = subprocess.run(command, capture_output=True, text=True, env=environment)
            if started.returncode != 0:
                raise RuntimeError(f"{name} did not start: {started.stderr.strip()}")
            _wait_for(
                lambda pid_file=pid_file: _read_pid(pid_file) is not None,
                20,
                f"{name}'s pid file",
                cluster,
            )
            cluster.pids[name] = _read_pid(pid_file)

        def node_idle() -> bool:
            state = cluster.command("sinfo", "--noheader", "--format=%T", check=False)
            return state.strip() == "idle"

        _wait_for(node_idle, 60, "the node to be idle", cluster)
        yield cluster
    finally:
        # Jobs first (only this cluster's: the clients talk to our controller), so no job
        # step outlives the daemons, then the daemons in reverse order of starting.
        if "slurmctld" in cluster.pids and _alive(cluster.pids["slurmctld"]):
            cluster.command("scancel", "--user", str(os.geteuid()), check=False)
            try:
                _wait_for(
                    lambda: (
                        not [
                            job
                            for job in cluster.jobs()
                            if job["state"] in ("RUNNING", "PENDING", "COMPLETING")
                        ]
                    ),
                    30,
                    "jobs to end",
                )
            except RuntimeError:
                pass
        for name in reversed(list(cluster.pids)):
            _stop(cluster.pids[name])
        shutil.rmtree(folder, ignore_errors=True)
