"""A throw-away single-node SLURM cluster on localhost, for the cluster tests.

Installs Debian's SLURM and munge if missing (``apt-get``, idempotent), writes its
own ``slurm.conf`` (CPUs from ``nproc``, RealMemory from ``/proc/meminfo``), starts
``munged``, ``slurmctld`` and ``slurmd`` in the foreground as child processes,
waits until ``sinfo`` shows the node idle, and at the end stops exactly the
daemons it started, by their PIDs.

Usable from pytest (see ``conftest.py``) or by hand::

    python tests/cluster/slurm_cluster.py up      # start, print how to use it
    python tests/cluster/slurm_cluster.py down    # stop what ``up`` started

Needs root (the daemons and ``/etc/slurm/slurm.conf``). The configuration is
written to ``/etc/slurm/slurm.conf`` because job steps started inside a job
(``srun --mpi=pmix`` of the MPI rule) do not see ``SLURM_CONF``: Snakemake's
job-step executor strips every ``SLURM_*`` variable but the job id. A
``slurm.conf`` not written by this module is never overwritten.

There can be one such cluster per machine (fixed ports, one ``slurm.conf``): a
machine-wide lock makes a second test session wait until the first one has
stopped its cluster. A cluster started by hand with ``up`` holds no lock and is
stopped and started anew by the next test session.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

APT_PACKAGES = ["munge", "slurm-wlm", "slurm-client", "libpmix-dev"]
REQUIRED_FILES = [
    "/usr/sbin/munged",
    "/usr/sbin/slurmctld",
    "/usr/sbin/slurmd",
    "/usr/bin/sinfo",
    "/usr/bin/sbatch",
    "/usr/bin/srun",
    "/usr/lib/x86_64-linux-gnu/libpmix.so",
]
SLURM_CONF = Path("/etc/slurm/slurm.conf")
MARKER = "# Written by cathode-dem tests/cluster/slurm_cluster.py; removed when it stops."
BASE_DIR = Path(os.environ.get("CATHODE_TEST_SLURM_DIR", "/var/tmp/cathode-dem-slurm"))
MUNGE_SOCKET = Path("/run/munge/munge.socket.2")
# One cluster per machine (fixed ports, /etc/slurm/slurm.conf): a second test
# session waits this long for the first one's cluster to stop.
LOCK_WAIT = float(os.environ.get("CATHODE_TEST_SLURM_WAIT", "3600"))
NODE = "localhost"
PARTITION = "debug"


class SlurmUnavailableError(RuntimeError):
    """SLURM cannot be installed or started here (the tests skip or fail on this)."""


def _run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, text=True, capture_output=True, **kw)


def _missing_files() -> list[str]:
    return [f for f in REQUIRED_FILES if not Path(f).exists()]


def install() -> None:
    """apt-get install SLURM, munge and PMIx, only if something is missing."""
    if not _missing_files():
        return
    if os.geteuid() != 0:
        raise SlurmUnavailableError("SLURM is not installed and installing it needs root")
    if shutil.which("apt-get") is None:
        raise SlurmUnavailableError("SLURM is not installed and there is no apt-get")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    steps = [
        ["apt-get", "update", "-qq"],
        ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *APT_PACKAGES],
    ]
    for cmd in steps:
        res = _run(cmd, env=env)
        if res.returncode != 0:
            raise SlurmUnavailableError(
                f"`{' '.join(cmd)}` failed ({res.returncode}): {res.stderr.strip()[-2000:]}"
            )
    if missing := _missing_files():
        raise SlurmUnavailableError(f"after apt-get install these are still missing: {missing}")


def _mem_total_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) // 1024
    raise SlurmUnavailableError("no MemTotal in /proc/meminfo")


def slurm_conf_text(base: Path, cpus: int, mem_mb: int, user: str) -> str:
    return f"""{MARKER}
ClusterName=cathodetest
SlurmctldHost={NODE}
SlurmctldPort=6817
SlurmdPort=6818
SlurmUser={user}
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation={base}/ctld
SlurmdSpoolDir={base}/d
SlurmctldPidFile={base}/run/slurmctld.pid
SlurmdPidFile={base}/run/slurmd.pid
SlurmctldLogFile={base}/log/slurmctld.log
SlurmdLogFile={base}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=3600
KillWait=10
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
NodeName={NODE} NodeHostname={NODE} CPUs={cpus} RealMemory={mem_mb} State=UNKNOWN
PartitionName={PARTITION} Nodes={NODE} Default=YES MaxTime=INFINITE State=UP
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie child of ours counts as gone
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat.rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def stop_pid(pid: int, name: str, timeout: float = 15.0) -> None:
    """SIGTERM one process by PID (only if it still is `name`), SIGKILL after `timeout`."""
    if not _alive(pid) or not _comm(pid).startswith(name[:15]):
        return
    os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:  # reap it if it is our child
            if os.waitpid(pid, os.WNOHANG)[0] == pid:
                return
        except ChildProcessError:
            pass
        if not _alive(pid):
            return
        time.sleep(0.2)
    os.kill(pid, signal.SIGKILL)


@dataclass
class SlurmCluster:
    """The running cluster: what was started (PIDs) and where it keeps its files."""

    base: Path = BASE_DIR
    cpus: int = 0
    mem_mb: int = 0
    pids: dict[str, int] = field(default_factory=dict)  # daemon name -> PID we started
    _lock: object = None  # open file holding the machine-wide flock while we run

    @property
    def state_file(self) -> Path:
        return self.base / "started.json"

    @property
    def partition(self) -> str:
        return PARTITION

    # -- start -------------------------------------------------------------------
    def start(self, timeout: float = 90.0) -> SlurmCluster:
        if os.geteuid() != 0:
            raise SlurmUnavailableError("starting slurmctld/slurmd needs root")
        install()
        self._acquire_lock()
        self._stop_stale()
        if SLURM_CONF.exists() and not SLURM_CONF.read_text().startswith(MARKER):
            raise SlurmUnavailableError(
                f"{SLURM_CONF} exists and was not written by this test; not overwriting it"
            )
        self.cpus = os.cpu_count() or 1
        self.mem_mb = _mem_total_mb()
        user = "slurm" if _run(["id", "-u", "slurm"]).returncode == 0 else "root"
        for sub in ("ctld", "d"):
            # a fresh cluster every time: a killed run's queue would be recovered and requeued
            shutil.rmtree(self.base / sub, ignore_errors=True)
        for sub in ("ctld", "d", "run", "log"):
            (self.base / sub).mkdir(parents=True, exist_ok=True)
            shutil.chown(self.base / sub, user, user)
        shutil.chown(self.base, user, user)
        SLURM_CONF.parent.mkdir(parents=True, exist_ok=True)
        SLURM_CONF.write_text(slurm_conf_text(self.base, self.cpus, self.mem_mb, user))
        try:
            self._start_munge()
            self._spawn("slurmctld", ["/usr/sbin/slurmctld", "-D", "-i"])
            self._spawn("slurmd", ["/usr/sbin/slurmd", "-D", "-N", NODE])
            self._wait_idle(timeout)
        except BaseException:
            self.stop()
            raise
        return self

    def _acquire_lock(self) -> None:
        """Wait until no other process on this machine runs its test cluster."""
        self.base.mkdir(parents=True, exist_ok=True)
        handle = open(self.base.parent / f"{self.base.name}.lock", "w")  # noqa: SIM115
        deadline = time.monotonic() + LOCK_WAIT
        told = False
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                self._lock = handle
                return
            except BlockingIOError:
                if time.monotonic() > deadline:
                    handle.close()
                    raise SlurmUnavailableError(
                        f"another process has held the test cluster for {LOCK_WAIT:.0f} s"
                    ) from None
                if not told:
                    print("waiting for another session's test SLURM to stop", file=sys.stderr)
                    told = True
                time.sleep(5)

    def _start_munge(self) -> None:
        if MUNGE_SOCKET.exists() and self._munge_works():
            return  # somebody's munged already serves this machine: use it, never stop it
        run_dir = MUNGE_SOCKET.parent
        run_dir.mkdir(parents=True, exist_ok=True)
        shutil.chown(run_dir, "munge", "munge")
        run_dir.chmod(0o755)
        key = Path("/etc/munge/munge.key")
        if not key.exists():
            res = _run(["/usr/sbin/mungekey", "--create", "--keyfile", str(key)])
            if res.returncode != 0:
                raise SlurmUnavailableError(f"cannot create {key}: {res.stderr}")
            shutil.chown(key, "munge", "munge")
            key.chmod(0o600)
        for d in ("/var/log/munge", "/var/lib/munge"):
            Path(d).mkdir(parents=True, exist_ok=True)
            shutil.chown(d, "munge", "munge")
        cmd = ["/usr/sbin/runuser", "-u", "munge", "--", "/usr/sbin/munged", "-F"]
        self._spawn("munged", cmd)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if MUNGE_SOCKET.exists() and self._munge_works():
                return
            time.sleep(0.3)
        raise SlurmUnavailableError("munged did not come up (see /var/log/munge/munged.log)")

    @staticmethod
    def _munge_works() -> bool:
        enc = _run(["munge", "-n"])
        return enc.returncode == 0 and _run(["unmunge"], input=enc.stdout).returncode == 0

    def _spawn(self, name: str, cmd: list[str]) -> None:
        log = open(self.base / "log" / f"{name}.stdout", "ab")  # noqa: SIM115
        proc = subprocess.Popen(
            cmd,
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
        log.close()
        if name == "munged":
            # runuser forks munged and waits for it; record munged's own PID
            time.sleep(0.5)
            kids = _run(["pgrep", "-P", str(proc.pid), "-x", "munged"]).stdout.split()
            self.pids["runuser"] = proc.pid
            if kids:
                self.pids[name] = int(kids[0])
        else:
            self.pids[name] = proc.pid
        self.state_file.write_text(json.dumps(self.pids))
        time.sleep(0.5)
        if proc.poll() is not None:
            raise SlurmUnavailableError(
                f"{name} exited at once ({proc.returncode}); see {self.base}/log/{name}.*"
            )

    def _wait_idle(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        state = ""
        while time.monotonic() < deadline:
            res = _run(["sinfo", "-h", "-N", "-n", NODE, "-o", "%T"])
            state = res.stdout.strip()
            if res.returncode == 0 and state == "idle":
                return
            for name in ("slurmctld", "slurmd"):
                if not _alive(self.pids.get(name, -1)):
                    raise SlurmUnavailableError(f"{name} died; see {self.base}/log/")
            time.sleep(1)
        raise SlurmUnavailableError(
            f"node {NODE} not idle after {timeout:.0f} s (state {state!r}); see {self.base}/log/"
        )

    # -- stop --------------------------------------------------------------------
    def cancel_jobs(self) -> None:
        """Cancel what is left in the queue (the cluster is ours alone) and wait briefly."""
        if not _alive(self.pids.get("slurmctld", -1)):
            return
        ids = _run(["squeue", "-h", "-o", "%i"]).stdout.split()
        if ids:
            _run(["scancel", *ids])
            deadline = time.monotonic() + 30
            while (
                time.monotonic() < deadline
                and _run(["squeue", "-h", "-t", "PD,R,CG", "-o", "%i"]).stdout.strip()
            ):
                time.sleep(1)

    def stop(self) -> None:
        if self._lock is None:
            return  # never started (or another session's cluster): nothing of ours to stop
        self.cancel_jobs()
        for name in ("slurmd", "slurmctld", "munged", "runuser"):
            pid = self.pids.pop(name, None)
            if pid is not None:
                stop_pid(pid, name)
        if SLURM_CONF.exists() and SLURM_CONF.read_text().startswith(MARKER):
            SLURM_CONF.unlink()
        if self.state_file.exists():
            self.state_file.unlink()
        self._lock.close()
        self._lock = None

    def _stop_stale(self) -> None:
        """Stop daemons a previous, interrupted run of this module left (their PIDs are on file).

        Called with the lock held: whoever wrote the file is gone (or was `up`)."""
        if self.state_file.exists():
            try:
                stale = json.loads(self.state_file.read_text())
            except ValueError:
                stale = {}
            for name in ("slurmd", "slurmctld", "munged", "runuser"):
                if name in stale:
                    stop_pid(int(stale[name]), name)
            self.state_file.unlink()

    # -- helpers for tests -------------------------------------------------------
    def env(self) -> dict[str, str]:
        return dict(os.environ)

    def logs(self) -> str:
        out = []
        for f in sorted((self.base / "log").glob("*")):
            out.append(f"==> {f} <==\n" + f.read_text(errors="replace")[-4000:])
        return "\n".join(out)


def main(argv: list[str]) -> int:
    if argv[1:2] == ["up"]:
        c = SlurmCluster().start()
        print(f"single-node SLURM up: node {NODE}, {c.cpus} CPUs, {c.mem_mb} MB, pids {c.pids}")
        print(f"stop it with: {sys.executable} {argv[0]} down")
        return 0
    if argv[1:2] == ["down"]:
        c = SlurmCluster()
        c._acquire_lock()
        if c.state_file.exists():
            c.pids = json.loads(c.state_file.read_text())
        c.stop()
        print("stopped")
        return 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
