"""The default preset's second study command, on the smoke preset: with
``study.speed_cases: [E]`` rule all leaves case E and Figs. 6-7 to the target ``speed``,
which then runs only them, into the same results folder, reusing what rule all made."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.integration.conftest import copy_workflow, scheduled, snakemake

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]

SPEED_FIGURES = ("fig6_speed", "fig7_coordination")
#: E's jobs (smoke draws no movies): its deck and run, its section and measurements, the
#: figures comparing it with C, and the target itself.
SPEED_JOBS = {
    "deck": 1,
    "simulate": 1,
    "section": 1,
    "structure": 1,
    "properties": 1,
    "fig6_speed": 1,
    "fig7_coordination": 1,
    "speed": 1,
}


def test_speed_runs_case_e_and_its_figures_after_rule_all(tmp_path: Path) -> None:
    work = copy_workflow(tmp_path)
    (work / "speed_cases.yaml").write_text("study: {speed_cases: [E]}\n")
    config = ("--configfile", "config/smoke.yaml", "speed_cases.yaml")
    res = work / "results/smoke"

    snakemake(work, "--cores", "2", *config)
    assert (res / "sim/C/run.json").exists() and (res / "figures/fig5_cohesion.png").exists()
    assert not (res / "sim/E").exists()
    assert not any((res / "figures").glob("fig[67]_*"))
    assert "E" not in (res / "properties.tsv").read_text().split()

    assert scheduled(work, "speed", config=config) == SPEED_JOBS
    snakemake(work, "--cores", "2", "speed", *config)
    for name in ("sim/E/run.json", "properties/E.json", "structure/E.json"):
        assert (res / name).stat().st_size > 0, name
    for fig in SPEED_FIGURES:
        for ext in ("pdf", "png"):
            assert (res / f"figures/{fig}.{ext}").stat().st_size > 1000, fig
    assert scheduled(work, "all", "speed", config=config) == {}
