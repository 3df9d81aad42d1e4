"""Summary tables and supporting movies from synthetic study outputs."""

from __future__ import annotations

from pathlib import Path

import pytest
from cathode_dem.plotting import common, movies, tables
from cathode_dem.plotting.synthetic import SYNTHETIC_CASES, write_synthetic_study
from cathode_dem.snapshots import read_snapshot, snapshot_count
from PIL import Image


@pytest.fixture(autouse=True)
def small_frames(monkeypatch):
    """Small frames without supersampling keep these tests fast."""
    monkeypatch.setattr(common, "SUPERSAMPLE", 1)
    monkeypatch.setattr(movies, "FRAME_SIZE", (200, 300))


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    cases = SYNTHETIC_CASES[2:4]
    return write_synthetic_study(
        tmp_path_factory.mktemp("study"), cases=cases, n_particles=300, n_snapshots=3
    )


def test_properties_tables(study, tmp_path):
    cases = [dict(c) for c in SYNTHETIC_CASES[2:4]]
    md, tex, html = tmp_path / "p.md", tmp_path / "p.tex", tmp_path / "p.html"
    tables.write_properties_tables(study / "properties.tsv", cases, md, tex, html)
    lines = md.read_text().splitlines()
    assert len(lines) == 2 + len(cases)
    assert lines[0].startswith("| Case | Description | Porosity (–) |")
    assert "σ (S/m)" in lines[0]
    assert "| C | side by side (reference) |" in lines[2]
    latex = tex.read_text()
    assert r"\begin{tabular}" in latex and r"\bottomrule" in latex
    assert latex.count(r" \\") == 1 + len(cases)
    assert "<table>" in html.read_text()


def test_latex_escapes_case_names():
    assert tables._latex_escape("C_rpm100 & 5%") == r"C\_rpm100 \& 5\%"


def test_fmt():
    assert tables.fmt(None) == tables.fmt("") == "–"
    assert tables.fmt("0.123456") == "0.123"
    assert tables.fmt(3.0) == "3"
    assert tables.fmt(2.5e-7) == "2.5e-07"
    assert tables.fmt("steady_state") == "steady_state"


def test_run_summary(study, tmp_path):
    cases = SYNTHETIC_CASES[2:4]
    runs = [study / "sim" / c["case"] / "run.json" for c in cases]
    tsv, md, html = tmp_path / "r.tsv", tmp_path / "r.md", tmp_path / "r.html"
    tables.write_run_summary(runs, cases, {"name": "s", "preset": "smoke"}, tsv, md, html)
    rows = tsv.read_text().splitlines()
    assert len(rows) == 1 + len(cases)
    assert "Stop reason" in rows[0] and "max_revolutions" in rows[1]
    page = html.read_text()
    assert "stiffness_divisor" in page and "dimensionless_groups / cohesion_number" in page


def test_flatten():
    assert tables.flatten({"a": {"b": 1, "c": [1, 2]}, "d": "x"}) == {"a / b": 1, "d": "x"}


def test_movies(study, tmp_path):
    case = SYNTHETIC_CASES[2]
    h5 = study / "sim" / "C" / "snapshots.h5"
    geometry = study / "geometry" / "geometry.json"
    movies.render_filling_movie(h5, geometry, case, tmp_path / "fill.gif")
    tracked = movies.render_trajectory_movie(h5, geometry, case, tmp_path / "traj.gif")
    for name in ("fill.gif", "traj.gif"):
        with Image.open(tmp_path / name) as im:
            assert im.format == "GIF"
            assert im.n_frames == snapshot_count(h5)
    final_types = {}
    for index in range(snapshot_count(h5)):
        snap = read_snapshot(h5, index)
        final_types.update(zip(snap["id"].tolist(), snap["type"].tolist(), strict=True))
    assert final_types[tracked["AM"]] == 1 and final_types[tracked["BC"]] == 2
