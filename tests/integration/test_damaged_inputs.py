"""A damaged intermediate file stops its reader with one line naming it and its rule (item 3).

Real files of a finished smoke study (a copy of the session's ``smoke_study``)
are truncated or corrupted, then the job reading them runs through snakemake:
it must fail with exactly one line in its log, also on the terminal, naming the
file, what is wrong and the rule that makes it with the command that rebuilds
it, and no traceback. The command given for a truncated ``snapshots.h5`` is run
and rebuilds the study.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
from pathlib import Path

import pytest

from tests.conftest import corrupt_hdf5_chunk
from tests.integration.conftest import snakemake

pytestmark = pytest.mark.integration

SMOKE = ("--configfile", "config/smoke.yaml")
RESULTS = Path("results/smoke")


@pytest.fixture
def study(smoke_study, tmp_path) -> Path:
    """A private copy of the finished smoke study (its snakemake metadata included)."""
    repo = tmp_path / "repo"
    shutil.copytree(smoke_study, repo, symlinks=True)
    return repo


def truncate(path: Path) -> None:
    with open(path, "r+b") as fh:
        fh.truncate(path.stat().st_size // 3)


def corrupt_chunk(path: Path) -> None:
    """Overwrite the middle of the compressed positions of the last snapshot."""
    import h5py

    with h5py.File(path) as f:
        last = sorted(f["snapshots"])[-1]
    corrupt_hdf5_chunk(path, f"snapshots/{last}/x")


def last_dump(repo: Path) -> str:
    dumps = sorted((repo / RESULTS / "sim/C/work/dumps").glob("*.dump"))
    return str(dumps[-1].relative_to(repo / RESULTS))


CASES = {
    # damaged file, damage, target built, log of its job, rule that makes the file
    "snapshots": ("sim/C/snapshots.h5", truncate, "section/C.h5", "section/C.log", "simulate"),
    "properties": (
        "properties/C.json",
        truncate,
        "properties.tsv",
        "properties_table.log",
        "properties",
    ),
    "mesh": (
        "geometry/die.stl",
        truncate,
        "figures/fig2_geometry.pdf",
        "figures/fig2_geometry.log",
        "geometry",
    ),
    "dump": (None, truncate, "sim/C/run.json", "simulate/C.log", "simulate"),
    "table": (
        "properties.tsv",
        truncate,
        "tables/properties.md",
        "figures/properties_summary.log",
        "properties_table",
    ),
    "hdf5 chunk": (
        "sim/A/snapshots.h5",
        corrupt_chunk,
        "figures/fig3_mixing.pdf",
        "figures/fig3_mixing.log",
        "simulate",
    ),
}


def damage_and_build(repo: Path, case: str) -> tuple[str, str, str]:
    """Damage the case's file, build its target; (damaged file, the job's log, all output)."""
    damaged, damage, target, log, _ = CASES[case]
    damaged = damaged or last_dump(repo)
    path = repo / RESULTS / damaged
    times = path.stat()
    damage(path)
    # the file keeps its time, as bit rot does: only the target's own job runs
    os.utime(path, ns=(times.st_atime_ns, times.st_mtime_ns))
    target = str(RESULTS / target)
    proc = snakemake(repo, "--cores", "2", *SMOKE, "--forcerun", target, "--", target, check=False)
    assert proc.returncode != 0, proc.stdout[-3000:]
    return damaged, (repo / RESULTS / "logs" / log).read_text(), proc.stdout + proc.stderr


@pytest.mark.parametrize("case", sorted(CASES))
def test_damaged_input_is_one_line_naming_file_and_rule(study, case):
    damaged, log, output = damage_and_build(study, case)
    lines = [line for line in log.splitlines() if "damaged input" in line]
    assert len(lines) == 1 and log.splitlines()[-1] == lines[0], log
    line = lines[0]
    assert f"damaged input {RESULTS / damaged}: " in line
    assert f"rule {CASES[case][4]} makes it: rebuild it with `" in line
    assert "--forcerun results/smoke/" in line and "--configfile config/smoke.yaml" in line
    assert line in output  # on the terminal too
    assert "Traceback" not in output, output[-5000:]


def test_the_rebuild_command_rebuilds_a_truncated_snapshot_store(study):
    _, log, _ = damage_and_build(study, "snapshots")
    command = shlex.split(re.search(r"`([^`]+)`$", log.strip())[1])
    assert command[0] == "snakemake"
    snakemake(study, *command[1:], timeout=1800)
    from cathode_dem.section.filament import read_section_h5

    assert len(read_section_h5(study / RESULTS / "section/C.h5")["ids"]) > 0
    out = snakemake(study, "-n", *SMOKE).stdout
    assert "Nothing to be done" in out, out[-3000:]


def test_damaged_plan_is_named_by_snakemake_before_the_job(study):
    """plan.json is read by snakemake itself (the simulate job's cluster request)."""
    path = study / RESULTS / "sim/C/plan.json"
    truncate(path)
    target = str(RESULTS / "sim/C/run.json")
    proc = snakemake(study, "--cores", "2", *SMOKE, "--forcerun", target, "--", target, check=False)
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert f"damaged input {RESULTS / 'sim/C/plan.json'}: not valid JSON" in output, output[-3000:]
    assert "rule deck makes it: rebuild it with `" in output
    assert "JSONDecodeError" not in output
