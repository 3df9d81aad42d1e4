"""The dimensionless groups that decide the flow regime, per contact pair and per case.

Every reduction that makes a run affordable moves some of them; ``reduction_report``
records them in each plan (and so in run.json); ``group_table`` compares presets
with the physical system (docs/model.md; ``python -m cathode_dem.simulate.group_table``).
"""

from __future__ import annotations

import math

from cathode_dem.simulate import materials

#: The physical system, for comparison: unreduced moduli, density and gravity, and the
#: SJKR pull-off force of the study's contacts (CED scaled with exponent 2/3).
PHYSICAL_REDUCTIONS = {
    "stiffness_divisor": 1.0,
    "density_factor": 1.0,
    "gravity_factor": 1.0,
    "cohesion_exponent": 2.0 / 3.0,
    "stiffness_contrast_cap": None,
}
GROUP_PAIRS = (("AM", "AM"), ("AM", "BC"), ("BC", "BC"), ("BC", "wall"))


def pair_groups(
    sim,
    a: str,
    b: str,
    tip_speed: float,
    feed_speed: float,
    shear_rate: float,
    packing_stress: tuple[float, float, float] | None = None,
) -> dict:
    """Dimensionless groups of one contact pair (wall: a flat of infinite radius and mass).

    Weight, density and size are those of the lighter partner, the one cohesion must
    hold; the velocity scale is the flight-tip speed of the modelled screws.
    ``packing_stress`` (pressure, solid fraction, coordination number), where a crammer
    presses the feed, gives the overlap of a contact carrying the packing's mean force.
    """
    r = {k: sim.radius[k] for k in (a, b) if k != "wall"}
    light = min(r, key=lambda k: materials.sphere_mass(sim.density[k], r[k]))
    rho, radius = sim.density[light], r[light]
    r_star = materials.reduced_radius(r[a], r[b]) if b != "wall" else r[a]
    es = sim.e_star(a, b)
    ced = sim.cohesion_energy_density.get((a, b), 0.0)
    weight = materials.sphere_mass(rho, radius) * sim.gravity
    pull_off = materials.pull_off_force(ced, es, r_star)
    d = 2.0 * radius
    cohesive_pressure = pull_off / d**2
    return {
        "cohesion_number_ced_over_estar": ced / es,
        "cohesive_overlap_over_radius": materials.cohesion_overlap(ced, es),
        "pull_off_force": pull_off,
        "bond_number_pull_off_over_weight": pull_off / weight if weight > 0 else None,
        "gravity_overlap_rho_g_d_over_estar": rho * sim.gravity * d / es,
        "inertial_over_cohesive_stress_rho_v2_over_ced": rho * tip_speed**2 / ced if ced else None,
        "inertial_stress_over_estar": rho * tip_speed**2 / es,
        "inertial_number_cohesive": shear_rate * d * math.sqrt(rho / cohesive_pressure)
        if pull_off > 0
        else None,
        "impact_overlap_over_radius_at_tip_speed": materials.impact_overlap(
            rho, radius, es, tip_speed
        ),
        "impact_overlap_over_radius_at_feed_speed": materials.impact_overlap(
            rho, radius, es, feed_speed
        ),
        "crammer_overlap_over_radius": None
        if packing_stress is None
        else materials.hertz_overlap(
            materials.rumpf_contact_force(*packing_stress, 2.0 * radius), es, r_star
        ),
    }


def reduction_report(
    config: dict,
    sim,
    geometry: dict,
    omega: float,
    feed_speed: float,
    crammer_pressure: float | None = None,
) -> dict:
    """What this preset reduced against the physical system, and the groups that govern the flow.

    The velocity scale is the flight-tip speed at the cut (widest modelled) end of the
    screws, the shear rate that speed over the channel depth there. The pull-off force
    is the cohesion scale (Bond number, cohesive inertial number with the cohesive
    pressure F / d^2). ``omega`` is the screws' angular speed (rad/s);
    ``crammer_pressure`` (Pa) the crammer's on a full feed layer, at the feed's packing
    and the cohesion criterion's coordination number. Measured overlaps are added by
    the run.
    """
    phys = config["materials"]
    scaled = geometry["scaled"]
    tip_radius = 0.5 * scaled["screw_tip_diameter_cut"]
    tip_speed = omega * tip_radius
    shear_rate = tip_speed / max(scaled["channel_depth_cut"], 1e-12)
    packing_stress = (
        None
        if crammer_pressure is None
        else (
            crammer_pressure,
            config["feed"]["packing_fraction"],
            config["cohesion_criterion"]["coordination_number"],
        )
    )
    groups = {
        f"{a}-{b}": pair_groups(sim, a, b, tip_speed, feed_speed, shear_rate, packing_stress)
        for a, b in GROUP_PAIRS
    }
    return {
        "stiffness_divisor": sim.stiffness_divisor,
        "study_stiffness_divisor": materials.STUDY_STIFFNESS_DIVISOR,
        "stiffness_contrast_cap": sim.stiffness_contrast_cap,
        "density_factor": sim.density_factor,
        "gravity_factor": sim.gravity_factor,
        "cohesion_exponent": sim.cohesion_exponent,
        "cohesion_scale": sim.cohesion_scale,
        "youngs_modulus_physical": {k: phys[k]["youngs_modulus"] for k in ("AM", "BC", "wall")},
        "youngs_modulus_simulated": dict(sim.youngs_modulus),
        # inputs a reduction replaced beyond its stated rule (the contrast cap), and by how much
        "overridden_inputs": [dict(o) for o in sim.overridden_inputs],
        "gravity_simulated": sim.gravity,
        "keep_length_fraction": geometry.get("keep_length_fraction", 1.0),
        "outlet_diameter": geometry["outlet_diameter"],
        "max_revolutions": config["simulation"]["max_revolutions"],
        "tip_speed": tip_speed,
        "feed_speed": feed_speed,
        "shear_rate": shear_rate,
        "froude_number_at_screw_tip": omega**2 * tip_radius / sim.gravity if sim.gravity else None,
        "dimensionless_groups": groups,
        "notes": config["reductions"].get("notes", ""),
    }
