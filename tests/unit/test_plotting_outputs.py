"""Summary tables and supporting movies from the synthetic study (tests/synthetic_study.py)."""

from __future__ import annotations

import pytest
from cathode_dem.figures import movies, render3d, tables
from cathode_dem.io import read_json
from cathode_dem.simulate.snapshots import read_snapshot, snapshot_count
from PIL import Image

#: Cases of the tables (two are enough; their values differ).
NAMES = ["C", "D"]


@pytest.fixture(autouse=True)
def small_frames(monkeypatch):
    """Small frames without supersampling keep these tests fast."""
    monkeypatch.setattr(render3d, "SUPERSAMPLE", 1)
    monkeypatch.setattr(movies, "FRAME_SIZE", (200, 300))


def test_properties_tables_show_each_case_with_its_values(synthetic_study, tmp_path):
    study = synthetic_study
    cases = list(study.cases.values())
    md, tex, html = tmp_path / "p.md", tmp_path / "p.tex", tmp_path / "p.html"
    tables.write_properties_tables(study.root / "properties.tsv", cases, md, tex, html)
    lines = md.read_text().splitlines()
    assert len(lines) == 2 + len(cases)
    header = [h.strip() for h in lines[0].strip("|").split("|")]
    assert header[:3] == ["Case", "Description", "Porosity (–)"] and "σ (S/m)" in header
    keys = {v: k for k, v in tables.PROPERTY_HEADERS.items()}
    for line, case in zip(lines[2:], cases, strict=True):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert cells[:2] == [case["case"], case["description"]]
        props = read_json(study.root / "properties" / f"{case['case']}.json")
        for head, cell in zip(header[2:], cells[2:], strict=True):
            assert cell == tables.fmt(props[keys.get(head, head)]), (case["case"], head)
    assert len({line.split("|")[3] for line in lines[2:]}) == len(cases)  # porosities differ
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


def test_run_summary_shows_each_case_with_its_run(synthetic_study, tmp_path):
    study = synthetic_study
    cases = [study.cases[n] for n in NAMES]
    runs = [study.root / "sim" / n / "run.json" for n in NAMES]
    tsv, md, html = tmp_path / "r.tsv", tmp_path / "r.md", tmp_path / "r.html"
    tables.write_run_summary(runs, cases, study.config["study"], tsv, md, html)
    header, *rows = (line.split("\t") for line in tsv.read_text().splitlines())
    assert [r[0] for r in rows] == NAMES
    for row, path in zip(rows, runs, strict=True):
        run = read_json(path)
        shown = dict(zip(header, row, strict=True))
        assert shown["Stop reason"] == run["stop_reason"]
        assert shown["Cohesion"] == run["cohesion"]
        assert shown["Inside"] == tables.fmt(run["particles"]["inside"])
        assert shown["AM fed"] == tables.fmt(run["particles"]["fed"]["AM"])
    assert rows[0][header.index("Inside")] != rows[1][header.index("Inside")]
    page = html.read_text()
    assert f"preset {study.config['study']['preset']}" in page
    assert "stiffness_divisor" in page and "dimensionless_groups / " in page


def test_flatten():
    assert tables.flatten({"a": {"b": 1, "c": [1, 2]}, "d": "x"}) == {"a / b": 1, "d": "x"}


def test_movies(synthetic_study, tmp_path):
    case = synthetic_study.cases["C"]
    h5 = synthetic_study.root / "sim" / "C" / "snapshots.h5"
    geometry = synthetic_study.root / "geometry" / "geometry.json"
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
