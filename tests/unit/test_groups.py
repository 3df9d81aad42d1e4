"""Dimensionless groups: what each reduction law keeps and what it moves."""

import pytest
from cathode_dem.simulate import groups, materials

STATIC = (
    "cohesion_number_ced_over_estar",
    "cohesive_overlap_over_radius",
    "bond_number_pull_off_over_weight",
    "gravity_overlap_rho_g_d_over_estar",
)
INERTIAL = ("inertial_over_cohesive_stress_rho_v2_over_ced", "inertial_stress_over_estar")


def _groups(sim, pair=("BC", "BC")):
    return groups.pair_groups(sim, *pair, tip_speed=4e-3, feed_speed=0.02, shear_rate=100.0)


def test_cohesion_and_gravity_scaled_with_stiffness_keep_every_static_group(reduced_materials):
    study = _groups(reduced_materials())
    reduced = _groups(reduced_materials(stiffness_divisor=1e6, gravity_factor=1e-3))
    for key in STATIC:
        assert reduced[key] == pytest.approx(study[key], rel=1e-9), key
    # ... and inertia weighs 1000 times more against them (the cohesive inertial number 32x)
    for key in INERTIAL:
        assert reduced[key] == pytest.approx(1000 * study[key], rel=1e-9), key
    ratio = reduced["inertial_number_cohesive"] / study["inertial_number_cohesive"]
    assert ratio == pytest.approx(1000**0.5)


def test_pull_off_law_keeps_the_force_ratios_and_moves_the_overlap(reduced_materials):
    study = _groups(reduced_materials())
    reduced = _groups(reduced_materials(stiffness_divisor=1e6, cohesion_exponent=2 / 3))
    assert reduced["bond_number_pull_off_over_weight"] == pytest.approx(
        study["bond_number_pull_off_over_weight"]
    )
    assert reduced["inertial_number_cohesive"] == pytest.approx(study["inertial_number_cohesive"])
    growth = reduced["cohesive_overlap_over_radius"] / study["cohesive_overlap_over_radius"]
    assert growth == pytest.approx(1000 ** (2 / 3))


def test_bond_number_is_the_pull_off_force_over_the_lighter_weight(reduced_materials):
    sim = reduced_materials()
    g = _groups(sim, ("AM", "BC"))
    r_am, r_bc = sim.radius["AM"], sim.radius["BC"]
    force = materials.pull_off_force(
        sim.cohesion_energy_density[("AM", "BC")],
        sim.e_star("AM", "BC"),
        materials.reduced_radius(r_am, r_bc),
    )
    weight = materials.sphere_mass(sim.density["BC"], r_bc) * sim.gravity
    assert g["bond_number_pull_off_over_weight"] == pytest.approx(force / weight)
    # no cohesion between AM particles: no Bond number to speak of
    assert _groups(sim, ("AM", "AM"))["bond_number_pull_off_over_weight"] == 0.0


def test_a_crammer_at_a_multiple_of_the_strength_loads_each_contact_that_many_pull_offs(
    reduced_materials,
):
    """Rumpf's relation read both ways: a packing pressed at k times its tensile strength
    carries k pull-off forces per contact, so the overlap is the Hertz overlap at that force."""
    sim = reduced_materials(stiffness_divisor=1e6, gravity_factor=1e-3)
    assert _groups(sim)["crammer_overlap_over_radius"] is None
    packing, coordination, d = 0.55, 3.0, sim.diameter["BC"]
    pull_off = _groups(sim)["pull_off_force"]
    strength = materials.rumpf_strength(packing, coordination, pull_off, d)
    pressed = [
        groups.pair_groups(
            sim, "BC", "BC", 4e-3, 0.02, 100.0, (k * strength, packing, coordination)
        )["crammer_overlap_over_radius"]
        for k in (100.0, 800.0)
    ]
    r_star = sim.radius["BC"] / 2.0
    e_star = sim.e_star("BC", "BC")
    assert pressed[0] == pytest.approx(materials.hertz_overlap(100.0 * pull_off, e_star, r_star))
    assert pressed[1] / pressed[0] == pytest.approx(8.0 ** (2 / 3))
