"""Matplotlib pieces the figures share: panel letters, render and bar panels, legends, placeholders.

A render panel shows a 3D view (``render3d``) without axes, with a scale bar below;
a bar panel compares one property across cases; a placeholder figure says why a
figure has nothing to show (no cases configured), so its target still exists.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch

from cathode_dem.figures.case_styles import CASE_HATCHES
from cathode_dem.figures.style import SINGLE_COLUMN, TYPE_COLOURS, save_figure, use_style


def type_legend_handles() -> list[Patch]:
    """Legend patches for AM and BC particles."""
    return [Patch(facecolor=TYPE_COLOURS[t], label=t) for t in ("AM", "BC")]


def panel_letter(ax: plt.Axes, letter: str) -> None:
    """A bold panel letter ``(a)`` outside the upper left corner of a plot."""
    ax.text(
        -0.02,
        1.02,
        f"({letter})",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontweight="bold",
        fontsize=8,
    )


def nice_length(target: float) -> float:
    """The largest of 1, 2, 5 x 10^k not above ``target`` (a scale-bar length)."""
    exponent = 10.0 ** np.floor(np.log10(target))
    return max(m * exponent for m in (1.0, 2.0, 5.0) if m * exponent <= target)


def image_height(images: Sequence[np.ndarray], width: float, limit: float) -> float:
    """Height (in) that shows the tallest of ``images`` at ``width`` (in), at most ``limit``."""
    aspect = max(im.shape[0] / im.shape[1] for im in images)
    return min(width * aspect, limit)


def image_panel(
    ax: plt.Axes,
    image: np.ndarray,
    title: str | None = None,
    letter: str | None = None,
    px_per_m: float | None = None,
    bar_fraction: float = 0.3,
    show_bar: bool = True,
) -> None:
    """Show a render without axes: title with panel letter above, scale bar in a strip below.

    With ``show_bar=False`` the strip stays (panels keep one size) but is left empty.
    """
    strip = 0
    if px_per_m:
        strip = max(int(0.09 * image.shape[0]), int(0.12 * image.shape[1]), 24)
        image = np.concatenate([image, np.full((strip, *image.shape[1:]), 255, image.dtype)])
    ax.imshow(image, interpolation="antialiased")
    ax.set_axis_off()
    head = " ".join(p for p in (f"({letter})" if letter else None, title) if p)
    if head:
        ax.set_title(head)
    if px_per_m and show_bar:
        h, w = image.shape[:2]
        length = nice_length(bar_fraction * w / px_per_m)
        px = length * px_per_m
        x1, y = w - 2, h - 0.4 * strip
        ax.plot([x1 - px, x1], [y, y], color="black", linewidth=1.5, solid_capstyle="butt")
        ax.text(x1 - px - 0.02 * w, y, f"{length * 1e6:g} µm", ha="right", va="center", fontsize=7)


def bar_panel(
    ax: plt.Axes,
    names: Sequence[str],
    values: Sequence[float],
    colours: Sequence[str],
    ylabel: str,
    log: bool = False,
    relative: bool = True,
) -> None:
    """Bars of one property per case, labelled relative to the first (``relative``).

    Bars are labelled with their values instead when the first is zero or missing;
    ``log`` asks for a log axis, used when the values span more than a decade.
    """
    values = np.asarray(values, dtype=float)
    positions = np.arange(len(values))
    finite = np.isfinite(values)
    hatches = [CASE_HATCHES[k % len(CASE_HATCHES)] for k in range(len(values))]
    for p in positions[finite]:
        ax.bar(
            p,
            values[p],
            color=colours[p],
            hatch=hatches[p],
            edgecolor="white",
            width=0.6,
            linewidth=0,
            hatch_linewidth=0.6,
        )
    ax.set_xticks(positions, list(names))
    ax.set_ylabel(ylabel)
    positive = values[finite][values[finite] > 0]
    if log and positive.size == finite.sum() > 1 and positive.max() > 10 * positive.min():
        ax.set_yscale("log")
    else:
        top = np.max(np.abs(values[finite]), initial=0.0)
        if np.all(values[finite] >= 0):
            ax.set_ylim(0.0, 1.18 * top if top > 0 else 1.0)
    ratio = relative and len(values) > 1 and finite[0] and values[0] != 0
    for p, v in zip(positions, values, strict=True):
        if not np.isfinite(v):
            text, y = "n/a", 0.0
        elif ratio:
            text, y = (f"×{v / values[0]:.3g}" if p else "ref."), v
        else:
            text, y = f"{v:.3g}", v
        ax.annotate(
            text,
            (p, max(y, 0.0) if ax.get_yscale() == "linear" else y),
            xytext=(0, 1.5),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=7,
        )


def placeholder_figure(
    pdf: str | os.PathLike[str], png: str | os.PathLike[str], title: str, message: str
) -> plt.Figure:
    """A small figure that states why a figure has nothing to show (so the target exists).

    Returns the saved figure (closed).
    """
    use_style()
    fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 1.2))
    ax.set_axis_off()
    ax.text(0.5, 0.65, title, ha="center", va="center", fontweight="bold", transform=ax.transAxes)
    ax.text(0.5, 0.3, textwrap.fill(message, 60), ha="center", va="center", transform=ax.transAxes)
    save_figure(fig, pdf, png)
    return fig
