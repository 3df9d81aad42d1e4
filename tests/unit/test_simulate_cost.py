"""The simulate job's predicted time and memory against what was measured on the study's screws."""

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
DRIVER_PEAK_MB = 309  # the Python driver while packing (294-309 MB measured)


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


@pytest.mark.parametrize(
    ("divisor", "rate"), [(1e6, 1.4e6), (3e5, 1.4e6), (1e3, 1.73e6), (1e4, 1.73e6), (10.0, 1.73e6)]
)
def test_the_rate_is_the_one_measured_at_the_nearest_divisor(divisor, rate):
    assert cost.single_core_rate({"reductions": {"stiffness_divisor": divisor}}) == rate


def test_two_ranks_of_a_paper_scale_state_give_what_was_measured_there():
    measured = (1.94, 1.96)  # bench/paper_throughput.py, 2.35e5 particles, 1 1 2
    assert measured[0] - 0.05 < cost.speedup(2, 2.35e5) < measured[1] + 0.05
    assert cost.speedup(2, 6.2e4) == pytest.approx(1.35)  # the default's case E
    assert cost.speedup(1, 2.35e5) == 1.0


def test_from_sixteen_ranks_up_the_grid_s_imbalance_caps_the_speed_up():
    for ranks, imbalance in ((16, 2.26), (32, 2.38), (128, 2.43), (512, 2.43)):
        assert cost.speedup(ranks, 2.35e5) == pytest.approx(ranks / imbalance)
    assert 1.04 < cost.imbalance(8) < 2.26  # between the counts measured
