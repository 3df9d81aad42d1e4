"""The physical criterion the cohesion (CED) sets are set by, and its check.

The study chose its CED "to achieve a dense suspension flow". Here that is one
requirement on one paste, never on a comparison of cases: the extrudate carries
its own weight as it leaves the die. Rumpf's tensile strength of a packing of
spheres of diameter d, solid fraction phi and coordination Z held by a pull-off
force F is ``phi Z F / (pi d^2)``; the weight stress at the die exit of a filament
hanging a length L below it is ``phi rho_s g L`` (rho_s the particles' mean
density). Their ratio, ``Z F / (pi d^2 rho_s g L)``, does not depend on phi.
Every set must reach ``safety_factor`` times the weight with its BC-BC contacts
(BC is the continuous phase) at the study's stiffness and gravity, and keep every
resting overlap below ``max_resting_overlap_over_radius``. Values in config
(``cohesion_criterion``) carry their reasoning; ``python -m
cathode_dem.simulate.cohesion_criterion`` prints each set's margins and the
smallest BC-BC CED that meets the criterion.
"""

from __future__ import annotations

import sys
from pathlib import Path

from cathode_dem.simulate import materials
from cathode_dem.vocabulary import PARTICLE_TYPES


class CohesionCriterionError(ValueError):
    """A cohesion set misses the criterion; the message names the key and the margin."""


def _study_pair(config: dict, a: str, b: str) -> tuple[float, float]:
    """(E*, R*) of the pair (a, b) at the study's stiffness (moduli / 1000, no cap)."""
    mats = config["materials"]
    divisor = materials.STUDY_STIFFNESS_DIVISOR
    e_star = materials.effective_modulus(
        mats[a]["youngs_modulus"] / divisor,
        mats[a]["poisson_ratio"],
        mats[b]["youngs_modulus"] / divisor,
        mats[b]["poisson_ratio"],
    )
    radius = {k: mats[k]["diameter"] / 2.0 for k in PARTICLE_TYPES}
    r_star = (
        materials.reduced_radius(radius[a], radius[b])
        if b in PARTICLE_TYPES
        else radius[a]  # a sphere on a plane wall
    )
    return e_star, r_star


def particle_density(config: dict) -> float:
    """Mean density of the particles (kg/m3): the formulation's volume-weighted mean."""
    f = materials.config_formulation(config)
    return f.am_volume_fraction * f.am_density + f.bc_volume_fraction * f.bc_density


def strength_over_weight(config: dict, ced_bc_bc: float) -> float:
    """Rumpf's tensile strength of the paste over the hanging filament's weight stress."""
    crit = config["cohesion_criterion"]
    e_star, r_star = _study_pair(config, "BC", "BC")
    pull_off = materials.pull_off_force(ced_bc_bc, e_star, r_star)
    strength = materials.rumpf_strength(
        1.0, crit["coordination_number"], pull_off, config["materials"]["BC"]["diameter"]
    )
    weight = particle_density(config) * config["simulation"]["gravity"] * crit["hanging_length"]
    return strength / weight


def required_ced(config: dict) -> float:
    """The smallest BC-BC CED (J/m3, study stiffness) whose strength is safety_factor x weight."""
    ratio_at_one = strength_over_weight(config, 1.0)  # the ratio grows as CED^3
    return (config["cohesion_criterion"]["safety_factor"] / ratio_at_one) ** (1.0 / 3.0)


def set_margins(config: dict, name: str) -> dict:
    """Strength over weight and every pair's resting overlap over R* of one CED set."""
    ced = materials.pair_map(config["cohesion"][name])
    overlaps = {}
    for key, value in config["cohesion"][name].items():
        a, b = sorted(key.split("-"), key=lambda t: t not in PARTICLE_TYPES)
        if value > 0:
            e_star, _ = _study_pair(config, a, b)  # a particle first, a wall second
            overlaps[key] = materials.cohesion_overlap(value, e_star)
    return {
        "strength_over_weight": strength_over_weight(config, ced.get(("BC", "BC"), 0.0)),
        "resting_overlap_over_radius": overlaps,
    }


def check(config: dict) -> None:
    """Refuse, in one line naming the key, a CED set that misses the criterion."""
    crit = config["cohesion_criterion"]
    k, limit = crit["safety_factor"], crit["max_resting_overlap_over_radius"]
    for name in config["cohesion"]:
        margins = set_margins(config, name)
        ratio = margins["strength_over_weight"]
        if ratio < k * (1.0 - 1e-9):
            raise CohesionCriterionError(
                f"cohesion.{name}.BC-BC = {config['cohesion'][name].get('BC-BC', 0.0):.4g} J/m3: "
                f"Rumpf's tensile strength of the paste is {ratio:.3g} times the weight stress of "
                f"the hanging filament; cohesion_criterion.safety_factor asks for {k:g} "
                f"(at least {required_ced(config):.4g} J/m3)"
            )
        for pair, overlap in margins["resting_overlap_over_radius"].items():
            if overlap >= limit:
                raise CohesionCriterionError(
                    f"cohesion.{name}.{pair} = {config['cohesion'][name][pair]:.4g} J/m3: "
                    f"its resting overlap at the study's stiffness is {overlap:.3g} R*; "
                    f"cohesion_criterion.max_resting_overlap_over_radius allows below {limit:g}"
                )


def report(config: dict) -> str:
    """Each set's margins and the criterion's smallest BC-BC CED, as plain lines."""
    crit = config["cohesion_criterion"]
    lines = [
        f"criterion: Rumpf strength >= {crit['safety_factor']:g} x the weight stress of a "
        f"filament hanging {crit['hanging_length'] * 1e6:g} um (Z = "
        f"{crit['coordination_number']:g}); smallest BC-BC CED {required_ced(config):.4g} J/m3"
    ]
    for name in config["cohesion"]:
        m = set_margins(config, name)
        overlaps = ", ".join(f"{p} {v:.3g}" for p, v in m["resting_overlap_over_radius"].items())
        lines.append(
            f"{name}: strength / weight {m['strength_over_weight']:.3g}; "
            f"resting overlap / R* {overlaps}"
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # a report for docs/model.md; arguments: preset overlays
    import yaml

    from cathode_dem.config import ROOT, deep_merge

    cfg: dict = {}
    for path in [ROOT / "config" / "config.yaml", *(Path(p) for p in sys.argv[1:])]:
        cfg = deep_merge(cfg, yaml.safe_load(Path(path).read_text()))
    sys.stdout.write(report(cfg))
