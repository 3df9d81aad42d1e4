"""A simulation killed mid-run resumes from its last complete segment (real LIGGGHTS)."""

import json
import os
import signal
import time

import pytest

from tests.integration.conftest import (
    TARGET,
    copy_workflow,
    finished_segments,
    liggghts_pids,
    running_snakemake,
    snakemake,
)

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def test_sigkill_to_liggghts_resumes_from_last_segment(tmp_path):
    repo = copy_workflow(tmp_path)
    work = repo / "results/smoke/sim/C/work"
    progress = work / "progress.json"
    with running_snakemake(repo) as proc:
        deadline = time.monotonic() + 600
        killed = None
        while time.monotonic() < deadline and proc.poll() is None:
            done = finished_segments(progress)
            pids = liggghts_pids(work)
            if len(done) >= 2 and pids:
                killed = len(done)
                for pid in pids:
                    os.kill(pid, signal.SIGKILL)
                break
            time.sleep(0.2)
        output = proc.communicate(timeout=300)[0]
    assert killed is not None, f"never saw two segments and a running LIGGGHTS:\n{output[-3000:]}"
    assert proc.returncode != 0, "snakemake should report the killed simulation"
    assert "LIGGGHTS failed in segment" in output
    assert not (repo / TARGET).exists()
    before = finished_segments(progress)
    assert len(before) >= killed

    rerun = snakemake(repo, "--cores", "1", "--configfile", "config/smoke.yaml", "--", TARGET)
    after = finished_segments(progress)
    log = (repo / "results/smoke/logs/simulate/C.log").read_text()
    assert f"resuming after segment {len(before) - 1}" in log, rerun.stdout[-2000:]
    # completed segments were kept, not recomputed (their records are unchanged)
    assert after[: len(before)] == before
    run = json.loads((repo / TARGET).read_text())
    assert run["segments"] == len(after) > len(before)
    assert run["particles"]["lost"] >= 0
