"""The smoke study, run once per test session through snakemake in a copy of the repository."""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import signal
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.conftest import ROOT

SNAKEMAKE = ROOT / ".venv" / "bin" / "snakemake"
SMOKE = ("--configfile", "config/smoke.yaml")
#: The one case the interruption tests run (its simulation, nothing downstream).
TARGET = "results/smoke/sim/C/run.json"


def copy_workflow(dest: Path) -> Path:
    """Copy the tracked and untracked-but-not-ignored files of the repository to ``dest``."""
    files = (
        subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        )
        .stdout.decode()
        .split("\0")
    )
    for name in filter(None, files):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    return dest


def snakemake(
    workdir: Path, *args: str, timeout: float = 900, check: bool = True, **kwargs
) -> subprocess.CompletedProcess:
    """Run snakemake in ``workdir``; on failure show its output."""
    proc = subprocess.run(
        [str(SNAKEMAKE), *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        **kwargs,
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed ({proc.returncode}):\n"
            f"{proc.stdout[-5000:]}\n{proc.stderr[-8000:]}"
        )
    return proc


def scheduled(workdir: Path, *targets: str, config: tuple[str, ...] = SMOKE) -> dict[str, int]:
    """Jobs ``snakemake -n`` would run: {rule: count} from its job stats."""
    out = snakemake(workdir, "-n", *targets, *config).stdout
    if "Job stats:" not in out:
        assert "Nothing to be done" in out, out[-3000:]
        return {}
    table = out.split("Job stats:", 1)[1].split("\n\n", 1)[0]
    jobs = dict(re.findall(r"^(\w+)\s+(\d+)\s*$", table, flags=re.MULTILINE))
    jobs.pop("total", None)
    return {rule: int(n) for rule, n in jobs.items()}


@pytest.fixture(scope="session")
def smoke_study(tmp_path_factory) -> Path:
    """A temporary copy of the repository in which the whole smoke DAG has run."""
    workdir = copy_workflow(tmp_path_factory.mktemp("smoke"))
    snakemake(workdir, "--cores", "2", "--configfile", "config/smoke.yaml")
    return workdir


@contextlib.contextmanager
def running_snakemake(repo: Path, cores: str = "1") -> Iterator[subprocess.Popen]:
    """Snakemake making ``TARGET`` of the smoke study in ``repo``, in a session of its own;
    it is killed with all its jobs when the block is left, so that a failed or timed-out
    test does not leave a simulation loading the tests after it."""
    proc = subprocess.Popen(
        [str(SNAKEMAKE), "--cores", cores, *SMOKE, "--", TARGET],
        cwd=repo,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        yield proc
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)


def liggghts_pids(workdir: Path) -> list[int]:
    """LIGGGHTS processes whose working directory is ``workdir``."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if (entry / "comm").read_text().strip() == "liggghts" and Path(
                os.readlink(entry / "cwd")
            ) == workdir.resolve():
                pids.append(int(entry.name))
        except OSError:
            continue
    return pids


def finished_segments(progress: Path) -> list[dict]:
    """The finished segments a run's ``progress.json`` lists (none if not there yet)."""
    try:
        return json.loads(progress.read_text())["segments"]
    except (FileNotFoundError, json.JSONDecodeError):
        return []


def run_small_deck(folder: Path, plan: dict, domain: list[float], lines: list[str]) -> str:
    """Run a small LIGGGHTS deck in ``folder``: the granular header, a box over ``domain``
    (xlo xhi ylo yhi zlo zhi) with the plan's physics, then ``lines``. Skips the test when
    LIGGGHTS is not installed; returns LIGGGHTS's output, asserting that it succeeded."""
    from cathode_dem.simulate import deck

    if shutil.which("liggghts") is None:
        pytest.skip("LIGGGHTS not installed")
    text = "\n".join(
        [
            "atom_style granular",
            "atom_modify map array",
            "boundary f f f",
            "newton off",
            "units si",
            "communicate single vel yes",
            f"region domain block {' '.join(str(v) for v in domain)} units box",
            "create_box 3 domain",
            *deck.physics_lines(plan),
            *lines,
        ]
    )
    (folder / "in.small").write_text(text + "\n")
    proc = subprocess.run(
        ["liggghts", "-in", "in.small", "-echo", "none", "-log", "none"],
        cwd=folder,
        capture_output=True,
        text=True,
        errors="replace",
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-2000:]
    return proc.stdout


def two_free_particles(
    folder: Path,
    plan: dict,
    domain: list[float],
    centres: list[tuple[float, float, float]],
    force_lines: list[str],
    steps: int,
    quantity: str,
) -> tuple[float, float]:
    """Run an AM particle at ``centres[0]`` and a BC particle at ``centres[1]`` (the plan's
    sizes and densities) for ``steps`` under the plan's physics and ``force_lines``;
    return each one's per-atom ``quantity`` (a LIGGGHTS keyword such as z or vz)."""
    mat = plan["materials"]
    output = run_small_deck(
        folder,
        plan,
        domain,
        [
            *(
                f"create_atoms {k} single {x!r} {y!r} {z!r} units box"
                for k, (x, y, z) in enumerate(centres, start=1)
            ),
            *(
                f"set atom {k} diameter {mat['diameter'][t]!r} density {mat['density'][t]!r}"
                for k, t in ((1, "AM"), (2, "BC"))
            ),
            *force_lines,
            "fix integrate all nve/sphere",
            f"variable q1 equal {quantity}[1]",
            f"variable q2 equal {quantity}[2]",
            f"run {steps}",
            'print "tracked ${q1} ${q2}"',
        ],
    )
    line = next(ln for ln in output.splitlines() if ln.startswith("tracked "))
    first, second = (float(v) for v in line.split()[1:])
    return first, second
