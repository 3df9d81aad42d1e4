"""Formulation conversion, reduced materials and the Rayleigh time step."""

import logging
import math

import numpy as np
import pytest
from cathode_dem.simulate import materials


def test_formulation_matches_the_study_table(default_config):
    f = materials.config_formulation(default_config)
    # docs/model.md, "Materials and formulation": AM volume fraction 0.347, BC 1006 kg/m3
    assert f.am_volume_fraction == pytest.approx(0.347, abs=5e-4)
    assert f.bc_volume_fraction == pytest.approx(1 - 0.347, abs=5e-4)
    assert f.am_mass_fraction == pytest.approx(0.65)
    assert f.bc_density == pytest.approx(1006.0, rel=2e-3)


def test_config_materials_take_the_named_cohesion_set_and_the_reductions(default_config):
    """Each set's CED reaches the pairs, scaled from the study's stiffness by the divisor."""
    scale = materials.STUDY_STIFFNESS_DIVISOR / default_config["reductions"]["stiffness_divisor"]
    scale **= default_config["reductions"].get("cohesion_exponent", 1.0)
    for name, ced in default_config["cohesion"].items():
        sim = materials.config_materials(default_config, name)
        for pair, value in materials.pair_map(ced).items():
            assert sim.cohesion_energy_density[pair] == pytest.approx(value * scale)
        assert sim.density["AM"] == pytest.approx(
            materials.config_formulation(default_config).am_density
            * default_config["reductions"]["density_factor"]
        )
    low = materials.config_materials(default_config, "low").cohesion_energy_density
    high = materials.config_materials(default_config, "high").cohesion_energy_density
    assert high[("BC", "BC")] > low[("BC", "BC")]
    with pytest.raises(KeyError):
        materials.config_materials(default_config, "medium")


def test_number_fractions_realise_volume_fractions():
    f = materials.Formulation(0.35, 0.65, 0.65, 0.35, 3510.0, 1006.0)
    n_am, n_bc = f.number_fractions(10e-6, 5e-6)
    v_am = n_am * 10e-6**3
    v_bc = n_bc * 5e-6**3
    assert v_am / (v_am + v_bc) == pytest.approx(0.35)
    assert n_bc / n_am == pytest.approx(0.65 / 0.35 * 8)


def test_rayleigh_time_of_the_study_am_particle(default_config):
    """docs/model.md, "Time step and reductions": pi R sqrt(rho / G) / (0.1631 nu + 0.8766)."""
    am = default_config["materials"]["AM"]
    density = default_config["formulation"]["components"]["LFP"]["density"]
    youngs = am["youngs_modulus"] / materials.STUDY_STIFFNESS_DIVISOR
    nu, radius = am["poisson_ratio"], am["diameter"] / 2
    shear = youngs / (2 * (1 + nu))
    expected = math.pi * radius * math.sqrt(density / shear) / (0.1631 * nu + 0.8766)
    assert materials.rayleigh_time(radius, density, youngs, nu) == pytest.approx(
        expected, rel=1e-12
    )
    assert expected == pytest.approx(1.43e-7, rel=0.01)  # E = 125 GPa / 1000, R = 5 um


def test_reductions_apply_to_every_material_and_keep_cohesion_number(
    reduced_materials, default_config
):
    study = reduced_materials()
    reduced = reduced_materials(stiffness_divisor=1e5, density_factor=4, gravity_factor=0.5)
    for k in ("AM", "BC", "wall"):
        assert reduced.youngs_modulus[k] == pytest.approx(study.youngs_modulus[k] / 100)
    for k in ("AM", "BC"):
        assert reduced.density[k] == pytest.approx(4 * study.density[k])
    assert reduced.gravity == pytest.approx(default_config["simulation"]["gravity"] / 2)
    pair = ("BC", "BC")
    co_study = study.cohesion_energy_density[pair] / study.e_star("BC", "BC")
    co_reduced = reduced.cohesion_energy_density[pair] / reduced.e_star("BC", "BC")
    assert co_reduced == pytest.approx(co_study)
    # time step: sqrt(rho / E) grows by sqrt(4 * 100) = 20
    fraction = default_config["simulation"]["rayleigh_fraction"]
    dt_study = materials.time_step(study, fraction)[0]
    dt_reduced = materials.time_step(reduced, fraction)[0]
    assert dt_reduced / dt_study == pytest.approx(20.0)


def test_cohesion_exponent_two_thirds_keeps_the_pull_off_force(reduced_materials):
    study = reduced_materials()
    reduced = reduced_materials(stiffness_divisor=1e5, cohesion_exponent=2 / 3)
    r_star = 0.25 * study.diameter["BC"]

    def force(sim):
        return materials.pull_off_force(
            sim.cohesion_energy_density[("BC", "BC")], sim.e_star("BC", "BC"), r_star
        )

    assert force(reduced) == pytest.approx(force(study))
    assert materials.cohesion_overlap(
        reduced.cohesion_energy_density[("BC", "BC")], reduced.e_star("BC", "BC")
    ) == pytest.approx(
        100 ** (2 / 3)
        * materials.cohesion_overlap(
            study.cohesion_energy_density[("BC", "BC")], study.e_star("BC", "BC")
        )
    )


def test_stiffness_contrast_cap_limits_stiff_types_only(reduced_materials):
    capped = reduced_materials(stiffness_divisor=1e6, stiffness_contrast_cap=25)
    free = reduced_materials(stiffness_divisor=1e6)
    assert capped.youngs_modulus["BC"] == free.youngs_modulus["BC"]
    assert capped.youngs_modulus["AM"] == pytest.approx(25 * free.youngs_modulus["BC"])
    assert capped.youngs_modulus["wall"] == pytest.approx(25 * free.youngs_modulus["BC"])
    # AM is a near-rigid inclusion in both: the AM-BC contact modulus moves by under 5 %
    assert capped.e_star("AM", "BC") == pytest.approx(free.e_star("AM", "BC"), rel=0.05)
    assert materials.time_step(capped, 0.2)[0] > 3 * materials.time_step(free, 0.2)[0]


def _sjkr_area(r, ri, rj):
    """LIGGGHTS cohesion_model_sjkr.h: area of the circle where the two spheres intersect."""
    return -math.pi / 4 * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj)) / r**2


def _net_attraction(delta, ced, e_star, ri, rj):
    r_star = ri * rj / (ri + rj)
    hertz = 4.0 / 3.0 * e_star * math.sqrt(r_star) * delta**1.5
    return ced * _sjkr_area(ri + rj - delta, ri, rj) - hertz


def test_cohesion_overlap_balances_hertz_and_liggghts_sjkr():
    ced, e_star, ri, rj = 1e4, 1e6, 2.5e-6, 5e-6
    r_star = ri * rj / (ri + rj)
    delta = materials.cohesion_overlap(ced, e_star) * r_star
    assert abs(_net_attraction(delta, ced, e_star, ri, rj)) < 1e-3 * ced * _sjkr_area(
        ri + rj - delta, ri, rj
    )


def test_hertz_overlap_inverts_the_hertz_force():
    e_star, r_star, delta = 3e5, 1.25e-6, 0.07 * 1.25e-6
    force = 4.0 / 3.0 * e_star * math.sqrt(r_star) * delta**1.5
    assert materials.hertz_overlap(force, e_star, r_star) == pytest.approx(0.07)


def test_rumpf_contact_force_inverts_the_rumpf_strength():
    force = materials.rumpf_contact_force(2.0, 0.55, 3.0, 5e-6)
    assert materials.rumpf_strength(0.55, 3.0, force, 5e-6) == pytest.approx(2.0)


def test_pull_off_force_is_the_largest_net_attraction():
    ced, e_star, ri, rj = 5e3, 3e5, 2.5e-6, 2.5e-6
    r_star = ri * rj / (ri + rj)
    deltas = np.linspace(1e-6, 0.2, 20001) * r_star
    largest = max(_net_attraction(d, ced, e_star, ri, rj) for d in deltas)
    assert materials.pull_off_force(ced, e_star, r_star) == pytest.approx(largest, rel=1e-3)
    # SJKR cohesion at the resting overlap: CED 2 pi R*^2 (delta / R*)
    equilibrium = ced * 2.0 * math.pi * r_star**2 * materials.cohesion_overlap(ced, e_star)
    assert equilibrium > materials.pull_off_force(ced, e_star, r_star)


def test_contrast_cap_logs_and_lists_what_it_overrode(reduced_materials, caplog):
    with caplog.at_level(logging.INFO, logger="cathode_dem.simulate.materials"):
        capped = reduced_materials(stiffness_divisor=1e6, stiffness_contrast_cap=25)
    free = reduced_materials(stiffness_divisor=1e6)
    assert free.overridden_inputs == ()
    by_key = {o["key"]: o for o in capped.overridden_inputs}
    assert sorted(by_key) == ["materials.AM.youngs_modulus", "materials.wall.youngs_modulus"]
    am = by_key["materials.AM.youngs_modulus"]
    assert am["reduced"] == free.youngs_modulus["AM"]
    assert am["used"] == capped.youngs_modulus["AM"]
    assert am["factor"] == pytest.approx(capped.youngs_modulus["AM"] / free.youngs_modulus["AM"])
    logged = [r.getMessage() for r in caplog.records]
    assert len(logged) == 2
    assert logged[0].startswith("materials.AM.youngs_modulus = 1.25e+11 Pa"), logged
    assert "reductions.stiffness_contrast_cap = 25" in logged[0]
    assert f"(x {am['factor']:.3g})" in logged[0]


def test_a_cap_above_the_contrast_overrides_nothing(reduced_materials):
    """Paper has no cap; a cap the materials stay below changes and records nothing."""
    loose = reduced_materials(stiffness_divisor=1e6, stiffness_contrast_cap=1000)
    assert loose.overridden_inputs == ()
    assert loose.youngs_modulus == reduced_materials(stiffness_divisor=1e6).youngs_modulus


def test_rumpf_strength_loads_every_contact_of_a_cross_section():
    assert materials.rumpf_strength(0.5, 3.0, 1e-9, 5e-6) == pytest.approx(
        0.5 * 3.0 * 1e-9 / (math.pi * 25e-12)
    )
