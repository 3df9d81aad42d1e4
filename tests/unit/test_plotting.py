"""The figure modules render from synthetic study outputs: PDF (vector) + 300 dpi PNG."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from cathode_dem.plotting import common, fig3_mixing, fig4_filling, microstructure, targets
from cathode_dem.plotting.fig3_mixing import render_mixing_figure
from cathode_dem.plotting.fig4_filling import render_filling_figure, view_times
from cathode_dem.plotting.fig7_coordination import (
    coordination_distribution,
    render_coordination_figure,
)
from cathode_dem.plotting.microstructure import render_microstructure_figure
from cathode_dem.plotting.style import TYPE_COLOURS
from cathode_dem.plotting.sweep import render_sweep_figure
from cathode_dem.plotting.synthetic import SYNTHETIC_CASES, write_synthetic_study
from PIL import Image

CASES = {c["case"]: c for c in SYNTHETIC_CASES}
NAMES = list(CASES)


@pytest.fixture(autouse=True)
def small_renders(monkeypatch):
    """Small 3D renders without supersampling keep these tests fast."""
    monkeypatch.setattr(common, "SUPERSAMPLE", 1)
    for module in (fig3_mixing, fig4_filling, microstructure):
        monkeypatch.setattr(module, "RENDER_SIZE", (300, 300))


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    return write_synthetic_study(tmp_path_factory.mktemp("study"), n_particles=400, n_snapshots=4)


def files(study: Path, kind: str, names: list[str], ext: str) -> list[Path]:
    return [study / kind / f"{n}{ext}" for n in names]


def snaps(study: Path, names: list[str]) -> list[Path]:
    return [study / "sim" / n / "snapshots.h5" for n in names]


def assert_figure(pdf: Path, png: Path, vector_only: bool = False) -> None:
    head = pdf.read_bytes()
    assert head.startswith(b"%PDF")
    if vector_only:
        assert b"/Subtype /Image" not in head
    with Image.open(png) as im:
        assert im.info["dpi"] == pytest.approx((300, 300), abs=0.5)
        assert im.width > 600


def test_fig3_mixing(study, tmp_path):
    names = ["A", "B", "C"]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render_mixing_figure(
        [CASES[n] for n in names],
        snaps(study, names),
        files(study, "structure", names, ".json"),
        study / "geometry" / "geometry.json",
        pdf,
        png,
    )
    assert_figure(pdf, png)


def test_fig4_filling(study, tmp_path):
    names = ["C", "D"]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render_filling_figure(
        [CASES[n] for n in names],
        snaps(study, names),
        files(study, "structure", names, ".json"),
        study / "geometry" / "geometry.json",
        pdf,
        png,
        all_names=NAMES,
        n_views=3,
    )
    assert_figure(pdf, png)


def test_view_times_are_common_fractions_of_the_shortest_run():
    assert view_times([8.0, 6.0], 3) == pytest.approx([2.0, 4.0, 6.0])


def test_microstructure_figure(study, tmp_path):
    names = ["C", "E"]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render_microstructure_figure(
        [CASES[n] for n in names],
        files(study, "section", names, ".h5"),
        files(study, "properties", names, ".json"),
        pdf,
        png,
        all_names=NAMES,
    )
    assert_figure(pdf, png)


def test_fig7_is_vector(study, tmp_path):
    names = ["C", "E"]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render_coordination_figure(
        [CASES[n] for n in names], files(study, "properties", names, ".json"), pdf, png, NAMES
    )
    assert_figure(pdf, png, vector_only=True)


def test_coordination_distribution_is_normalised():
    numbers, fraction = coordination_distribution(
        {"bc_coordination_distribution": {"coordination_number": [0, 1, 2], "count": [1, 3, 0]}}
    )
    assert numbers.tolist() == [0, 1, 2]
    assert fraction.tolist() == [0.25, 0.75, 0.0]
    numbers, fraction = coordination_distribution({})
    assert numbers.size == fraction.size == 0


@pytest.mark.parametrize("parameter", ["rpm", "cohesion"])
def test_sweep_figure(study, tmp_path, parameter):
    cases = [CASES["C"], CASES["D"], CASES["E"]]
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render_sweep_figure(
        cases, files(study, "properties", ["C", "D", "E"], ".json"), parameter, pdf, png, base="C"
    )
    assert_figure(pdf, png, vector_only=True)


@pytest.mark.parametrize(
    "render",
    [
        lambda pdf, png: render_mixing_figure([], [], [], "unused", pdf, png),
        lambda pdf, png: render_filling_figure([], [], [], "unused", pdf, png),
        lambda pdf, png: render_microstructure_figure([], [], [], pdf, png),
        lambda pdf, png: render_coordination_figure([], [], pdf, png),
    ],
)
def test_empty_case_list_renders_a_placeholder(tmp_path, render):
    pdf, png = tmp_path / "f.pdf", tmp_path / "f.png"
    render(pdf, png)
    assert b"/Subtype /Image" not in pdf.read_bytes()
    with Image.open(png) as im:
        assert im.info["dpi"] == pytest.approx((300, 300), abs=0.5)


def rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)], dtype=float)


def test_particles_take_their_type_colour():
    x = np.array([[0.0, 0.0, 0.0], [3e-6, 0.0, 0.0]])
    view = common.View(direction=(0.0, 1.0, 0.0), up=(0.0, 0.0, 1.0))
    palette = {t: rgb(c) / np.linalg.norm(rgb(c)) for t, c in TYPE_COLOURS.items()}
    for name, type_id in common.TYPE_IDS.items():
        image = common.render_particles(x, [type_id] * 2, [1e-6] * 2, view, size=(200, 120))
        ink = image.reshape(-1, 3).astype(float)
        ink = ink[(ink.min(axis=1) < 240) & (np.linalg.norm(ink, axis=1) > 80)]
        hue = ink / np.linalg.norm(ink, axis=1, keepdims=True)
        nearest = [
            min(palette, key=lambda t, h=h: float(np.linalg.norm(h - palette[t]))) for h in hue
        ]
        assert nearest.count(name) > 0.8 * len(nearest)


def test_crop_together_keeps_one_scale():
    a = np.full((50, 60, 3), 255, np.uint8)
    b = a.copy()
    a[10:20, 5:15] = 0
    b[30:40, 40:50] = 0
    ca, cb = common.crop_together([a, b], margin=0)
    assert ca.shape == cb.shape == (30, 45, 3)


def test_case_labels_and_colours_follow_the_case_matrix():
    assert common.case_label({"case": "C", "description": "side by side"}) == "C: side by side"
    assert common.case_label({"case": "C", "description": ""}) == "C"
    assert common.case_colour("D", NAMES) == common.case_colour("D", ["D", *NAMES][1:])
    assert common.case_colour("C", NAMES) != common.case_colour("D", NAMES)
    assert not {common.case_colour(n, NAMES) for n in NAMES} & set(TYPE_COLOURS.values())


def test_figure_targets_and_sweeps():
    cases = [
        CASES["C"],
        dict(CASES["C"], case="C_rpm100", rpm=100.0, sweep={"base": "C", "parameter": "rpm"}),
    ]
    sweeps = targets.sweep_groups(cases)
    assert [c["case"] for c in sweeps[("C", "rpm")]] == ["C", "C_rpm100"]
    out = targets.figure_targets("results/x", ["C", "C_rpm100"], sweeps, movies=False)
    assert "results/x/figures/sweep_C_rpm.png" in out
    assert "results/x/figures/fig7_coordination.pdf" in out
    assert not any(t.endswith(".gif") for t in out)
    with_movies = targets.figure_targets("results/x", ["C"], {}, movies=True)
    assert {"results/x/movies/C_filling.gif", "results/x/movies/C_trajectory.gif"} <= set(
        with_movies
    )


def test_figure_case_lists_leave_out_unknown_cases(capsys):
    lists = targets.figure_case_lists({"fig3_mixing": ["A", "Z"], "movies": True}, CASES)
    assert [c["case"] for c in lists["fig3_mixing"]] == ["A"]
    assert "movies" not in lists
    assert re.search(
        r"figures\.fig3_mixing: case\(s\) Z not in the case matrix", capsys.readouterr().err
    )
