"""The crammer (``feed.crammer_pressure_over_strength``) in real LIGGGHTS: a particle in
the feed layer falls at gravity plus the crammer's push, one below the cut plane at
gravity alone."""

import pytest
from cathode_dem.simulate import deck, runplan

from tests.integration.conftest import two_free_particles

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def test_particles_in_the_feed_layer_are_pushed_down(default_config, plan_geometry, tmp_path):
    default_config["feed"]["crammer_pressure_over_strength"] = 20.0
    case = {"case": "C", "feeding": "side_by_side", "cohesion": "low", "rpm": 500}
    plan = runplan.build_plan(default_config, case, plan_geometry)
    crammer = plan["feed_crammer"]
    zlo, zhi = crammer["block"][4:]
    d = plan["materials"]["diameter"]["AM"]
    steps = 200
    v_in, v_out = two_free_particles(
        tmp_path,
        plan,
        plan_geometry["box"],
        [(0.0, 0.0, 0.5 * (zlo + zhi)), (0.0, 0.0, zlo - 10 * d)],
        deck.crammer_lines(plan),
        steps,
        "vz",
    )
    t = steps * plan["dt"]
    assert v_out == pytest.approx(-plan["gravity"] * t, rel=1e-6)
    assert v_in == pytest.approx(-(plan["gravity"] + crammer["acceleration"]) * t, rel=1e-6)
