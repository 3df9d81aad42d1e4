"""A copy of the workflow, run with this checkout's environment, reads its own files.

The environment's package is this checkout's (editable install); the copy's config,
case table and figure code must still be the copy's: Snakemake resolves config paths
against the working directory and the workflow's own files against its basedir.
"""

from __future__ import annotations

import pytest

from tests.integration.conftest import SMOKE, copy_workflow, snakemake

pytestmark = pytest.mark.integration


def test_copy_checks_its_own_case_table(tmp_path):
    copy = copy_workflow(tmp_path / "copy")
    table = copy / "config" / "cases.tsv"
    table.write_text(table.read_text() + "bad name\tpremix\tlow\t500\tonly in the copy\n")
    proc = snakemake(copy, "-n", "--cores", "1", *SMOKE, check=False)
    assert proc.returncode != 0
    assert f"{table} line" in proc.stderr and "case = 'bad name'" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


def _job_inputs(dry_run: str) -> dict[str, list[str]]:
    """``{rule: input files}`` of each job a dry run lists (the last job of a rule wins)."""
    jobs, rule = {}, None
    for line in dry_run.splitlines():
        if line.startswith("rule ") and line.endswith(":"):
            rule = line[5:-1]
        elif rule and line.strip().startswith("input:"):
            jobs[rule] = [f.strip() for f in line.split(":", 1)[1].split(",")]
    return jobs


def test_copy_draws_figures_with_its_own_code(tmp_path):
    copy = copy_workflow(tmp_path / "copy")
    jobs = _job_inputs(snakemake(copy, "-n", "--cores", "1", *SMOKE).stdout)
    figure_rules = [rule for rule in jobs if rule.startswith("fig")]
    assert len(figure_rules) >= 6, sorted(jobs)
    for rule in figure_rules:
        code = [f for f in jobs[rule] if f.endswith((".py", ".mplstyle"))]
        assert code and all(f.startswith(f"{copy}/") for f in code), (rule, code)
