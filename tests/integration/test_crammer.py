"""The crammer (``feed.crammer_pressure_over_strength``) in real LIGGGHTS: a particle in
the feed layer falls at gravity plus the crammer's push, one below the cut plane at
gravity alone."""

import pytest
from cathode_dem.simulate import deck, runplan

from tests.integration.conftest import run_small_deck

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def test_particles_in_the_feed_layer_are_pushed_down(default_config, plan_geometry, tmp_path):
    default_config["feed"]["crammer_pressure_over_strength"] = 20.0
    case = {"case": "C", "feeding": "side_by_side", "cohesion": "low", "rpm": 500}
    plan = runplan.build_plan(default_config, case, plan_geometry)
    crammer = plan["feed_crammer"]
    zlo, zhi = crammer["block"][4:]
    d = plan["materials"]["diameter"]["BC"]
    steps = 200
    output = run_small_deck(
        tmp_path,
        plan,
        plan_geometry["box"],
        [
            f"create_atoms 1 single 0.0 0.0 {0.5 * (zlo + zhi)!r} units box",
            f"create_atoms 1 single 0.0 0.0 {zlo - 10 * d!r} units box",
            f"set group all diameter {d!r} density {plan['materials']['density']['BC']!r}",
            *deck.crammer_lines(plan),
            "fix integrate all nve/sphere",
            "variable v_in equal vz[1]",
            "variable v_out equal vz[2]",
            f"run {steps}",
            'print "vz ${v_in} ${v_out}"',
        ],
    )
    line = next(ln for ln in output.splitlines() if ln.startswith("vz "))
    v_in, v_out = (float(v) for v in line.split()[1:])
    t = steps * plan["dt"]
    assert v_out == pytest.approx(-plan["gravity"] * t, rel=1e-6)
    assert v_in == pytest.approx(-(plan["gravity"] + crammer["acceleration"]) * t, rel=1e-6)
