"""The smoke study's figures: what they read and show, and what reruns them.

Editing plotting code or the style reruns the figures drawn with it and no other job;
the report builds. Runs on the smoke study (session fixture ``smoke_study`` in conftest.py).
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import pytest
from cathode_dem.figures import fig3_mixing, fig4_filling, microstructure, render3d, targets
from cathode_dem.figures.fig3_mixing import render_mixing_figure
from cathode_dem.figures.fig4_filling import render_filling_figure
from cathode_dem.figures.fig7_coordination import render_coordination_figure
from cathode_dem.figures.microstructure import render_microstructure_figure
from cathode_dem.startup import validate
from cathode_dem.vocabulary import FIGURE_NAMES
from PIL import Image

from tests import figure_checks as fc
from tests.conftest import load_config
from tests.integration.conftest import SMOKE, scheduled, snakemake

pytestmark = pytest.mark.integration

RESULTS = Path("results/smoke")
#: Per-case inputs of each figure rule that compares cases, in the order the rule lists them.
FIGURE_INPUTS = {
    "fig3_mixing": ("sim/{}/snapshots.h5", "structure/{}.json"),
    "fig4_filling": ("sim/{}/snapshots.h5", "structure/{}.json"),
    "fig5_cohesion": ("section/{}.h5", "properties/{}.json"),
    "fig6_speed": ("section/{}.h5", "properties/{}.json"),
    "fig7_coordination": ("properties/{}.json",),
}
#: Rules of the figures stage (plus the aggregating rule ``all``).
FIGURE_RULES = {
    *FIGURE_NAMES,
    "sweep_trend",
    "properties_summary",
    "run_summary",
    "movies",
    "all",
}


def edit(path: Path) -> None:
    """Change the file's content (snakemake ignores a new mtime if the checksum is unchanged).

    The mtime stays the real one: a future mtime makes snakemake reject outputs
    written before it as clock skew.
    """
    with open(path, "a") as fh:
        fh.write(f"\n# edited by test_figures_only at {time.time()}\n")


def configured_cases() -> dict[str, list[dict]]:
    """``{figure: [case entries]}`` of the smoke preset, as rules/figures.smk builds them."""
    config = load_config("smoke.yaml")
    by_name = {c["case"]: c for c in validate(config)}
    return targets.figure_case_lists(config["figures"], by_name)


def job_inputs(workdir: Path, *rules: str) -> dict[str, list[str]]:
    """``{rule: inputs}`` of the jobs ``snakemake -n --forcerun rules`` prints."""
    out = snakemake(workdir, "-n", "--forcerun", *rules, *SMOKE).stdout
    jobs = re.findall(r"^rule (\w+):\n\s+input: (.*)$", out, flags=re.MULTILINE)
    return {rule: inputs.split(", ") for rule, inputs in jobs if rule in rules}


def test_figure_jobs_read_the_configured_cases(smoke_study):
    cases = configured_cases()
    inputs = job_inputs(smoke_study, *FIGURE_INPUTS)
    assert set(inputs) == set(FIGURE_INPUTS)
    for rule, patterns in FIGURE_INPUTS.items():
        per_case = [f"{RESULTS}/{p.format(c['case'])}" for p in patterns for c in cases[rule]]
        read = [f for f in inputs[rule] if f.startswith(f"{RESULTS}/") and "geometry" not in f]
        assert read == per_case, rule


def test_smoke_figures_show_the_configured_cases(smoke_study, monkeypatch, tmp_path):
    """Each figure, rendered from the smoke study's own files, shows its cases' data."""
    monkeypatch.setattr(render3d, "SUPERSAMPLE", 1)
    for module in (fig3_mixing, fig4_filling, microstructure):
        monkeypatch.setattr(module, "RENDER_SIZE", (300, 300))
    fc.stamp_renders(monkeypatch)
    results = smoke_study / RESULTS
    geometry = results / "geometry" / "geometry.json"
    names = [c["case"] for c in validate(load_config("smoke.yaml"))]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    for figure, cases in configured_cases().items():
        files = [[results / p.format(c["case"]) for c in cases] for p in FIGURE_INPUTS[figure]]
        if figure == "fig3_mixing":
            fig = render_mixing_figure(cases, *files, geometry, pdf, png)
            fc.check_mixing(fig, cases, *files)
        elif figure == "fig4_filling":
            fig = render_filling_figure(cases, *files, geometry, pdf, png, all_names=names)
            fc.check_filling(fig, cases, *files)
        elif figure in ("fig5_cohesion", "fig6_speed"):
            fig = render_microstructure_figure(cases, *files, pdf, png, all_names=names)
            fc.check_microstructure(fig, cases, *files)
        else:
            fig = render_coordination_figure(cases, *files, pdf, png, names)
            fc.check_coordination(fig, cases, *files)
        fc.assert_saved(pdf, png)


def test_smoke_study_is_complete(smoke_study):
    assert scheduled(smoke_study) == {}
    for name in ("fig3_mixing", "fig4_filling", "fig5_cohesion", "fig6_speed", "fig7_coordination"):
        with Image.open(smoke_study / RESULTS / "figures" / f"{name}.png") as im:
            assert im.info["dpi"] == pytest.approx((300, 300), abs=0.5)
        assert (smoke_study / RESULTS / "figures" / f"{name}.pdf").stat().st_size > 1000


#: Figure rules of the smoke study that draw 3D renders, and all its figure rules.
RENDERED = {"fig3_mixing", "fig4_filling", "fig5_cohesion", "fig6_speed"}
FIGURES_DRAWN = {"fig2_geometry", *RENDERED, "fig7_coordination"}


@pytest.mark.parametrize(
    "edited, expected",
    [
        ("workflow/cathode_dem/figures/fig3_mixing.py", {"fig3_mixing"}),
        ("workflow/cathode_dem/figures/microstructure.py", {"fig5_cohesion", "fig6_speed"}),
        ("workflow/cathode_dem/figures/render3d.py", RENDERED),
        ("workflow/cathode_dem/figures/property_axes.py", {"fig5_cohesion", "fig6_speed"}),
        ("workflow/cathode_dem/figures/panels.py", FIGURES_DRAWN),
        ("workflow/cathode_dem/figures/style.py", FIGURES_DRAWN),
        ("resources/plot_style.mplstyle", FIGURES_DRAWN),
        ("workflow/cathode_dem/figures/tables.py", {"properties_summary", "run_summary"}),
    ],
)
def test_editing_plotting_code_schedules_its_figure_jobs_only(smoke_study, edited, expected):
    """An edit reruns the figures drawn with the edited file, and no other job.

    The file is restored afterwards (content and mtime), so each case starts up to date.
    """
    path = smoke_study / edited
    content, stat = path.read_bytes(), path.stat()
    edit(path)
    try:
        jobs = scheduled(smoke_study)
    finally:
        path.write_bytes(content)
        os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert set(jobs) <= FIGURE_RULES, f"non-figure jobs scheduled after editing {edited}: {jobs}"
    assert set(jobs) - {"all"} == expected, jobs


def test_figures_rerender_then_report(smoke_study):
    edit(smoke_study / "workflow/cathode_dem/figures/panels.py")
    snakemake(smoke_study, "--cores", "2", *SMOKE)
    assert scheduled(smoke_study) == {}
    report = smoke_study / "report.html"
    snakemake(smoke_study, "--report", str(report), *SMOKE)
    text = report.read_text(errors="replace")
    assert report.stat().st_size > 100_000
    assert "fig3_mixing.png" in text and "Fig. 5" in text


def test_movies_and_tables_of_one_case(smoke_study):
    targets = [
        str(RESULTS / "movies" / "C_filling.gif"),
        str(RESULTS / "movies" / "C_trajectory.gif"),
        str(RESULTS / "tables" / "properties.md"),
        str(RESULTS / "tables" / "runs.md"),
    ]
    jobs = scheduled(smoke_study, *targets)
    assert set(jobs) <= FIGURE_RULES, jobs
    snakemake(smoke_study, "--cores", "2", *targets, *SMOKE)
    for target in targets[:2]:
        with Image.open(smoke_study / target) as im:
            assert im.n_frames >= 2
    assert "| C |" in (smoke_study / targets[2]).read_text()
