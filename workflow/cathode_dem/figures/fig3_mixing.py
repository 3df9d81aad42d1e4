"""Fig. 3: mixing state of the feeding cases (3D, coloured by type) and their partial RDFs."""

from __future__ import annotations

import os
import string
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from cathode_dem.figures import case_styles, extruder_scene, panels, render3d, snapshot_times, views
from cathode_dem.figures.style import DOUBLE_COLUMN, TYPE_COLOURS, save_figure, use_style
from cathode_dem.io import read_json
from cathode_dem.simulate.snapshots import read_snapshot

PathLike = str | os.PathLike[str]
LETTERS = string.ascii_lowercase
RDF_HEIGHT = 1.7  # inches
RENDER_SIZE = (1000, 1200)  # pixels of one 3D view before cropping
#: Partial RDF pairs: colour and line style (distinct without colour, too).
PAIR_STYLES = {
    "AM-AM": {"color": TYPE_COLOURS["AM"], "linestyle": "-"},
    "AM-BC": {"color": "#009E73", "linestyle": "--"},
    "BC-BC": {"color": TYPE_COLOURS["BC"], "linestyle": ":"},
}


def render_mixing_figure(
    cases: Sequence[dict],
    snapshots: Sequence[PathLike],
    structures: Sequence[PathLike],
    geometry_json: PathLike,
    pdf: PathLike,
    png: PathLike,
    footnote: str | None = None,
) -> plt.Figure:
    """One column per case: the extruder contents above, their partial RDFs below.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    if not cases:
        return panels.placeholder_figure(
            pdf, png, "Fig. 3: mixing", "No cases configured (figures.fig3_mixing is empty)."
        )
    use_style()
    scene = extruder_scene.load_scene(geometry_json)
    view = views.extruder_view(scene)
    n = len(cases)
    rdfs, images, snap_times = [], [], []
    for snap_path, structure_path in zip(snapshots, structures, strict=True):
        rdf = read_json(structure_path)["rdf"]
        index = snapshot_times.nearest_index(snapshot_times.snapshot_times(snap_path), rdf["time"])
        snap = read_snapshot(snap_path, index)
        images.append(render3d.render_snapshot(snap, view, scene, RENDER_SIZE))
        rdfs.append(rdf)
        snap_times.append(float(snap["time"]))
    images = render3d.crop_together(images)
    top = panels.image_height(images, 0.9 * DOUBLE_COLUMN / n, 4.0)
    fig, axes = plt.subplots(
        2,
        n,
        figsize=(DOUBLE_COLUMN, top + RDF_HEIGHT + 0.8),
        height_ratios=[top, RDF_HEIGHT],
        squeeze=False,
        layout="constrained",
    )
    rdf_axes = axes[1]
    for k, (case, rdf) in enumerate(zip(cases, rdfs, strict=True)):
        panels.image_panel(
            axes[0, k],
            images[k],
            case_styles.case_label(case, width=34),
            LETTERS[k],
            px_per_m=views.pixels_per_metre(view, RENDER_SIZE),
        )
        axes[0, k].text(
            0.5,
            -0.01,
            f"t = {snap_times[k] * 1e3:.3g} ms",
            transform=axes[0, k].transAxes,
            ha="center",
            va="top",
            fontsize=7,
        )
        ax = rdf_axes[k]
        r = np.asarray(rdf["r"], dtype=float) * 1e6
        for pair, style in PAIR_STYLES.items():
            if pair in rdf:
                ax.plot(r, np.asarray(rdf[pair], dtype=float), label=pair, **style)
        ax.axhline(1.0, color="0.6", linewidth=0.5, zorder=0)
        ax.set_xlabel("r (µm)")
        ax.set_xlim(0, r.max() if r.size else 1)
        if k == 0:
            ax.set_ylabel("g(r) (–)")
            ax.legend(loc="upper right", handlelength=2.2)
        panels.panel_letter(ax, LETTERS[n + k])
    ymax = max(ax.get_ylim()[1] for ax in rdf_axes)
    for ax in rdf_axes:
        ax.set_ylim(0, ymax)
    fig.legend(handles=panels.type_legend_handles(), loc="outside upper center", ncols=2)
    save_figure(fig, Path(pdf), Path(png), footnote=footnote)
    return fig
