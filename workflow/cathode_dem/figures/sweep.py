"""Trend plots of a user-defined sweep: every property against the swept parameter."""

from __future__ import annotations

import os
import string
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from cathode_dem.figures import case_styles, panels, property_axes
from cathode_dem.figures.style import DOUBLE_COLUMN, save_figure, use_style
from cathode_dem.io import read_json

PathLike = str | os.PathLike[str]
#: Properties shown, in panel order.
SWEEP_PROPERTIES = (
    *property_axes.FILAMENT_PROPERTIES,
    "macmullin_number",
    "bc_coordination_number",
)
#: Axis labels of sweepable case parameters.
PARAMETER_LABELS = {"rpm": "Screw speed (rpm)", "cohesion": "Cohesion set", "feeding": "Feeding"}


def _sort_key(value) -> tuple:
    try:
        return (0, float(value), "")
    except (TypeError, ValueError):
        return (1, 0.0, str(value))


def render_sweep_figure(
    cases: Sequence[dict],
    properties: Sequence[PathLike],
    parameter: str,
    pdf: PathLike,
    png: PathLike,
    base: str | None = None,
    footnote: str | None = None,
) -> plt.Figure:
    """2 x 3 panels, one property each, against ``parameter``; the base case is marked.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    use_style()
    rows = sorted(
        zip(cases, [read_json(p) for p in properties], strict=True),
        key=lambda cp: _sort_key(cp[0][parameter]),
    )
    values = [c[parameter] for c, _ in rows]
    numeric = all(_sort_key(v)[0] == 0 for v in values)
    x = np.asarray(values, dtype=float) if numeric else np.arange(len(values))
    fig, axes = plt.subplots(2, 3, figsize=(DOUBLE_COLUMN, 4.2), layout="constrained")
    for k, (ax, key) in enumerate(zip(axes.flat, SWEEP_PROPERTIES, strict=True)):
        label, log = property_axes.PROPERTY_LABELS[key]
        y = np.array([property_axes.number(p.get(key)) for _, p in rows])
        ax.plot(x, y, marker="o", color="black")
        for xi, yi, (case, _) in zip(x, y, rows, strict=True):
            if case["case"] == base and np.isfinite(yi):
                ax.plot(
                    xi,
                    yi,
                    marker="o",
                    markersize=8,
                    markerfacecolor="none",
                    color=case_styles.CASE_PALETTE[0],
                    label=f"base case {base}",
                )
        if log and np.all(y[np.isfinite(y)] > 0) and np.nanmax(y) > 10 * np.nanmin(y):
            ax.set_yscale("log")
        if not numeric:
            ax.set_xticks(x, [str(v) for v in values])
        ax.set_xlabel(PARAMETER_LABELS.get(parameter, parameter))
        ax.set_ylabel(label)
        panels.panel_letter(ax, string.ascii_lowercase[k])
    if base:
        axes.flat[0].legend(loc="best")
    fig.suptitle(f"Sweep of {parameter} from case {base}" if base else f"Sweep of {parameter}")
    save_figure(fig, Path(pdf), Path(png), footnote=footnote)
    return fig
