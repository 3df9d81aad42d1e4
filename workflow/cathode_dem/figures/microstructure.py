"""Figs. 5 and 6: filament microstructures of two or more cases beside their electrode properties.

Each 3D view shows the section cut open along its axis (the particles behind the
plane through the axis that faces the camera), so the inside of the filament is
visible. The bars give porosity, electrical conductivity, effective diffusivity
and tortuosity factor, each labelled relative to the first case.
"""

from __future__ import annotations

import os
import string
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from cathode_dem.figures import case_styles, panels, property_axes, render3d, views
from cathode_dem.figures.style import DOUBLE_COLUMN, save_figure, use_style
from cathode_dem.io import read_json
from cathode_dem.section.filament import local_coordinates, read_section_h5
from cathode_dem.vocabulary import ATOM_TYPES

PathLike = str | os.PathLike[str]
RENDER_SIZE = (1400, 700)  # pixels of one 3D view before cropping


def cut_open(section: dict, cylinder: dict) -> np.ndarray:
    """Mask of the particles on the far side of the axial plane that faces ``section_view``."""
    local = local_coordinates(section["x"], cylinder)
    return local[:, 1] <= 0.0


def render_microstructure_figure(
    cases: Sequence[dict],
    sections: Sequence[PathLike],
    properties: Sequence[PathLike],
    pdf: PathLike,
    png: PathLike,
    all_names: Sequence[str] = (),
    title: str = "filament microstructure",
    footnote: str | None = None,
) -> plt.Figure:
    """3D views of the sections (one row per case) and a 2 x 2 block of property bars.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    if not cases:
        return panels.placeholder_figure(pdf, png, title, "No cases configured for this figure.")
    use_style()
    names = list(all_names) or [c["case"] for c in cases]
    n = len(cases)
    secs = [read_section_h5(p) for p in sections]
    props = [read_json(p) for p in properties]
    view = views.section_view(secs[0]["cylinder"])
    renders = []
    for sec in secs:
        keep = cut_open(sec, sec["cylinder"])
        renders.append(
            render3d.render_particles(
                sec["x"][keep], sec["types"][keep], sec["radius"][keep], view, size=RENDER_SIZE
            )
        )
    renders = render3d.crop_together(renders)
    height = max(2.8, 0.35 + 1.05 * n)
    fig = plt.figure(figsize=(DOUBLE_COLUMN, height), layout="constrained")
    outer = fig.add_gridspec(1, 2, width_ratios=[1.15, 1.0])
    left = outer[0].subgridspec(n, 1)
    right = outer[1].subgridspec(2, 2)
    letters = iter(string.ascii_lowercase)
    for k, (case, sec) in enumerate(zip(cases, secs, strict=True)):
        ax = fig.add_subplot(left[k])
        n_am = int(np.sum(sec["types"] == ATOM_TYPES["AM"]))
        n_bc = int(np.sum(sec["types"] == ATOM_TYPES["BC"]))
        panels.image_panel(
            ax,
            renders[k],
            case_styles.case_label(case, width=55),
            next(letters),
            px_per_m=views.pixels_per_metre(view, RENDER_SIZE),
            bar_fraction=0.2,
        )
        ax.text(
            0.5,
            -0.02,
            f"{n_am} AM, {n_bc} BC particles in the section",
            transform=ax.transAxes,
            ha="center",
            va="top",
            fontsize=7,
        )
    colours = [case_styles.case_colour(c["case"], names) for c in cases]
    labels = [c["case"] for c in cases]
    for k, key in enumerate(property_axes.FILAMENT_PROPERTIES):
        ax = fig.add_subplot(right[k // 2, k % 2])
        label, log = property_axes.PROPERTY_LABELS[key]
        values = [property_axes.number(p.get(key)) for p in props]
        panels.bar_panel(ax, labels, values, colours, label, log=log)
        panels.panel_letter(ax, next(letters))
    fig.legend(handles=panels.type_legend_handles(), loc="outside upper left", ncols=2)
    save_figure(fig, Path(pdf), Path(png), footnote=footnote)
    return fig
