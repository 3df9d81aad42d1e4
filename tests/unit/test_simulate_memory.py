"""The simulate job's memory request against the memory measured on the study's screws."""

from __future__ import annotations

import pytest
from cathode_dem.simulate import cost

# The study's screw length at the default's reduction (docs/notes, 2026-12-24/25): its box
# and diameters, 2.2e5 particles.
PLAN = {
    "box": [-3.01e-4, 3.01e-4, -2.04e-4, 2.04e-4, -2.04e-4, 1.643e-3],
    "materials": {"diameter": {"AM": 1e-5, "BC": 5e-6}},
    "neighbor_skin": 2.5e-6,
}
PARTICLES = 2.2e5
DRIVER_PEAK_MB = 294  # the Python driver while packing


def _plan(grid: str) -> dict:
    ranks = 1
    for n in grid.split():
        ranks *= int(n)
    return {**PLAN, "processors": grid, "mpi_ranks": ranks}


def test_one_rank_has_no_ghosts_and_slabs_add_two_cutoff_layers_each():
    assert cost.ghost_share(_plan("1 1 1")) == 0.0
    two, thirty_two = cost.ghost_share(_plan("1 1 2")), cost.ghost_share(_plan("1 1 32"))
    assert thirty_two == pytest.approx(16 * two)
    assert thirty_two == pytest.approx(2 * 12.5e-6 * 32 / 1.847e-3, rel=1e-3)


@pytest.mark.parametrize(
    ("grid", "measured_rank_mb"),
    [("1 1 1", 312), ("1 1 2", 205)],  # RSS of each LIGGGHTS rank, measured
)
def test_request_covers_what_was_measured_without_asking_for_several_times_it(
    grid, measured_rank_mb
):
    plan = _plan(grid)
    measured = DRIVER_PEAK_MB + plan["mpi_ranks"] * measured_rank_mb
    requested = cost.memory_mb(plan, PARTICLES)
    assert measured < requested < 2 * measured
