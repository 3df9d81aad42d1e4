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
