"""Formulation conversion, reduced materials and the Rayleigh time step."""

import math

import pytest
from cathode_dem import materials as mat


def test_formulation_matches_the_study_table(default_config):
    f = mat.formulation_from_components(
        default_config["formulation"]["components"], default_config["formulation"]["am_components"]
    )
    # MODEL.md: volume fractions 0.35 (LFP) and 0.58 + 0.07 (PP + carbon); BC ~1.01 g/cm3
    assert f.am_volume_fraction == pytest.approx(0.35, abs=0.005)
    assert f.bc_volume_fraction == pytest.approx(0.65, abs=0.005)
    assert f.am_mass_fraction == pytest.approx(0.65)
    assert f.bc_density == pytest.approx(1006.0, rel=2e-3)


def test_volume_to_mass_conversion_round_trips():
    m_am, m_bc = mat.mass_fractions_from_volume(0.35, 3510.0, 1006.0)
    assert m_am + m_bc == pytest.approx(1.0)
    # back to volume: the insertion weights reproduce the 0.35 : 0.65 volume ratio
    v_am, v_bc = m_am / 3510.0, m_bc / 1006.0
    assert v_am / (v_am + v_bc) == pytest.approx(0.35)
    # mass-based weights differ strongly from the volume ratio: a naive use would be wrong
    assert m_am == pytest.approx(0.6526, abs=1e-3)


def test_number_fractions_realise_volume_fractions():
    f = mat.Formulation(0.35, 0.65, 0.65, 0.35, 3510.0, 1006.0)
    n_am, n_bc = f.number_fractions(10e-6, 5e-6)
    v_am = n_am * 10e-6**3
    v_bc = n_bc * 5e-6**3
    assert v_am / (v_am + v_bc) == pytest.approx(0.35)
    assert n_bc / n_am == pytest.approx(0.65 / 0.35 * 8)


def test_rayleigh_time_of_the_notes_example():
    # LIGGGHTS-NOTES: AM with E = 125 GPa / 1000, nu 0.25, rho 3510, R 5 um -> ~1.5e-7 s
    t = mat.rayleigh_time(5e-6, 3510.0, 125e9 / 1000, 0.25)
    assert t == pytest.approx(1.43e-7, rel=0.02)


def test_reductions_apply_to_every_material_and_keep_cohesion_number(default_config):
    f = mat.formulation_from_components(
        default_config["formulation"]["components"], default_config["formulation"]["am_components"]
    )
    cohesion = default_config["cohesion"]["low"]
    study = mat.simulated_materials(
        default_config["materials"], f, cohesion, {"stiffness_divisor": 1000, "density_factor": 1}
    )
    reduced = mat.simulated_materials(
        default_config["materials"], f, cohesion, {"stiffness_divisor": 1e5, "density_factor": 4}
    )
    for k in ("AM", "BC", "wall"):
        assert reduced.youngs_modulus[k] == pytest.approx(study.youngs_modulus[k] / 100)
    for k in ("AM", "BC"):
        assert reduced.density[k] == pytest.approx(4 * study.density[k])
    pair = ("BC", "BC")
    e = study.youngs_modulus["BC"]
    nu = study.poisson_ratio["BC"]
    co_study = study.cohesion_energy_density[pair] / mat.effective_modulus(e, nu, e, nu)
    e2 = reduced.youngs_modulus["BC"]
    co_reduced = reduced.cohesion_energy_density[pair] / mat.effective_modulus(e2, nu, e2, nu)
    assert co_reduced == pytest.approx(co_study)
    # time step: sqrt(rho / E) grows by sqrt(4 * 100) = 20
    dt_study = mat.time_step(study, 0.2)[0]
    dt_reduced = mat.time_step(reduced, 0.2)[0]
    assert dt_reduced / dt_study == pytest.approx(20.0)


def test_cohesion_overlap_balances_hertz_and_sjkr():
    ced, e_star, r_star = 1e4, 1e6, 2.5e-6
    ratio = mat.cohesion_overlap(ced, e_star)
    delta = ratio * r_star
    hertz = 4.0 / 3.0 * e_star * math.sqrt(r_star) * delta**1.5
    cohesion = ced * math.pi * r_star * delta
    assert hertz == pytest.approx(cohesion)
