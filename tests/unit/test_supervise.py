"""A launcher and everything it starts end together, even when their workflow is SIGKILLed.

The stand-in launcher behaves like ``mpirun``: it puts its "rank" in a process
group of its own, so signalling the launcher or its group misses the rank.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from cathode_dem.simulate import supervise

# A "mpirun": forks a rank into its own process group (as Open MPI does), waits for it.
# The rank ignores SIGTERM and, if still alive after `delay` s, writes `late` (a file
# a surviving LIGGGHTS would write after its driver is gone).
LAUNCHER = textwrap.dedent(
    """
    import os, signal, sys, time
    late, delay = sys.argv[1], float(sys.argv[2])
    pid = os.fork()
    if pid == 0:
        os.setpgid(0, 0)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        open(late + ".rank", "w").write(str(os.getpid()))
        time.sleep(delay)
        open(late, "w").write("written after the driver was gone")
        os._exit(0)
    os.waitpid(pid, 0)
    """
)

# A simulate driver: starts the launcher in its own session, stops it whole when orphaned.
DRIVER = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    from cathode_dem.simulate import supervise
    launched = supervise.Launched(
        [sys.executable, "-c", sys.argv[1], sys.argv[2], sys.argv[3]], Path.cwd(), None
    )
    open(sys.argv[2] + ".sid", "w").write(str(launched.sid))
    try:
        print(launched.wait(stop=supervise.parent_watch()), flush=True)
    finally:
        launched.end()
    """
)

# A snakemake: starts the driver, then waits (until SIGKILLed).
WORKFLOW = textwrap.dedent(
    """
    import subprocess, sys, time
    subprocess.Popen([sys.executable, "-c", *sys.argv[1:]])
    time.sleep(600)
    """
)


def _wait_for(path: Path, timeout: float = 20.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.read_text():
            return path.read_text()
        time.sleep(0.02)
    raise AssertionError(f"{path} never appeared")


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")


def test_end_reaches_ranks_in_their_own_process_groups(tmp_path):
    late = tmp_path / "late"
    launched = supervise.Launched(
        [sys.executable, "-c", LAUNCHER, str(late), "30"], tmp_path, subprocess.DEVNULL
    )
    rank = int(_wait_for(Path(f"{late}.rank")))
    assert os.getpgid(rank) != os.getpgid(launched.proc.pid)  # as mpirun does it
    assert os.getsid(rank) == launched.sid
    start = time.monotonic()
    launched.end(grace=0.5)  # the rank ignores SIGTERM: SIGKILL after the grace period
    assert time.monotonic() - start < 5
    assert not _alive(rank)
    assert launched.members() == []
    assert launched.proc.returncode is not None


def test_orphaned_driver_ends_its_whole_run_before_it_exits(tmp_path):
    """SIGKILL to the workflow: no process of the run survives, nothing is written later."""
    late = tmp_path / "late"
    env = {**os.environ, "PYTHONPATH": str(Path(supervise.__file__).parents[1])}
    workflow = subprocess.Popen(
        [sys.executable, "-c", WORKFLOW, DRIVER, LAUNCHER, str(late), "4"],
        cwd=tmp_path,
        env=env,
        start_new_session=True,
    )
    rank = int(_wait_for(Path(f"{late}.rank")))
    started = time.monotonic()
    sid = int(_wait_for(Path(f"{late}.sid")))
    members = supervise.session_members(sid)
    assert rank in members and sid in members
    workflow.kill()
    workflow.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and supervise.session_members(sid):
        time.sleep(0.05)
    assert supervise.session_members(sid) == [], "processes of the run outlived their workflow"
    assert not _alive(rank)
    time.sleep(max(0.0, started + 4.5 - time.monotonic()))  # past the rank's late write
    assert not late.exists(), "a process of the run wrote after its workflow was gone"


def test_signals_are_deferred_during_cleanup_and_delivered_after():
    received = []
    previous = signal.signal(signal.SIGUSR1, lambda signum, frame: received.append(signum))
    try:
        with supervise.signals_deferred([signal.SIGUSR1]):
            os.kill(os.getpid(), signal.SIGUSR1)
            time.sleep(0.05)
            assert received == []
        assert received == [signal.SIGUSR1]
    finally:
        signal.signal(signal.SIGUSR1, previous)


def test_ending_a_finished_run_returns_at_once(tmp_path):
    launched = supervise.Launched(["true"], tmp_path, subprocess.DEVNULL)
    launched.proc.wait()
    start = time.monotonic()
    launched.end(grace=1.0)
    assert time.monotonic() - start < 0.5


def test_the_launcher_gets_sigterm_when_its_driver_dies(tmp_path):
    """SIGKILL to the driver itself: the kernel tells the launcher (mpirun forwards it)."""
    driver = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time; from pathlib import Path;"
            "from cathode_dem.simulate import supervise;"
            "run = supervise.Launched(['sleep', '60'], Path.cwd(), None);"
            "print(run.sid, flush=True); time.sleep(60)",
        ],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(Path(supervise.__file__).parents[1])},
        stdout=subprocess.PIPE,
        text=True,
    )
    sid = int(driver.stdout.readline())
    try:
        assert supervise.session_members(sid) == [sid]
        driver.kill()
        driver.wait()
        deadline = time.monotonic() + 5
        while supervise.session_members(sid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert supervise.session_members(sid) == []
    finally:
        supervise.end_session(sid, grace=0.1)  # leave nothing behind if it failed


def test_a_new_driver_ends_what_a_dead_one_left_in_the_work_folder(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    leftover = subprocess.Popen(["sleep", "60"], cwd=work, start_new_session=True)
    unrelated = subprocess.Popen(["sleep", "60"], cwd=tmp_path, start_new_session=True)
    (work / ".lock").write_text(f'{{"driver": 1, "sessions": [{leftover.pid}, {unrelated.pid}]}}')
    lock = supervise.WorkFolderLock(work)
    try:
        lock.acquire()
        assert leftover.wait(timeout=5) is not None
        assert unrelated.poll() is None  # not working in this folder: not ours to end
    finally:
        lock.release()
        unrelated.kill()
        unrelated.wait()
