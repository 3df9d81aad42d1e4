"""Electrode properties as the figures plot them: axis labels, log scales, panel order, values."""

from __future__ import annotations

#: Property keys of properties/{case}.json -> (axis label with unit, log scale).
PROPERTY_LABELS = {
    "porosity": ("Porosity (–)", False),
    "electrical_conductivity": ("Conductivity $\\sigma$ (S m$^{-1}$)", True),
    "effective_diffusivity": ("$D_\\mathrm{eff}/D_0$ (–)", False),
    "tortuosity_factor": ("Tortuosity factor (–)", False),
    "macmullin_number": ("MacMullin number (–)", False),
    "bc_coordination_number": ("Mean BC-BC coordination (–)", False),
}
#: The four properties of Figs. 5 and 6, in panel order.
FILAMENT_PROPERTIES = (
    "porosity",
    "electrical_conductivity",
    "effective_diffusivity",
    "tortuosity_factor",
)


def number(value) -> float:
    """``float(value)``, NaN for a missing or non-numeric value (a property left empty)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")
