"""The processor grids' load imbalance, computed from positions."""

from __future__ import annotations

import numpy as np
import pytest
from cathode_dem.simulate import decomposition as dec

BOX = [0.0, 1.0, 0.0, 1.0, 0.0, 4.0]


def test_grids_are_every_factorisation():
    assert dec.grids(1) == [(1, 1, 1)]
    assert sorted(dec.grids(4)) == sorted(
        [(1, 1, 4), (1, 2, 2), (1, 4, 1), (2, 1, 2), (2, 2, 1), (4, 1, 1)]
    )
    assert all(px * py * pz == 12 for px, py, pz in dec.grids(12))
    with pytest.raises(ValueError, match="at least 1"):
        dec.grids(0)


def test_brick_counts_place_each_particle_once_and_clip_the_upper_faces():
    x = np.array([[0.1, 0.1, 0.1], [0.9, 0.9, 3.9], [1.0, 1.0, 4.0], [0.6, 0.2, 2.5]])
    counts = dec.brick_counts(x, BOX, (2, 1, 2))
    assert counts.sum() == len(x)
    assert counts[0, 0, 0] == 1 and counts[1, 0, 1] == 3


def test_a_uniform_state_is_balanced_and_a_one_sided_one_is_not():
    rng = np.random.default_rng(1)
    uniform = rng.uniform([0, 0, 0], [1, 1, 4], size=(40_000, 3))
    assert dec.grid_report(uniform, BOX, (1, 1, 8))["imbalance"] == pytest.approx(1.0, abs=0.05)
    # all particles in the lower half of z: slabs along z leave half the ranks empty
    lower = uniform * [1, 1, 0.5]
    slab = dec.grid_report(lower, BOX, (1, 1, 8))
    assert slab["imbalance"] == pytest.approx(2.0, abs=0.1) and slab["min_particles"] == 0
    best = dec.best_grid(lower, BOX, 8)
    assert best["imbalance"] == pytest.approx(1.0, abs=0.1)


def test_table_compares_the_plans_slabs_with_the_best_grid():
    rng = np.random.default_rng(2)
    x = rng.uniform([0, 0, 0], [1, 1, 2], size=(10_000, 3))  # the upper half of z empty
    rows = dec.decomposition_table(x, BOX, [1, 4])
    assert [r["ranks"] for r in rows] == [1, 4]
    assert rows[0]["best_over_slab_speed"] == pytest.approx(1.0)
    assert rows[1]["slab"]["grid"] == "1 1 4"
    assert rows[1]["best_over_slab_speed"] == pytest.approx(2.0, rel=0.1)


def test_a_tie_goes_to_the_plans_slabs_along_z():
    # a lattice of 4 x 4 x 16 cell centres: every grid of 8 bricks whose counts divide it
    # is perfect, "1 1 8" among them
    cells = np.array([4, 4, 16])
    x = (np.indices(cells).reshape(3, -1).T + 0.5) / cells * [1.0, 1.0, 4.0]
    assert dec.grid_report(x, BOX, (2, 2, 2))["imbalance"] == 1.0
    assert dec.best_grid(x, BOX, 8)["grid"] == "1 1 8"
