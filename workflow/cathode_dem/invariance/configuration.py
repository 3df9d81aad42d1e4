"""What the check runs: the die, the protocol (plug, relaxation, stroke), the piston's
speed (the case-C screw flight-tip speed) and a preset's simulated materials and numerics."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from cathode_dem.cases.table import read_cases
from cathode_dem.simulate import materials, runplan


@dataclass(frozen=True)
class Die:
    """The walls (m): barrel tube, cone converging to the outlet, filament tube."""

    barrel_diameter: float = 100e-6
    cone_height: float = 50e-6
    outlet_diameter: float = 60e-6
    filament_length: float = 120e-6
    #: Facets around every tube (the rings of barrel, cone and filament coincide).
    segments_around: int = 48

    @property
    def r_barrel(self) -> float:
        return 0.5 * self.barrel_diameter

    @property
    def r_outlet(self) -> float:
        return 0.5 * self.outlet_diameter

    @property
    def barrel_area(self) -> float:
        return math.pi * self.r_barrel**2

    @property
    def cone_volume(self) -> float:
        a, b = self.r_outlet, self.r_barrel
        return math.pi * self.cone_height / 3.0 * (a * a + a * b + b * b)

    @property
    def half_angle_deg(self) -> float:
        return math.degrees(math.atan((self.r_barrel - self.r_outlet) / self.cone_height))

    def radius_at(self, z: np.ndarray) -> np.ndarray:
        """Wall radius at height z (filament, cone, barrel)."""
        z = np.asarray(z, dtype=float)
        cone = self.r_outlet + (self.r_barrel - self.r_outlet) * z / self.cone_height
        return np.where(
            z <= 0.0, self.r_outlet, np.where(z >= self.cone_height, self.r_barrel, cone)
        )


@dataclass(frozen=True)
class Protocol:
    """What is run: the die, the plug, the relaxation and the piston stroke (SI)."""

    mode: str
    die: Die
    #: Height of the compacted plug above the cone top (the piston's start).
    plug_height: float
    #: Piston stroke.
    travel: float
    #: Insertion volume fraction of the loose plug (``insert/pack volumefraction_region``).
    insert_volume_fraction: float = 0.3
    #: Mean solid fraction of the compacted plug in barrel and cone; None: config's
    #: ``feed.packing_fraction`` (the packed plug the screws convey).
    packing_fraction: float | None = None
    #: Whose materials compact the plug (one preparation shared by both runs): the
    #: study's, so the plug starts at rest in the study's material.
    prepare_preset: str = "paper"
    #: Compaction at this multiple of the stroke speed (preparation only).
    compaction_speed_factor: float = 10.0
    #: After the compaction, the piston backs off by this much: the plug's elastic
    #: rebound, so little stress is left on the lid that closes the die exit.
    unload: float = 1e-6
    #: Rest after the unloading, piston stopped (s).
    hold_time: float = 2.0e-4
    #: Relaxation before the stroke, piston at rest (s): the same physical time at
    #: both reductions, a few thousand steps at the study's.
    relax_time: float = 1.0e-4
    #: Clearance between the loose plug's top and the piston at insertion.
    piston_gap: float = 1e-6
    #: The barrel tube reaches this far above the piston's start.
    barrel_above_piston: float = 2e-6
    #: Radial gap between the piston disc and the barrel (below a BC radius).
    piston_clearance: float = 0.5e-6
    thermo_points: int = 40
    #: A run is launched in segments of this many thermo rows, each from the restart of
    #: the one before: a killed run loses at most one (a tenth of the full protocol's).
    segment_rows: int = 4
    dump_points: int = 10
    monte_carlo_points: int = 200_000
    rdf_reference_points: int = 40_000

    def insertion_height(self) -> float:
        """Loose plug height above the cone that compacts to ``plug_height`` (+5 %)."""
        if self.packing_fraction is None:
            raise ValueError("packing_fraction is not resolved (run_check takes it from config)")
        ratio = self.packing_fraction / self.insert_volume_fraction
        d = self.die
        return 1.05 * (ratio * self.plug_height + (ratio - 1.0) * d.cone_volume / d.barrel_area)


FULL = Protocol(mode="full", die=Die(), plug_height=72e-6, travel=60e-6)
QUICK = Protocol(
    mode="quick",
    die=Die(barrel_diameter=70e-6, cone_height=13.74e-6, filament_length=40e-6),
    plug_height=30e-6,
    travel=18e-6,
    relax_time=5e-5,
    monte_carlo_points=100_000,
    rdf_reference_points=20_000,
)
#: The test suite's: the quick protocol's die with a shorter plug and stroke, so that the
#: whole comparison (two seeds, both cohesion sets, both reductions) runs in minutes.
TEST = replace(
    QUICK,
    mode="test",
    plug_height=22e-6,
    travel=10e-6,
    relax_time=3e-5,
    thermo_points=20,
    dump_points=2,
    monte_carlo_points=50_000,
    rdf_reference_points=10_000,
)
PROTOCOLS = {"full": FULL, "quick": QUICK, "test": TEST}


def resolved_protocol(name: str, config: dict, stroke_fraction: float = 1.0) -> Protocol:
    """Protocol ``name`` with its packing fraction from ``config`` (``feed.packing_fraction``)
    and its stroke (``travel``) multiplied by ``stroke_fraction``."""
    if name not in PROTOCOLS:
        raise ValueError(f"invariance protocol {name!r}: one of {', '.join(PROTOCOLS)}")
    if not 0.0 < stroke_fraction <= 1.0:
        raise ValueError(f"stroke fraction {stroke_fraction}: must be in (0, 1]")
    protocol = PROTOCOLS[name]
    return replace(
        protocol,
        packing_fraction=float(config["feed"]["packing_fraction"]),
        travel=protocol.travel * stroke_fraction,
    )


#: The run at the study's own reduction (the paper preset), the check's reference.
STUDY_REDUCTION = "paper"


def reduction_name(divisor: float) -> str:
    """A candidate reduction as a path part: ``D`` and its stiffness divisor (``D1e6``)."""
    text = f"{float(divisor):.6g}".replace("e+0", "e").replace("e+", "e")
    return f"D{text}"


def reduction_divisor(name: str) -> float | None:
    """The stiffness divisor of a candidate reduction name; None for the study's (``paper``)."""
    if name == STUDY_REDUCTION:
        return None
    if not name.startswith("D"):
        raise ValueError(f"reduction {name!r}: {STUDY_REDUCTION!r} or D<divisor> (D1e6)")
    try:
        return float(name[1:])
    except ValueError:
        raise ValueError(f"reduction {name!r}: {STUDY_REDUCTION!r} or D<divisor> (D1e6)") from None


def drive_name(case: str, travel: float) -> str:
    """A piston drive as a path part: the case whose tip speed pushes, and the stroke (um)."""
    return f"{case}_{round(travel * 1e6, 6):g}um"


def parse_drive(name: str) -> tuple[str, float]:
    """``(case, travel in m)`` of a drive name (``C_60um``)."""
    case, _, stroke = name.partition("_")
    if not case or not stroke.endswith("um"):
        raise ValueError(f"drive {name!r}: <case>_<stroke>um, e.g. C_60um")
    return case, float(stroke[:-2]) / 1e6


def case_row(root: Path, config: dict, case: str) -> dict:
    """The row of ``case`` in the case table config names (read and checked)."""
    path = Path(root) / config["cases"]
    for row in read_cases(path, config):
        if row["case"] == case:
            return row
    raise ValueError(f"{path}: no case {case!r}")


def case_rpm(root: Path, config: dict, case: str = "C") -> float:
    """Screw speed of ``case`` from the case table config names (read and checked)."""
    return case_row(root, config, case)["rpm"]


def tip_diameter_from_config(root: Path, config: dict) -> tuple[float, str]:
    """Flight-tip diameter where the modelled screws end, as rule geometry scales it
    (``screw_tip_diameter_cut`` of the dimension model), and where it comes from."""
    from cathode_dem import budget  # the dimension model without files; imports runplan

    scaled = budget.dimension_model(config, root)["scaled"]
    return scaled["screw_tip_diameter_cut"], (
        f"screw_tip_diameter_cut of {config['geometry']['lab_parameters']} scaled to "
        f"outlet_diameter {config['geometry']['outlet_diameter']:g} m"
    )


def piston_speed(
    root: Path, config: dict, case: str = "C", tip_diameter: float | None = None
) -> dict:
    """The screw flight-tip speed ``pi n D`` of ``case`` (m/s), with its inputs."""
    rpm = case_rpm(root, config, case)
    if tip_diameter is None:
        tip_diameter, source = tip_diameter_from_config(root, config)
    else:
        source = "given"
    return {
        "value": runplan.times_revolutions_per_second(math.pi, rpm) * tip_diameter,
        "case": case,
        "rpm": rpm,
        "tip_diameter": tip_diameter,
        "tip_diameter_source": source,
    }


def run_settings(config: dict, cohesion: str, preset: str) -> dict:
    """A preset's simulated materials (``materials.simulated_materials``), time step, numerics."""
    formulation = materials.config_formulation(config)
    sim = materials.config_materials(config, cohesion)
    dt, t_rayleigh, limiting = materials.time_step(sim, config["simulation"]["rayleigh_fraction"])
    f_am, f_bc = formulation.number_fractions(sim.diameter["AM"], sim.diameter["BC"])
    contact = config["contact"]
    return {
        "preset": preset,
        "cohesion": cohesion,
        "reductions": {k: v for k, v in config["reductions"].items() if k != "notes"},
        "formulation": asdict(formulation),
        "number_fractions": {"AM": f_am, "BC": f_bc},
        "materials": {
            "diameter": sim.diameter,
            "density": sim.density,
            "youngs_modulus": dict(sim.youngs_modulus),
            "poisson_ratio": dict(sim.poisson_ratio),
            "restitution": contact["restitution"],
            "friction": contact["friction"],
            "rolling_friction": contact["rolling_friction"],
            "cohesion_energy_density": materials.pair_keyed(sim.cohesion_energy_density),
        },
        "e_star": {
            f"{a}-{b}": sim.e_star(a, b)
            for a, b in (("AM", "AM"), ("AM", "BC"), ("BC", "BC"), ("AM", "wall"), ("BC", "wall"))
        },
        "gravity": sim.gravity,
        "cohesion_scale": sim.cohesion_scale,
        "dt": dt,
        "rayleigh_time": t_rayleigh,
        "rayleigh_fraction": config["simulation"]["rayleigh_fraction"],
        "rayleigh_limiting_type": limiting,
        "soft_particles": runplan.needs_soft_particles(sim),
        "neighbor_skin": runplan.neighbor_skin(config["simulation"], sim),
    }
