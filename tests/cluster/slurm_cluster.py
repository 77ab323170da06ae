"""A real one-node SLURM cluster on localhost, for the scale-out tests and their benchmark.

Debian's packages (slurmctld, slurmd, slurm-client, munge; Slurm 22.05) are installed with
apt where they are missing. Everything the cluster writes (its configuration, munge key
and socket, state, spool, logs, pid files) lives in one temporary folder, and it listens on
ports chosen free at start, so it neither reads nor disturbs a system's own SLURM or munge.
Exactly the daemons started here are stopped, by the pids their pid files hold.

With `accounting=True` the cluster is as most sites run theirs: slurmdbd (Debian's
`slurmdbd`) keeps the job records in a MariaDB server (`mariadb-server`) that is started
here on its own data folder, socket and port, so `sacct` answers, with an account
`dnekit` that root may charge. A system's own MariaDB, if one runs, is never touched.
"""

from __future__ import annotations

import os
import re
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
ACCOUNTING_PACKAGES = ["slurmdbd", "mariadb-server", "mariadb-client"]
ACCOUNTING_PROGRAMS = ["slurmdbd", "mariadbd", "mariadb-install-db", "mariadb", "sacctmgr"]
# The account the accounting cluster's jobs are charged to.
ACCOUNT = "dnekit"


def ensure_installed(accounting: bool = False) -> None:
    """Install the Debian packages where a program of theirs is missing."""
    ensure_debian_packages(PACKAGES, PROGRAMS)
    if accounting:
        ensure_debian_packages(ACCOUNTING_PACKAGES, ACCOUNTING_PROGRAMS)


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


def _write_configuration(folder: Path, accounting_port: int | None) -> Path:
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
                *(
                    [
                        # No slurmdbd: sacct cannot answer, so the executor asks squeue.
                        "AccountingStorageType=accounting_storage/none",
                        "JobAcctGatherType=jobacct_gather/none",
                    ]
                    if accounting_port is None
                    else [
                        "AccountingStorageType=accounting_storage/slurmdbd",
                        "AccountingStorageHost=127.0.0.1",
                        f"AccountingStoragePort={accounting_port}",
                        # Messages to slurmdbd are signed by the munged whose socket this
                        # names (AuthInfo above is for the other daemons).
                        f"AccountingStoragePass={folder}/munge/munge.socket",
                        # Jobs must name an account that exists, as at most sites.
                        "AccountingStorageEnforce=associations",
                        "JobAcctGatherType=jobacct_gather/linux",
                        "JobAcctGatherFrequency=5",
                    ]
                ),
                # squeue sees a job until MinJobAge after it ends (where the executor is
                # told to ask squeue rather than sacct).
                "MinJobAge=600",
                "MpiDefault=none",
                "ReturnToService=2",
                "SchedulerType=sched/backfill",
                "SlurmctldTimeout=30",
                f"SlurmdTimeout={30 if accounting_port is None else 10}",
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
            f"--- {daemon}.log\n{cluster.log(daemon)[-2000:]}"
            for daemon in ("slurmctld", "slurmd", "slurmdbd", "mariadbd")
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


def _write_database_configuration(folder: Path, database_port: int) -> tuple[Path, int]:
    """slurmdbd.conf beside slurm.conf (where slurmdbd looks), for the database at the port."""
    dbd_port = _free_port()
    conf = folder / "slurmdbd.conf"
    conf.write_text(
        "\n".join(
            [
                "AuthType=auth/munge",
                f"AuthInfo=socket={folder}/munge/munge.socket",
                "DbdHost=localhost",
                "DbdAddr=127.0.0.1",
                f"DbdPort={dbd_port}",
                "SlurmUser=root",
                f"PidFile={folder}/slurmdbd.pid",
                f"LogFile={folder}/slurmdbd.log",
                "StorageType=accounting_storage/mysql",
                "StorageHost=127.0.0.1",
                f"StoragePort={database_port}",
                "StorageUser=slurm",
                f"StoragePass={DATABASE_PASSWORD}",
                "StorageLoc=slurm_acct_db",
                "",
            ]
        )
    )
    # slurmdbd refuses a configuration (it holds a password) that others may read.
    conf.chmod(0o600)
    return conf, dbd_port


# The database user slurmdbd logs in as; the server listens on 127.0.0.1 only and lives as
# long as the test.
DATABASE_PASSWORD = "dnekit-test"


def _start_database(cluster: Cluster, port: int) -> None:
    """A MariaDB server of our own: its data folder, socket, port; a user for slurmdbd."""
    folder = cluster.folder
    data = folder / "database"
    socket_path = folder / "database.socket"
    install = subprocess.run(
        [
            "mariadb-install-db",
            "--no-defaults",
            f"--datadir={data}",
            "--user=root",
            "--skip-test-db",
            "--auth-root-authentication-method=socket",
        ],
        capture_output=True,
        text=True,
    )
    if install.returncode != 0:
        raise RuntimeError(f"mariadb-install-db failed: {install.stderr.strip()[-1000:]}")
    # mariadbd stays in the foreground; its pid is the process started here.
    log = (folder / "mariadbd.log").open("w")
    server = subprocess.Popen(
        [
            "mariadbd",
            "--no-defaults",
            f"--datadir={data}",
            f"--socket={socket_path}",
            f"--port={port}",
            "--bind-address=127.0.0.1",
            f"--pid-file={folder}/mariadbd.pid",
            "--user=root",
            # slurmdbd's advice for its tables (it warns below these).
            "--innodb-buffer-pool-size=128M",
            "--innodb-lock-wait-timeout=900",
        ],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    log.close()
    cluster.pids["mariadbd"] = server.pid
    client = ["mariadb", "--no-defaults", f"--socket={socket_path}", "--user=root"]

    def answers() -> bool:
        if server.poll() is not None:
            raise RuntimeError(f"mariadbd ended: {cluster.log('mariadbd')[-2000:]}")
        return subprocess.run([*client, "-e", "SELECT 1"], capture_output=True).returncode == 0

    _wait_for(answers, 60, "the database to answer", cluster)
    statements = (
        f"CREATE USER 'slurm'@'127.0.0.1' IDENTIFIED BY '{DATABASE_PASSWORD}';"
        "GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';"
    )
    subprocess.run([*client, "-e", statements], check=True, capture_output=True)


def _start_daemon(cluster: Cluster, name: str, command: list[str], pid_file: Path) -> None:
    """Start a daemon that forks into the background and writes its pid file."""
    started = subprocess.run(command, capture_output=True, text=True, env=cluster.environment)
    if started.returncode != 0:
        raise RuntimeError(f"{name} did not start: {started.stderr.strip()}")
    _wait_for(lambda: _read_pid(pid_file) is not None, 20, f"{name}'s pid file", cluster)
    cluster.pids[name] = _read_pid(pid_file)


def start_slurmd(cluster: Cluster) -> None:
    """(Re)start the node's slurmd, as after a node's repair."""
    pid_file = cluster.folder / "slurmd.pid"
    pid_file.unlink(missing_ok=True)
    _start_daemon(cluster, "slurmd", ["slurmd", "-f", str(cluster.folder / "slurm.conf")], pid_file)


def node_state(cluster: Cluster) -> str:
    """The node's state as sinfo gives it (idle, mixed, down*, ...)."""
    return cluster.command("sinfo", "--noheader", "--format=%T", check=False).strip()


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


def _step_daemons(job_ids: set[str]) -> list[int]:
    """Pids of the slurmstepd processes (they detach from slurmd) of these jobs."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            step = re.match(rb"slurmstepd: \[(\d+)\.", (entry / "cmdline").read_bytes())
        except OSError:
            continue
        if step and step.group(1).decode() in job_ids:
            found.append(int(entry.name))
    return found


def fail_node(cluster: Cluster) -> list[str]:
    """Fail the node as a power cut would: slurmd and every process of the running jobs are
    killed at once (no job reports its end). Returns the ids of the jobs that were running."""
    running = {job["jobid"] for job in cluster.jobs() if job["state"] == "RUNNING"}
    os.kill(cluster.pids["slurmd"], signal.SIGKILL)
    for pid in _step_daemons(running):
        os.kill(pid, signal.SIGKILL)
    for job_id in running:
        for pid in job_processes(job_id):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    return sorted(running)


@contextmanager
def one_node_cluster(accounting: bool = False):
    """Install (where needed), start, yield a Cluster, and stop exactly its daemons."""
    ensure_installed(accounting)
    # munged wants every folder above its socket searchable by all and none writable by
    # others, so the folder is made by hand (a pytest tmp_path is private to root).
    folder = Path(tempfile.mkdtemp(prefix="dnekit-slurm-"))
    folder.chmod(0o755)
    for part in ("munge", "state", "spool"):
        (folder / part).mkdir(mode=0o755)
    key = folder / "munge" / "munge.key"
    key.write_bytes(os.urandom(128))
    key.chmod(0o600)
    database_port = _free_port()
    dbd_port = None
    if accounting:
        _, dbd_port = _write_database_configuration(folder, database_port)
    conf = _write_configuration(folder, dbd_port)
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
    try:
        _start_daemon(
            cluster,
            "munged",
            [
                "munged",
                f"--socket={folder}/munge/munge.socket",
                f"--pid-file={folder}/munged.pid",
                f"--log-file={folder}/munged.log",
                f"--seed-file={folder}/munge/seed",
                f"--key-file={key}",
            ],
            folder / "munged.pid",
        )
        if accounting:
            _start_database(cluster, database_port)
            _start_daemon(cluster, "slurmdbd", ["slurmdbd"], folder / "slurmdbd.pid")
            # The cluster, an account and root's association with it, before the controller
            # starts (slurmdbd may take a moment to accept its first client).
            refusals = []

            def cluster_added() -> bool:
                added = subprocess.run(
                    ["sacctmgr", "--immediate", "add", "cluster", "dnekit-test"],
                    capture_output=True,
                    text=True,
                    env=environment,
                )
                refusals.append(added.stderr.strip() or added.stdout.strip())
                return added.returncode == 0

            try:
                _wait_for(cluster_added, 30, "slurmdbd to accept the cluster", cluster)
            except RuntimeError as error:
                raise RuntimeError(f"sacctmgr: {refusals[-1]}\n{error}") from None
            cluster.command("sacctmgr", "--immediate", "add", "account", ACCOUNT)
            cluster.command("sacctmgr", "--immediate", "add", "user", "root", f"account={ACCOUNT}")
        _start_daemon(
            cluster, "slurmctld", ["slurmctld", "-f", str(conf), "-i"], folder / "slurmctld.pid"
        )
        start_slurmd(cluster)

        _wait_for(lambda: node_state(cluster) == "idle", 60, "the node to be idle", cluster)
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
