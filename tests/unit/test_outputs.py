"""Particle bookkeeping and measured overlaps of a finished case's run.json."""

import numpy as np
import pytest
from cathode_dem.simulate import outputs


def test_totals_count_lost_particles():
    segs = [
        {
            "count_in": {"AM": 10, "BC": 30},
            "count_out": {"AM": 0, "BC": 0},
            "atoms": 40,
            "count_prefill": {"AM": 3, "BC": 5},
            "mass_in": {"AM": 1, "BC": 1},
            "mass_out": {"AM": 0, "BC": 0},
        },
        {
            "count_in": {"AM": 10, "BC": 30},
            "count_out": {"AM": 2, "BC": 5},
            "atoms": 70,
            "count_prefill": {"AM": 0, "BC": 0},
            "mass_in": {"AM": 1, "BC": 1},
            "mass_out": {"AM": 0, "BC": 0},
        },
    ]
    t = outputs.totals(segs)
    assert t["fed"] == {"AM": 20, "BC": 60}
    assert t["prefilled"] == {"AM": 3, "BC": 5}
    assert t["lost"] == 80 + 8 - 7 - 70


def test_mean_overlap_measures_contacts():
    snap = {"x": np.array([[0, 0, 0], [1.9, 0, 0], [10, 0, 0]], float), "radius": np.ones(3)}
    m = outputs.mean_overlap(snap)
    assert m["contacts"] == 1
    assert m["mean_overlap_over_reduced_radius"] == pytest.approx(0.1 / 0.5)
