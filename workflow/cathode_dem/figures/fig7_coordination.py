"""Fig. 7: distribution of the BC-BC coordination number (AM removed) for the compared cases."""

from __future__ import annotations

import os
import textwrap
from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from cathode_dem.figures import case_styles, panels
from cathode_dem.figures.style import SINGLE_COLUMN, save_figure, use_style
from cathode_dem.io import read_json

PathLike = str | os.PathLike[str]


def coordination_distribution(properties: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(coordination numbers, fraction of BC particles)`` from a property file."""
    dist = properties.get("bc_coordination_distribution") or {}
    counts = np.asarray(dist.get("count", []), dtype=float)
    numbers = np.asarray(dist.get("coordination_number", np.arange(counts.size)), dtype=float)
    numbers = numbers[: counts.size]
    total = counts.sum()
    return numbers, (counts / total if total > 0 else counts)


def render_coordination_figure(
    cases: Sequence[dict],
    properties: Sequence[PathLike],
    pdf: PathLike,
    png: PathLike,
    all_names: Sequence[str] = (),
    footnote: str | None = None,
) -> plt.Figure:
    """Grouped bars of the BC-BC coordination-number distribution, dashed lines at the means.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    if not cases:
        return panels.placeholder_figure(
            pdf,
            png,
            "Fig. 7: BC-BC coordination",
            "No cases configured (figures.fig7_coordination is empty).",
        )
    use_style()
    names = list(all_names) or [c["case"] for c in cases]
    fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 2.4 + 0.3 * len(cases)), layout="constrained")
    n = len(cases)
    width = 0.8 / n
    for k, (case, path) in enumerate(zip(cases, properties, strict=True)):
        props = read_json(path)
        numbers, fraction = coordination_distribution(props)
        colour = case_styles.case_colour(case["case"], names)
        mean = props.get("bc_coordination_number")
        label = case_styles.case_label(case)
        if mean is not None:
            label += f"; mean {float(mean):.2f}"
            style = case_styles.CASE_LINESTYLES[(k + 1) % len(case_styles.CASE_LINESTYLES)]
            ax.axvline(float(mean), color=colour, linestyle=style, linewidth=1.0, zorder=3)
            ax.axvline(float(mean), color="white", linestyle="-", linewidth=2.2, zorder=2.9)
        label = textwrap.fill(label, 52)
        ax.bar(
            numbers + (k - (n - 1) / 2) * width,
            fraction,
            width=width,
            color=colour,
            hatch=case_styles.CASE_HATCHES[k % len(case_styles.CASE_HATCHES)],
            edgecolor="white",
            linewidth=0,
            hatch_linewidth=0.6,
            label=label,
        )
    ax.set_xlabel("BC-BC coordination number (–)")
    ax.set_ylabel("Fraction of BC particles (–)")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylim(bottom=0)
    fig.legend(loc="outside upper center", ncols=1)
    save_figure(fig, Path(pdf), Path(png), footnote=footnote)
    return fig
