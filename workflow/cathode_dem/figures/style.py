"""The one plotting style: colours per particle type, figure sizes, saving to PDF and PNG."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cathode_dem.io import atomic_path  # noqa: E402

STYLE_FILE = Path(__file__).resolve().parents[3] / "resources" / "plot_style.mplstyle"

#: Okabe-Ito colours, the same for a particle type in every figure.
TYPE_COLOURS = {"AM": "#0072B2", "BC": "#E69F00", "wall": "#999999"}
#: Journal column widths in inches (8.5 cm and 17.8 cm).
SINGLE_COLUMN = 3.35
DOUBLE_COLUMN = 7.0


def use_style(style_file: str | os.PathLike[str] | None = None) -> None:
    """Apply the project's matplotlib style (``resources/plot_style.mplstyle`` by default)."""
    plt.style.use(str(style_file or STYLE_FILE))


def save_figure(
    fig: plt.Figure,
    pdf_path: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    footnote: str | None = None,
) -> None:
    """Save ``fig`` as vector PDF and 300 dpi PNG, each written atomically, then close it.

    ``footnote`` (the preset and its reductions) is set in small type below the figure,
    which grows to hold it.
    """
    extra = {}
    if footnote:
        fig.text(0.01, 0.0, footnote, ha="left", va="top", fontsize=5, wrap=True)
        extra = {"bbox_inches": "tight", "pad_inches": 0.03}
    for path, fmt in ((pdf_path, "pdf"), (png_path, "png")):
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=300, **extra)
    plt.close(fig)
