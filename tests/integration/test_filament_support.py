"""The belt (``simulation.filament_support: belt``) in real LIGGGHTS: inside the filament
tube a particle's weight is carried, above the die exit it still falls."""

import pytest
from cathode_dem.simulate import deck, runplan

from tests.integration.conftest import two_free_particles

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def test_a_particle_in_the_tube_keeps_its_height_and_one_above_falls(
    default_config, plan_geometry, tmp_path
):
    default_config["simulation"]["filament_support"] = "belt"
    case = {"case": "C", "feeding": "side_by_side", "cohesion": "low", "rpm": 500}
    plan = runplan.build_plan(default_config, case, plan_geometry)
    cyl = plan["filament_support"]["cylinder"]
    x, y = cyl["x"], cyl["y"]
    z_tube, z_die = 0.5 * (cyl["zlo"] + cyl["zhi"]), cyl["zhi"] + 2 * cyl["radius"]
    r = 4 * cyl["radius"]
    steps = 20000
    domain = [x - r, x + r, y - r, y + r, cyl["zlo"] - r, z_die + r]
    # an AM particle in the tube, a BC particle (other mass) above the die exit
    tube, die = two_free_particles(
        tmp_path,
        plan,
        domain,
        [(x, y, z_tube), (x, y, z_die)],
        deck.filament_support_lines(plan["filament_support"]),
        steps,
        "z",
    )
    t = steps * plan["dt"]
    fall = 0.5 * plan["gravity"] * t**2
    assert tube == pytest.approx(z_tube, abs=1e-6 * fall)
    assert z_die - die == pytest.approx(fall, rel=1e-3)
