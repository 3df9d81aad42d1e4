"""Steady-state detector, thermo parsing and particle bookkeeping of the run control."""

import numpy as np
import pytest
from cathode_dem.properties import structure
from cathode_dem.simulate import runcontrol
from cathode_dem.simulate.deck import THERMO_COLUMNS

DENS = {"AM": 3510.0, "BC": 1006.0}


def _segments(flows, am_fraction=0.35, seg_time=1e-3, rng=None, noise=0.0, fill=0.5):
    segs = []
    for k, flow in enumerate(flows):
        f = flow * (1 + (rng.normal(0, noise) if rng is not None else 0.0))
        v = f * seg_time / (am_fraction * DENS["AM"] + (1 - am_fraction) * DENS["BC"])
        m_am, m_bc = v * am_fraction * DENS["AM"], v * (1 - am_fraction) * DENS["BC"]
        segs.append(
            {
                "index": k,
                "mass_out": {"AM": m_am, "BC": m_bc},
                "count_out": {"AM": 50, "BC": 200},
                "fill_fraction": fill[k] if isinstance(fill, list) else fill,
            }
        )
    return segs


def _check(segs, window=8, flow_tol=0.05, am_tol=0.02):
    cfg = {
        "window_segments": window,
        "flow_tolerance": flow_tol,
        "am_fraction_tolerance": am_tol,
        "min_particles_out": 100,
        "min_fill_fraction": 0.4,
        "fill_tolerance": 0.02,
    }
    return runcontrol.steady_state(segs, DENS, cfg, 1e-3)


def test_stationary_noisy_flow_stops():
    rng = np.random.default_rng(1)
    segs = _segments([1e-9] * 20, rng=rng, noise=0.02)
    stationary, metrics = _check(segs)
    assert stationary
    assert metrics["outlet_mass_flow"] == pytest.approx(1e-9, rel=0.05)
    assert metrics["outlet_am_volume_fraction_halves"][0] == pytest.approx(0.35)


def test_drifting_flow_keeps_going():
    segs = _segments(np.linspace(0.2e-9, 1e-9, 20))
    stationary, metrics = _check(segs)
    assert not stationary
    assert metrics["outlet_flow_relative_change"] > 0.05


def test_drifting_composition_keeps_going():
    segs = _segments([1e-9] * 4) + _segments([1e-9] * 4, am_fraction=0.5)
    stationary, metrics = _check(segs)
    assert not stationary
    assert metrics["outlet_am_fraction_change"] == pytest.approx(0.15, abs=1e-9)


def test_no_outflow_is_not_steady():
    segs = _segments([0.0] * 10)
    stationary, metrics = _check(segs)
    assert not stationary
    # recorded as unknown, never as an infinity that strict JSON readers reject
    assert metrics["outlet_flow_relative_change"] is None
    assert metrics["outlet_am_fraction_change"] is None
    assert metrics["outlet_am_volume_fraction_halves"] == [None, None]


def test_steady_outflow_from_an_unfilled_extruder_is_not_steady():
    # powder falling through a nearly empty extruder: constant outflow, fill 0.02
    stationary, metrics = _check(_segments([1e-9] * 20, fill=0.02))
    assert not stationary and not metrics["filled"]
    assert metrics["outlet_flow_relative_change"] < 0.05


def test_filling_extruder_is_not_steady_until_its_fill_level_is():
    rising = list(np.linspace(0.40, 0.50, 8))
    stationary, metrics = _check(_segments([1e-9] * 8, fill=rising))
    assert not stationary and metrics["filled"]
    assert metrics["fill_fraction_change"] > 0.02
    assert _check(_segments([1e-9] * 8, fill=[0.5] * 8))[0]


def test_fill_fraction_counts_particles_between_the_planes():
    snap = {
        "x": np.array([[0, 0, -1e-5], [0, 0, 1e-5], [0, 0, 2e-5], [0, 0, 9e-5]]),
        "radius": np.array([1e-6, 1e-6, 2e-6, 1e-6]),
    }
    got = structure.fill_fraction(snap, {"zlo": 0.0, "zhi": 5e-5}, 1e-15)
    assert got == pytest.approx(4 / 3 * np.pi * (1e-18 + 8e-18) / 1e-15)


def test_short_history_is_not_steady():
    assert not _check(_segments([1e-9] * 5))[0]


def test_parse_thermo_takes_last_run_block():
    header = "Step Time Atoms KinEng " + " ".join(c[2:] for c in THERMO_COLUMNS[4:-1]) + " CPU"
    row0 = " ".join(["100"] + ["0"] * (len(THERMO_COLUMNS) - 1))
    row1 = " ".join(["200"] + ["1.5"] * (len(THERMO_COLUMNS) - 1))
    text = "\n".join(
        [
            "LIGGGHTS",
            header,
            "0 " + row0[4:],
            "Loop time of 1",
            header,
            row0,
            row1,
            "Loop time of 2 on 1 procs",
            "System init",
        ]
    )
    rows = runcontrol.parse_thermo(text)
    assert [r["step"] for r in rows] == [100, 200]
    assert rows[1]["v_out_am"] == 1.5


def test_liggghts_error_lines_are_collected():
    errors = runcontrol.liggghts_errors(
        "x\nERROR: Lost atoms (foo.cpp:1)\n", "ERROR: Lost atoms (foo.cpp:1)"
    )
    assert errors == ["ERROR: Lost atoms (foo.cpp:1)"]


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
    t = runcontrol.totals(segs)
    assert t["fed"] == {"AM": 20, "BC": 60}
    assert t["prefilled"] == {"AM": 3, "BC": 5}
    assert t["lost"] == 80 + 8 - 7 - 70


def test_mean_overlap_measures_contacts():
    snap = {"x": np.array([[0, 0, 0], [1.9, 0, 0], [10, 0, 0]], float), "radius": np.ones(3)}
    m = runcontrol.mean_overlap(snap)
    assert m["contacts"] == 1
    assert m["mean_overlap_over_reduced_radius"] == pytest.approx(0.1 / 0.5)


def test_losing_more_than_the_limit_fails_the_case_with_the_count(tmp_path):
    plan = {"case": "C", "lost_fraction_limit": 0.01}
    run = runcontrol.CaseRun(plan, "", tmp_path, tmp_path, [])
    seg = {
        "count_in": {"AM": 100, "BC": 900},
        "count_prefill": {"AM": 0, "BC": 0},
        "count_out": {"AM": 0, "BC": 0},
        "atoms": 980,
        "mass_in": {"AM": 1, "BC": 1},
        "mass_out": {"AM": 0, "BC": 0},
    }
    with pytest.raises(runcontrol.SimulationError, match=r"20 of 1000 particles \(2.0%\)"):
        run._check_losses({"segments": [seg]})
    seg["atoms"] = 995
    run._check_losses({"segments": [seg]})  # 5 lost, within 1 %
