"""Fig. 4: evolution of the extruder filling (3D views at successive times) and the fill curves.

Every case is shown at the same simulated times, ``k/n`` of the shortest run
(k = 1..n), so the rows compare fill levels directly; each view states its time
and fill level, and the fill curves mark the times shown.
"""

from __future__ import annotations

import os
import string
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from cathode_dem.figures import case_styles, extruder_scene, panels, render3d, snapshot_times, views
from cathode_dem.figures.style import DOUBLE_COLUMN, save_figure, use_style
from cathode_dem.io import read_json
from cathode_dem.simulate.snapshots import read_snapshot

PathLike = str | os.PathLike[str]
RENDER_SIZE = (700, 900)  # pixels of one 3D view before cropping
CURVE_WIDTH = 1.6  # width of the fill-curve column relative to one view


def view_times(end_times: Sequence[float], n_views: int) -> np.ndarray:
    """The common times shown: ``k/n_views`` of the shortest run, k = 1..n_views."""
    return min(end_times) * np.arange(1, n_views + 1) / n_views


def render_filling_figure(
    cases: Sequence[dict],
    snapshots: Sequence[PathLike],
    structures: Sequence[PathLike],
    geometry_json: PathLike,
    pdf: PathLike,
    png: PathLike,
    all_names: Sequence[str] = (),
    n_views: int = 4,
    footnote: str | None = None,
) -> plt.Figure:
    """Rows of 3D views (one row per case) and, at the right, fill fraction against time.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    if not cases:
        return panels.placeholder_figure(
            pdf, png, "Fig. 4: filling", "No cases configured (figures.fig4_filling is empty)."
        )
    use_style()
    scene = extruder_scene.load_scene(geometry_json)
    view = views.extruder_view(scene)
    structures = [read_json(p) for p in structures]
    times = [snapshot_times.snapshot_times(p) for p in snapshots]
    n_views = max(1, min(n_views, min(len(t) for t in times)))
    shown = view_times([t[-1] for t in times], n_views)
    n = len(cases)
    names = list(all_names) or [c["case"] for c in cases]
    renders, notes = [], []
    for row, (snap_path, structure) in enumerate(zip(snapshots, structures, strict=True)):
        fill = {s["index"]: s["fill_fraction"] for s in structure["snapshots"]}
        for t in shown:
            index = snapshot_times.nearest_index(times[row], t)
            snap = read_snapshot(snap_path, index)
            renders.append(render3d.render_snapshot(snap, view, scene, RENDER_SIZE))
            note = f"{float(snap['time']) * 1e3:.3g} ms"
            if fill.get(index) is not None:
                note += f", fill {100 * fill[index]:.0f} %"
            notes.append(note)
    renders = render3d.crop_together(renders)
    px_per_m = views.pixels_per_metre(view, RENDER_SIZE)
    ratios = [1.0] * n_views + [CURVE_WIDTH]
    row = panels.image_height(renders, 0.9 * DOUBLE_COLUMN / sum(ratios), 2.8) + 0.35
    fig = plt.figure(figsize=(DOUBLE_COLUMN, 0.4 + max(row * n, 2.4)), layout="constrained")
    grid = fig.add_gridspec(n, n_views + 1, width_ratios=ratios)
    letters = iter(string.ascii_lowercase)
    curve_ax = fig.add_subplot(grid[:, -1])
    for row, (case, structure) in enumerate(zip(cases, structures, strict=True)):
        colour = case_styles.case_colour(case["case"], names)
        for col in range(n_views):
            ax = fig.add_subplot(grid[row, col])
            k = row * n_views + col
            panels.image_panel(
                ax,
                renders[k],
                notes[k],
                next(letters),
                px_per_m=px_per_m,
                bar_fraction=0.45,
                show_bar=(row, col) == (n - 1, n_views - 1),
            )
            if col == 0:
                ax.text(
                    -0.06,
                    0.5,
                    case_styles.case_label(case, width=28),
                    rotation=90,
                    transform=ax.transAxes,
                    ha="right",
                    va="center",
                )
        t_curve = np.array([s["time"] for s in structure["snapshots"]], dtype=float) * 1e3
        f_curve = np.array([s["fill_fraction"] for s in structure["snapshots"]], dtype=float)
        marker = case_styles.CASE_MARKERS[row % len(case_styles.CASE_MARKERS)]
        curve_ax.plot(
            t_curve,
            100 * f_curve,
            color=colour,
            label=case["case"],
            linestyle=case_styles.CASE_LINESTYLES[row % len(case_styles.CASE_LINESTYLES)],
            marker=marker,
            markersize=2.5,
        )
        marks = [snapshot_times.nearest_index(t_curve / 1e3, t) for t in shown]
        curve_ax.plot(
            t_curve[marks],
            100 * f_curve[marks],
            linestyle="none",
            marker=marker,
            markerfacecolor="none",
            color=colour,
            markersize=7,
        )
    curve_ax.set_xlabel("Simulated time (ms)")
    curve_ax.set_ylabel("Fill level of the extruder (%)")
    curve_ax.set_ylim(bottom=0)
    curve_ax.set_xlim(left=0)
    curve_ax.legend(title="case", loc="upper left")
    panels.panel_letter(curve_ax, next(letters))
    fig.legend(handles=panels.type_legend_handles(), loc="outside upper center", ncols=2)
    save_figure(fig, Path(pdf), Path(png), footnote=footnote)
    return fig
