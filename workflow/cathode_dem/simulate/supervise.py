"""Start a launcher (mpirun, srun) in its own session and end it whole.

``mpirun`` puts every rank in a process group of its own, so killing ``mpirun``
(or its group) leaves the LIGGGHTS ranks running for seconds: long enough to
write the next segment's files after their driver is gone. A session keeps
them together: every process the launcher starts stays in the session it
created (unless it calls ``setsid``, which neither Open MPI nor LIGGGHTS do),
so ending "the run" means signalling every member of that session until none
is left. The work folder's lock names that session, so a driver that follows
one that died ends what it left. Linux only (``/proc``), like the rest of the
run control.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import fcntl
import json
import logging
import os
import signal
import subprocess
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import IO

log = logging.getLogger(__name__)

# SIGTERM first: mpirun forwards it to its ranks and exits; LIGGGHTS has no handler
# and dies at once. Whatever is left after the grace period gets SIGKILL.
GRACE_SECONDS = 2.0
# How often a waiting driver checks that its workflow is still there.
POLL_SECONDS = 0.25
# After SIGKILL only an unkillable process (uninterruptible I/O) can remain.
KILL_WAIT_SECONDS = 10.0
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
_PR_SET_PDEATHSIG = 1


class StopFailedError(RuntimeError):
    """Processes of a run survived SIGKILL (the message names them)."""


def _proc_stat(pid: int) -> tuple[str, int, int] | None:
    """(state, process group, session) of ``pid``; None if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[2]), int(fields[3])


def session_members(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid``."""
    members = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        stat = _proc_stat(int(entry.name))
        if stat is not None and stat[2] == sid and stat[0] not in ("Z", "X"):
            members.append(int(entry.name))
    return members


def _signal_all(pids: Sequence[int], signum: int) -> None:
    for pid in pids:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signum)


def end_session(
    sid: int,
    grace: float = GRACE_SECONDS,
    reap: Callable[[], object] | None = None,
    keep: Callable[[int], bool] | None = None,
) -> list[int]:
    """SIGTERM every member of session ``sid``, SIGKILL what is left after ``grace`` s.

    Returns only once no member is alive (``reap`` is called while waiting, so
    a launcher that is our own child does not linger as a zombie); raises
    StopFailedError if some survive SIGKILL. ``keep(pid)`` false excludes a member
    (used to spare unrelated processes when the session id may have been
    reused). Returns the pids that were signalled.
    """

    def members() -> list[int]:
        if reap is not None:
            reap()
        return [p for p in session_members(sid) if keep is None or keep(p)]

    signalled: list[int] = []
    for signum, wait in ((signal.SIGTERM, grace), (signal.SIGKILL, KILL_WAIT_SECONDS)):
        until = time.monotonic() + wait
        sent: set[int] = set()
        while alive := members():
            new = [p for p in alive if p not in sent]
            _signal_all(new, signum)  # processes started meanwhile get the signal too
            sent.update(new)
            signalled += [p for p in new if p not in signalled]
            if time.monotonic() > until:
                break
            time.sleep(0.05)
        else:
            return signalled
    raise StopFailedError(f"processes {members()} of session {sid} survived SIGKILL")


@contextlib.contextmanager
def signals_deferred(signals: Sequence[int] = STOP_SIGNALS) -> Iterator[None]:
    """Hold back ``signals`` (delivered on exit) so a second Ctrl-C cannot cut a clean-up short."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _die_with_parent_hook() -> Callable[[], None] | None:
    """A pre-exec hook asking Linux to SIGTERM the child when its parent dies."""
    name = ctypes.util.find_library("c")
    if name is None:
        return None
    try:
        prctl = ctypes.CDLL(name, use_errno=True).prctl
    except (OSError, AttributeError):
        return None

    def hook() -> None:
        prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)

    return hook


class Launched:
    """A command started as the leader of a new session; ``end`` stops all it started.

    The launcher also gets SIGTERM from the kernel if its parent (the driver)
    dies without cleaning up, e.g. by SIGKILL.
    """

    def __init__(self, cmd: Sequence[str], cwd: Path, stdout: IO[bytes] | int | None) -> None:
        self.proc = subprocess.Popen(
            list(cmd),
            cwd=cwd,
            stdout=stdout,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            # safe here: the driver that starts LIGGGHTS has a single thread
            preexec_fn=_die_with_parent_hook(),
        )
        self.sid = self.proc.pid

    def members(self) -> list[int]:
        """Live processes of the run (the launcher and everything it started)."""
        self.proc.poll()
        return session_members(self.sid)

    def wait(self, stop: Callable[[], str | None]) -> int | str:
        """Wait for the launcher; every POLL_SECONDS ask ``stop()``.

        Returns the launcher's exit code, or the reason ``stop()`` gave (the run
        is then ended whole before returning).
        """
        while True:
            try:
                return self.proc.wait(timeout=POLL_SECONDS)
            except subprocess.TimeoutExpired:
                reason = stop()
                if reason:
                    self.end()
                    return reason

    def end(self, grace: float = GRACE_SECONDS) -> None:
        """SIGTERM all processes of the run, SIGKILL any left after ``grace`` s; wait for all."""
        with signals_deferred():
            signalled = end_session(self.sid, grace, reap=self.proc.poll)
            if self.proc.poll() is None:  # a session leader never outlives end_session
                self.proc.wait()
        if signalled:
            log.info("stopped %d process(es) of the LIGGGHTS run: %s", len(signalled), signalled)


def parent_watch() -> Callable[[], str | None]:
    """A check that says why to stop once this process's parent is gone (it was orphaned)."""
    parent = os.getppid()

    def gone() -> str | None:
        if os.getppid() != parent:
            return f"the workflow that started this run (pid {parent}) is gone"
        return None

    return gone


def cwd_of(pid: int) -> Path | None:
    """Working directory of ``pid`` (None if it is gone or not ours to see)."""
    try:
        return Path(os.readlink(f"/proc/{pid}/cwd"))
    except OSError:
        return None


class WorkFolderInUseError(RuntimeError):
    """Another driver holds the lock of the work folder (the message names it)."""


class WorkFolderLock:
    """An exclusive lock on a run's work folder: one driver per case at a time.

    The lock file names the holder's LIGGGHTS session; a holder that died
    without ending it (SIGKILL to the driver itself) left processes that
    may still write there, so the next holder ends them first.
    """

    def __init__(self, workdir: Path) -> None:
        self.workdir = Path(workdir)
        self._handle: IO[str] | None = None

    def acquire(self, timeout: float = 30.0) -> None:
        """Take the lock, then end what a dead holder left running here.

        Raises WorkFolderInUseError if another driver still holds it after ``timeout`` s.
        """
        self.workdir.mkdir(parents=True, exist_ok=True)
        handle = open(self.workdir / ".lock", "a+")  # noqa: SIM115 (held for the run)
        deadline = time.monotonic() + timeout
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    handle.close()
                    raise WorkFolderInUseError(
                        f"{self.workdir} is locked by another driver"
                    ) from None
                time.sleep(0.5)
        handle.seek(0)
        self._end_leftovers(handle.read())
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"driver": os.getpid()}) + "\n")
        handle.flush()
        self._handle = handle

    def _end_leftovers(self, holder: str) -> None:
        """End processes still running in the work folder from a driver that died."""
        try:
            sessions = json.loads(holder).get("sessions", []) if holder.strip() else []
        except json.JSONDecodeError:
            sessions = []
        here = self.workdir.resolve()
        for sid in sessions:
            ours = [p for p in session_members(sid) if cwd_of(p) == here]
            if ours:
                log.warning(
                    "processes %s of an earlier run still work in %s: ending them", ours, here
                )
                end_session(sid, keep=lambda p: cwd_of(p) == here)

    def note_session(self, sid: int) -> None:
        """Record the running LIGGGHTS session in the lock file (nothing if not held)."""
        handle = self._handle
        if handle is None:
            return
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"driver": os.getpid(), "sessions": [sid]}) + "\n")
        handle.flush()

    def release(self) -> None:
        """Unlock the work folder (nothing if not held)."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None
