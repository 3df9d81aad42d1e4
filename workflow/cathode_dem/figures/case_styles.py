"""How a case looks in every figure: its colour, line style, marker, hatch and label."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

#: Colours of cases (Okabe-Ito and Tol, colour-blind safe, never the AM or BC colour).
CASE_PALETTE = ("#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#882255", "#999933")
#: Line styles, markers and hatches of the cases within one figure (distinct without colour).
CASE_LINESTYLES = ("-", "--", ":", "-.")
CASE_MARKERS = ("o", "s", "^", "D", "v", "P")
CASE_HATCHES = ("", "//", "..", "xx", "\\\\", "++")


def case_label(case: dict, width: int | None = None) -> str:
    """``"C: description"`` from a case-matrix entry, wrapped to ``width`` characters."""
    label = f"{case['case']}: {case['description']}" if case.get("description") else case["case"]
    return textwrap.fill(label, width) if width else label


def case_colour(name: str, all_names: Sequence[str]) -> str:
    """The colour of a case: fixed by its position in the case matrix, the same in every figure."""
    names = list(all_names)
    index = names.index(name) if name in names else len(names)
    return CASE_PALETTE[index % len(CASE_PALETTE)]
