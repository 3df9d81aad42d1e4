"""The segment driver's checks between segments."""

import pytest
from cathode_dem.simulate import runcontrol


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


def test_seconds_left_uses_the_particles_inside_now_and_the_recent_rate():
    """Early cheap segments do not make the estimate optimistic: the last ones set it."""
    from cathode_dem.simulate.runcontrol import seconds_left

    plan = {"max_segments": 10, "segment_steps": 1000}
    # two cheap early segments (few particles, fast), then three at 20000 particles
    segments = [{"atoms": 1000, "particle_steps": 1e6, "wall_time": 0.1}] * 2 + [
        {"atoms": 20000, "particle_steps": 2e7, "wall_time": 10.0}
    ] * 3
    left = seconds_left(segments, plan)
    assert left["rate"] == pytest.approx(2e6)
    # 5 segments x 1000 steps x 20000 particles at 2e6 particle-steps/s
    assert left["seconds"] == pytest.approx(50.0)
    # the mean over every segment would have said 5 x (30.2 / 5) s = 30 s
    assert left["seconds"] > 5 * sum(s["wall_time"] for s in segments) / len(segments)
