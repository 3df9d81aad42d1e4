"""The smoke study submitted to a real (single-node) SLURM with `profiles/slurm`.

Runs the same study twice in fresh copies of the workflow: locally with
`profiles/default`, then through snakemake-executor-plugin-slurm with
`profiles/slurm` plus the flags a cluster without accounting needs. Checks
that every simulation ran as a SLURM job with 2 MPI ranks launched by `srun`,
and that the SLURM run wrote the same set of files as the local one.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

pytestmark = pytest.mark.cluster

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
RANKS = 2

# What only this test cluster needs, on top of profiles/slurm: it has no
# slurmdbd, so no accounts and no sacct; and short status intervals keep it quick.
TEST_CLUSTER_FLAGS = [
    "--slurm-no-account",
    "--slurm-status-command", "squeue",
    "--slurm-init-seconds-before-status-checks", "2",
    "--seconds-between-status-checks", "5",
    "--slurm-keep-successful-logs",
    "--latency-wait", "5",
]  # fmt: skip


def _repo_files() -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=ROOT, capture_output=True, check=True,
    ).stdout.decode()  # fmt: skip
    return [f for f in out.split("\0") if f and (ROOT / f).is_file()]


def copy_repo(dest: Path) -> None:
    """The repository's workflow as committed or about to be (no results, no venv)."""
    for name in _repo_files():
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, dest / name)


def copy_mock(dest: Path) -> None:
    """The stand-in workflow of tests/cluster/mockflow with the repository's profiles."""
    shutil.copytree(HERE / "mockflow", dest, dirs_exist_ok=True)
    shutil.copytree(ROOT / "profiles", dest / "profiles", dirs_exist_ok=True)


@dataclass(frozen=True)
class Study:
    """A workflow and preset to submit, and where its MPI evidence is."""

    copy: object  # callable(dest: Path) -> None
    args: list[str]
    results: str  # results/{study}
    cases: list[str]
    # per case, globs relative to the work folder: files with LIGGGHTS
    # "Loop time of ... on N procs" lines, and the log recording the MPI launch line
    liggghts_logs: str
    rule_log: str
    overlay: dict[str, str] = field(default_factory=dict)  # extra config files


MOCK = Study(
    copy=copy_mock,
    args=["--configfile", "config/smoke.yaml"],
    results="results/mock-smoke",
    cases=["A", "B", "C"],
    liggghts_logs="results/mock-smoke/logs/simulate/{case}.log",
    rule_log=".snakemake/slurm_logs/rule_simulate/{case}/*.log",
)

SMOKE = Study(
    copy=copy_repo,
    # the smoke preset runs 1 rank; the cluster test runs it with 2
    args=["--configfile", "config/smoke.yaml", "two_ranks.yaml"],
    overlay={"two_ranks.yaml": f"simulation:\n  mpi_ranks: {RANKS}\n"},
    results="results/smoke",
    cases=["A", "B", "C", "D", "E"],
    liggghts_logs="results/smoke/sim/{case}/work/logs/segment_*.log",
    rule_log="results/smoke/logs/simulate/{case}.log",
)

STUDY = SMOKE  # the study this test submits (MOCK: the stand-in of tests/cluster/mockflow)


def prepare(tmp_path: Path, *names: str) -> list[Path]:
    """Identical copies of one snapshot of the workflow, one per run."""
    snapshot = tmp_path / "snapshot"
    snapshot.mkdir(parents=True)
    STUDY.copy(snapshot)
    for name, text in STUDY.overlay.items():
        (snapshot / name).write_text(text)
    dests = [tmp_path / name for name in names]
    for dest in dests:
        shutil.copytree(snapshot, dest, symlinks=True)
    return dests


def snakemake(workdir: Path, *args: str, env: dict | None = None, timeout: float = 2400):
    """Run snakemake in `workdir`, returning (process, seconds); fail with its output.

    The copy's own package (workflow/) goes first on PYTHONPATH, for the jobs
    too (sbatch exports the environment): the run uses the code it was copied
    with, not the editable install of the checkout."""
    cmd = [sys.executable, "-m", "snakemake", *args]
    env = dict(env or os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        filter(None, [str(workdir / "workflow"), env.get("PYTHONPATH", "")])
    )
    env["PYTHONUNBUFFERED"] = "1"
    start = time.monotonic()
    proc = subprocess.run(
        cmd, cwd=workdir, capture_output=True, text=True, timeout=timeout, env=env
    )  # fmt: skip
    took = time.monotonic() - start
    (workdir / "snakemake.out").write_text(proc.stdout + proc.stderr)
    if proc.returncode != 0:
        raise AssertionError(
            f"`{' '.join(cmd)}` in {workdir} failed ({proc.returncode}):\n"
            f"{proc.stdout[-4000:]}\n{proc.stderr[-12000:]}"
        )
    return proc, took


def file_set(workdir: Path) -> set[str]:
    res = workdir / STUDY.results
    return {str(p.relative_to(res)) for p in res.rglob("*") if p.is_file()}


def scontrol_job(job_id: str) -> dict[str, str]:
    out = subprocess.run(
        ["scontrol", "-o", "show", "job", job_id], capture_output=True, text=True, check=True
    ).stdout
    return dict(kv.split("=", 1) for kv in out.split() if "=" in kv)


def slurm_jobs_of(workdir: Path, rule: str, case: str) -> list[str]:
    """SLURM job ids of one rule and case, from the plugin's log files."""
    logs = (workdir / ".snakemake" / "slurm_logs" / f"rule_{rule}" / case).glob("*.log")
    return sorted(p.stem for p in logs)


def test_smoke_study_on_slurm_matches_local_run(slurm_cluster, tmp_path):
    local, remote = prepare(tmp_path, "local", "slurm")

    # 1. local reference run
    _, t_local = snakemake(local, "--workflow-profile", "profiles/default", *STUDY.args)

    # 2. the same study through SLURM; partition from the environment, as a user sets it
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SBATCH_", "SLURM_"))}
    env["SBATCH_PARTITION"] = slurm_cluster.partition
    proc, t_slurm = snakemake(
        remote, "--workflow-profile", "profiles/slurm", *STUDY.args, *TEST_CLUSTER_FLAGS, env=env
    )
    out = proc.stdout + proc.stderr
    print(f"\nlocal run {t_local:.0f} s, SLURM run {t_slurm:.0f} s")

    # every job went through sbatch
    assert "has been submitted with SLURM jobid" in out, out[-4000:]

    # 3. each simulation: one completed SLURM job, 2 tasks of 1 CPU, on our partition,
    #    its ranks launched by `srun --mpi=pmix -n 2` and LIGGGHTS reporting 2 procs
    for case in STUDY.cases:
        ids = slurm_jobs_of(remote, "simulate", case)
        assert ids, f"no SLURM job log for simulate {case}"
        job = scontrol_job(ids[-1])
        assert job["JobState"] == "COMPLETED", (case, job)
        assert job["NumTasks"] == str(RANKS), (case, job)
        assert job["CPUs/Task"] == "1", (case, job)
        assert job["Partition"] == slurm_cluster.partition, (case, job)
        assert f"rule_simulate_wildcards_{case}" in job.get("Comment", ""), (case, job)

        launch = "".join(
            p.read_text(errors="replace")
            for p in sorted(remote.glob(STUDY.rule_log.format(case=case)))
        )
        assert f"srun --mpi=pmix -n {RANKS}" in launch, f"{case}: no srun launch line"

        logs = sorted(remote.glob(STUDY.liggghts_logs.format(case=case)))
        assert logs, f"{case}: no LIGGGHTS log"
        procs = {
            int(n)
            for p in logs
            for n in re.findall(r"Loop time of \S+ on (\d+) procs", p.read_text(errors="replace"))
        }
        assert procs == {RANKS}, f"{case}: LIGGGHTS ran on {procs} procs"

    # 4. same outputs as the local run
    local_files, remote_files = file_set(local), file_set(remote)
    assert local_files, "the local run wrote nothing"
    assert remote_files == local_files, (
        f"only local: {sorted(local_files - remote_files)}; "
        f"only on SLURM: {sorted(remote_files - local_files)}"
    )

    # 5. nothing left in the queue
    left = subprocess.run(
        ["squeue", "-h", "-t", "PD,R,CG", "-o", "%i %j %T"], capture_output=True, text=True
    ).stdout.strip()
    assert not left, f"jobs still queued: {left}"


def test_walltime_kill_is_retried_and_resumes(slurm_cluster, tmp_path):
    """A job killed at its walltime (TIMEOUT) is resubmitted by the profile's
    `retries` with `runtime` scaled by attempt, and resumes from the files it
    keeps outside its outputs (as `simulate` does with its restart files)."""
    work = tmp_path / "walltime"
    copy_mock(work)
    target = "results/mock-smoke/walltime_demo/segments.txt"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SBATCH_", "SLURM_"))}
    _, took = snakemake(
        work, "--workflow-profile", "profiles/slurm", *TEST_CLUSTER_FLAGS, target, env=env
    )
    print(f"\nwalltime demo {took:.0f} s")
    logs = sorted((work / ".snakemake/slurm_logs/rule_walltime_demo").glob("*.log"))
    jobs = [scontrol_job(p.stem) for p in sorted(logs, key=lambda p: int(p.stem))]
    assert [j["JobState"] for j in jobs] == ["TIMEOUT", "COMPLETED"], jobs
    assert [j["TimeLimit"] for j in jobs] == ["00:01:00", "00:02:00"], jobs
    segments = (work / target).read_text().splitlines()
    assert [s.split()[1] for s in segments] == ["1", "2", "3", "4", "5"], segments
    attempts = [s.split()[-1] for s in segments]
    assert attempts == sorted(attempts) and set(attempts) == {"1", "2"}, segments
