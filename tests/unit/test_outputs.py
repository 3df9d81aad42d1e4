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


def test_run_json_records_the_inputs_the_contrast_cap_overrode(synthetic_study):
    """Smoke caps AM and wall at 25 x BC's reduced modulus: run.json says so, and by how much."""
    from cathode_dem.io import read_json

    run = read_json(synthetic_study.root / "sim" / "C" / "run.json")
    red = run["reductions"]
    config = synthetic_study.config
    overridden = {o["key"]: o for o in red["overridden_inputs"]}
    assert sorted(overridden) == ["materials.AM.youngs_modulus", "materials.wall.youngs_modulus"]
    cap = config["reductions"]["stiffness_contrast_cap"]
    divisor = config["reductions"]["stiffness_divisor"]
    bc = config["materials"]["BC"]["youngs_modulus"] / divisor
    for name in ("AM", "wall"):
        o = overridden[f"materials.{name}.youngs_modulus"]
        assert o["configured"] == config["materials"][name]["youngs_modulus"]
        assert o["reduced"] == pytest.approx(o["configured"] / divisor)
        assert o["used"] == pytest.approx(cap * bc) == red["youngs_modulus_simulated"][name]
        assert o["factor"] == pytest.approx(o["used"] / o["reduced"])
        assert o["by"] == "reductions.stiffness_contrast_cap"
