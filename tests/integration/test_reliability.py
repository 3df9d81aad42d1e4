"""Interrupted runs resume, failures are loud, writes are atomic, runs are deterministic."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from cathode_dem.io import read_json
from cathode_dem.simulate import deck, snapshots
from cathode_dem.simulate.runcontrol import CaseRun

from tests.integration.conftest import (
    SMOKE,
    TARGET,
    copy_workflow,
    finished_segments,
    liggghts_pids,
    running_snakemake,
    snakemake,
)

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def _wait_for_segments(repo: Path, proc: subprocess.Popen, n: int) -> list[dict]:
    progress = repo / "results/smoke/sim/C/work/progress.json"
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        done = finished_segments(progress)
        if len(done) >= n:
            return done
        time.sleep(0.2)
    raise AssertionError(f"no {n} segments: {proc.communicate()[0][-3000:]}")


def _resumed_and_complete(repo: Path, before: list[dict]) -> None:
    after = finished_segments(repo / "results/smoke/sim/C/work/progress.json")
    assert after[: len(before)] == before  # completed segments were not recomputed
    run = read_json(repo / TARGET)
    assert run["segments"] == len(after)
    log = (repo / "results/smoke/logs/simulate/C.log").read_text()
    assert "resuming after segment" in log


def test_sigterm_to_snakemake_then_rerun_incomplete(tmp_path):
    """SIGTERM to snakemake and its jobs, as a scheduler or Ctrl-C delivers it."""
    repo = copy_workflow(tmp_path)
    work = repo / "results/smoke/sim/C/work"
    with running_snakemake(repo) as proc:
        _wait_for_segments(repo, proc, 2)
        os.killpg(proc.pid, signal.SIGTERM)
        proc.communicate(timeout=120)
        deadline = time.monotonic() + 30
        while liggghts_pids(work) and time.monotonic() < deadline:
            time.sleep(0.5)
        assert not liggghts_pids(work), "LIGGGHTS kept running after snakemake stopped"
    before = finished_segments(work / "progress.json")
    assert not (repo / TARGET).exists()
    snakemake(repo, "--cores", "1", *SMOKE, "--rerun-incomplete", "--", TARGET)
    _resumed_and_complete(repo, before)


def test_sigkill_to_snakemake_then_unlock_and_rerun(tmp_path):
    repo = copy_workflow(tmp_path)
    work = repo / "results/smoke/sim/C/work"
    with running_snakemake(repo) as proc:
        _wait_for_segments(repo, proc, 2)
        os.kill(proc.pid, signal.SIGKILL)  # snakemake only: its job becomes an orphan
        proc.communicate(timeout=60)
        deadline = time.monotonic() + 30
        while liggghts_pids(work) and time.monotonic() < deadline:
            time.sleep(0.5)
        assert not liggghts_pids(work), "the orphaned run did not stop its LIGGGHTS"
    before = finished_segments(work / "progress.json")
    snakemake(repo, "--unlock", *SMOKE)
    snakemake(repo, "--cores", "1", *SMOKE, "--rerun-incomplete", "--", TARGET)
    _resumed_and_complete(repo, before)


WRITER = """
import sys, numpy as np
from cathode_dem.simulate import snapshots
n = 2_000_000
snap = dict(id=np.arange(n), type=np.ones(n, dtype=np.int8), x=np.random.rand(n, 3),
            v=np.random.rand(n, 3).astype(np.float32), radius=np.ones(n), step=1, time=0.0,
            screw_angles="{}", segment=0)
snapshots.write_snapshots(sys.argv[1], [snap] * 40, {"units": "SI"})
"""


def test_crash_while_writing_snapshots_leaves_no_file_that_looks_complete(tmp_path):
    target = tmp_path / "snapshots.h5"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(target)])
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".snapshots.h5.*.part")) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.kill()
    proc.wait()
    assert list(tmp_path.glob(".snapshots.h5.*.part")), "the writer never started"
    assert not target.exists()


def test_liggghts_error_reaches_the_user(tmp_path):
    repo = copy_workflow(tmp_path)
    snakemake(repo, "--cores", "1", *SMOKE, "--", "results/smoke/sim/C/plan.json")
    stl = repo / "results/smoke/geometry/barrel.stl"
    stl.write_text(stl.read_text().replace("vertex", "vertx", 3))
    proc = snakemake(repo, "--cores", "1", *SMOKE, "--", TARGET, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "LIGGGHTS failed in segment 0 of case C" in out
    assert "ERROR" in out and "work/logs/segment_00000.log" in out
    assert "Traceback" not in (repo / "results/smoke/logs/simulate/C.log").read_text()


def _short_run(repo: Path, workdir: Path) -> dict:
    plan = read_json(repo / "results/smoke/sim/C/plan.json")
    plan["max_segments"] = 2
    run = CaseRun(
        plan,
        deck.render_deck(plan),
        repo / "results/smoke/geometry",
        workdir,
        ["mpirun", "-n", "1"],
    )
    progress = run.run()
    return snapshots.read_dump(workdir / progress["segments"][-1]["dump"])


def test_same_config_and_seed_give_the_same_state(tmp_path):
    repo = copy_workflow(tmp_path / "repo")
    snakemake(repo, "--cores", "1", *SMOKE, "--", "results/smoke/sim/C/plan.json")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    first = _short_run(repo, tmp_path / "run1")
    second = _short_run(repo, tmp_path / "run2")
    assert len(first["id"]) > 1000
    for key in ("id", "type", "x", "v", "radius"):
        np.testing.assert_array_equal(first[key], second[key])
    assert json.dumps(first["step"]) == json.dumps(second["step"])
