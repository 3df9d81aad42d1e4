"""Invariance check: does a preset's reduction keep the study's material?

One small reference configuration, confined and driven the way the screws drive
the paste, is run at the study's reduction (the paper preset) and at another
preset's (the default), with the project's contact model and config values: a
cohesive AM/BC plug in a vertical barrel tube is pushed by a flat piston at the
screw flight-tip speed through a converging cone (the die) into the filament
tube, open at its far end. The metrics of the last state are those the study
reports, in the filament section (porosity, BC-BC coordination number, AM-AM RDF
first-peak height), the study's "dense suspension flow" criterion (BC particles
without contact, solid fractions) and the measured overlaps; ``compare`` gives
the relative differences and whether they are within ``TOLERANCE``.

Stages (one LIGGGHTS process each; SI units, z up):

1. *insertion*: the premixed plug (number fractions from the formulation) is
   inserted loose (``insert/pack``, volume fraction ~0.3) in a tall barrel and the
   cone, the die exit closed by a lid;
2. *compaction*: the piston pushes the loose plug down (at ``compaction_speed_factor``
   times the tip speed) until its mean solid fraction in barrel and cone is the
   packed-plug fraction of config (``feed.packing_fraction``, 0.55), backs off by
   ``unload`` (the plug's elastic rebound, so little stress is left on the lid) and
   rests (``hold_time``). This stage runs once, with ``prepare_preset``'s materials
   (the study's): both runs start from the same particles at the same positions, a
   plug at rest in the study's material;
3. per preset: the plug is read in (``read_data``), the lid is gone and the
   filament tube is open; a short relaxation with the piston at rest (the same
   physical time for both, a few thousand steps at the study's reduction), then
   the stroke of ``travel`` at the tip speed. Both presets see the same physical
   times, so the default's longer time step means proportionally fewer steps.

Geometry: the filament tube spans ``-filament_length <= z <= 0`` (z = 0 is the die
exit), the cone ``0 <= z <= cone_height``, the barrel tube above it.
"""

from __future__ import annotations

import csv
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from cathode_dem.config import deep_merge, preset_configs
from cathode_dem.geometry.lab import load_lab_parameters
from cathode_dem.geometry.meshcheck import Mesh, check_mesh
from cathode_dem.geometry.stl import stl_text
from cathode_dem.io import write_json, write_text
from cathode_dem.properties.contacts import contact_pairs, coordination_numbers, partial_rdfs
from cathode_dem.section.filament import extract_section
from cathode_dem.simulate import liggghts_log, materials, runplan
from cathode_dem.simulate.deck import PAIR_STYLE, deck_number, physics_lines
from cathode_dem.simulate.snapshots import read_dump
from cathode_dem.vocabulary import ATOM_TYPES

#: The metrics whose agreement decides the check, and the tolerance (relative).
DECIDING_METRICS = ("porosity", "bc_bc_coordination", "am_am_rdf_peak")
TOLERANCE = 0.10
#: The study's "dense suspension flow": (almost) every BC particle touches another,
#: and the paste is dense in the die and in the filament.
MAX_BC_WITHOUT_CONTACT = 0.05
MIN_SOLID_FRACTION = 0.5
#: Gap accepted as a contact, as a fraction of r_i + r_j (config properties.contact_tolerance).
CONTACT_TOLERANCE = 0.02
#: Tip diameter when the lab geometry cannot be read (m).
FALLBACK_TIP_DIAMETER = 177e-6
#: LIGGGHTS seeds (primes > 10000).
SEEDS = {"am": 15485863, "bc": 15485867, "dist": 32452843, "barrel": 49979687, "cone": 67867967}
AM_TYPE, BC_TYPE, WALL_TYPE = ATOM_TYPES["AM"], ATOM_TYPES["BC"], ATOM_TYPES["wall"]
#: LIGGGHTS rejects a mesh whose coordinates span less than 1e-4 (all components
#: together): the die exit sits at this height in LIGGGHTS's coordinates, and every
#: height handed to or read from LIGGGHTS is shifted by it.
Z_OFFSET = 1.0e-3
DUMP_COLUMNS = "id type x y z vx vy vz radius"

Progress = Callable[[str], None]


def _stderr(line: str) -> None:
    """Default progress sink: one line to stderr."""
    print(line, file=sys.stderr, flush=True)


# -- configuration ---------------------------------------------------------------------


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
PROTOCOLS = {"full": FULL, "quick": QUICK}


def case_rpm(root: Path, config: dict, case: str = "C") -> float:
    """Screw speed of ``case`` from the case table config names."""
    path = Path(root) / config["cases"]
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh, delimiter="\t"):
            if row["case"] == case:
                return float(row["rpm"])
    raise ValueError(f"{path}: no case {case!r}")


def tip_diameter_from_config(root: Path, config: dict) -> tuple[float, str]:
    """Flight-tip diameter where the modelled screws end (``screw_tip_diameter_cut``).

    The lab screws scaled to the configured outlet, the tip diameter interpolated
    linearly at ``keep_length_fraction`` of the screw length from the tip end, as
    ``geometry.build.build_geometry`` computes it. Falls back to ``FALLBACK_TIP_DIAMETER``.
    """
    geo = config.get("geometry", {})
    try:
        lab = load_lab_parameters(Path(root) / geo["lab_parameters"])
        scale = float(geo["outlet_diameter"]) / float(lab["outlet_diameter"])
        tip, feed = lab["screw_tip_diameter_tip"], lab["screw_tip_diameter_feed"]
        d = scale * (tip + (feed - tip) * float(geo["keep_length_fraction"]))
        return d, (
            f"{geo['lab_parameters']} scaled by {scale:.4g}, at keep_length_fraction "
            f"{geo['keep_length_fraction']}"
        )
    except (KeyError, OSError, ValueError, TypeError) as err:
        return FALLBACK_TIP_DIAMETER, f"fallback {FALLBACK_TIP_DIAMETER} m ({err})"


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
    formulation = materials.formulation_from_components(
        config["formulation"]["components"], config["formulation"]["am_components"]
    )
    sim = materials.simulated_materials(
        config["materials"],
        formulation,
        config["cohesion"][cohesion],
        config["reductions"],
        config["simulation"]["gravity"],
    )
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


# -- meshes ----------------------------------------------------------------------------


def _tube(z: np.ndarray, r: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Structured surface of revolution: rings at heights ``z`` with radii ``r``, normals inward."""
    phi = 2.0 * math.pi * np.arange(n) / n
    pts = np.stack(
        [
            (r[:, None] * np.cos(phi)[None]).ravel(),
            (r[:, None] * np.sin(phi)[None]).ravel(),
            np.repeat(z, n),
        ],
        axis=1,
    )
    faces = []
    for i in range(len(z) - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            c, e = (i + 1) * n + (j + 1) % n, (i + 1) * n + j
            if np.linalg.norm(pts[a] - pts[c]) <= np.linalg.norm(pts[b] - pts[e]):
                faces += [(a, b, c), (a, c, e)]
            else:
                faces += [(a, b, e), (b, c, e)]
    faces = np.array(faces, dtype=int)
    tri = pts[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    outward = np.einsum("ij,ij->i", normal[:, :2], tri.mean(axis=1)[:, :2]).sum() > 0
    return pts, faces[:, ::-1] if outward else faces


def _disc(radius: float, z: float, n: int, normal_up: bool) -> tuple[np.ndarray, np.ndarray]:
    """A flat disc: a fan of ``n`` triangles around its centre."""
    phi = 2.0 * math.pi * np.arange(n) / n
    ring = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.full(n, z)], axis=1)
    pts = np.vstack([[0.0, 0.0, z], ring])
    faces = np.array([(0, 1 + j, 1 + (j + 1) % n) for j in range(n)], dtype=int)
    return pts, faces if normal_up else faces[:, ::-1]


def _rings(length: float, spacing: float) -> int:
    """Rings of a tube of ``length`` so that the axial spacing is at most ``spacing``."""
    return max(2, math.ceil(length / spacing)) + 1


def die_meshes(
    die: Die, z_barrel_top: float, z_piston: float, piston_clearance: float, closed: bool
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Barrel (cone top to ``z_barrel_top``), cone, piston disc at ``z_piston``, and either
    the filament tube (``closed=False``) or a lid closing the die exit (``closed=True``)."""
    n = die.segments_around
    around = 2.0 * math.pi / n
    out = {}
    z = np.linspace(
        die.cone_height, z_barrel_top, _rings(z_barrel_top - die.cone_height, around * die.r_barrel)
    )
    out["barrel"] = _tube(z, np.full(len(z), die.r_barrel), n)
    slant = math.hypot(die.cone_height, die.r_barrel - die.r_outlet)
    z = np.linspace(
        0.0, die.cone_height, _rings(slant, around * 0.5 * (die.r_barrel + die.r_outlet))
    )
    out["cone"] = _tube(z, die.radius_at(z), n)
    if closed:
        out["lid"] = _disc(die.r_outlet, 0.0, n, normal_up=True)
    else:
        z = np.linspace(
            -die.filament_length, 0.0, _rings(die.filament_length, around * die.r_outlet)
        )
        out["filament"] = _tube(z, np.full(len(z), die.r_outlet), n)
    out["piston"] = _disc(die.r_barrel - piston_clearance, z_piston, n, normal_up=False)
    return out


def write_meshes(meshes: dict[str, tuple[np.ndarray, np.ndarray]], outdir: Path) -> dict:
    """Check every mesh with the project's rules, write ASCII STL; return the statistics."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    stats = {}
    for name, (pts, faces) in meshes.items():
        s = check_mesh(Mesh(name, pts, faces))
        stats[name] = {"triangles": len(faces), **{k: v for k, v in s.items() if k != "name"}}
        shifted = pts + np.array([0.0, 0.0, Z_OFFSET])
        (outdir / f"{name}.stl").write_text(stl_text(name, shifted, faces))
    return stats


def _box(die: Die, z_top: float, margin: float = 2e-6) -> list[float]:
    """Simulation box (LIGGGHTS coordinates): particles whose centres are one AM diameter
    past the filament's end leave it and are lost."""
    half = die.r_barrel + margin
    zlo = -die.filament_length - 10e-6 - margin
    return [-half, half, -half, half, zlo + Z_OFFSET, z_top + margin + Z_OFFSET]


def _z(z: float) -> str:
    """A height in LIGGGHTS's coordinates."""
    return deck_number(z + Z_OFFSET)


def _read(path: Path | str) -> dict:
    """A dump in the module's coordinates (die exit at z = 0)."""
    snap = read_dump(path)
    snap["x"][:, 2] -= Z_OFFSET
    return snap


# -- decks -----------------------------------------------------------------------------


def _head(settings: dict, start: str) -> list[str]:
    """Deck start: box (``create_box`` or ``read_data`` line given), materials, contact model."""
    return [
        "atom_style granular",
        "atom_modify map array",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "units si",
        "processors 1 1 1",
        start,
        *physics_lines(settings),
    ]


def _walls(names: list[str]) -> list[str]:
    """Static meshes, the piston (with its force), and the one mesh wall fix listing all."""
    lines = [
        f"fix {name} all mesh/surface file meshes/{name}.stl type {WALL_TYPE} "
        "curvature_tolerant yes"
        for name in names
        if name != "piston"
    ]
    lines.append(f"fix piston all mesh/surface/stress file meshes/piston.stl type {WALL_TYPE}")
    return lines + [
        f"fix walls all wall/gran {PAIR_STYLE} mesh n_meshes {len(names)} meshes {' '.join(names)}"
    ]


def _thermo(every: int, settings: dict) -> list[str]:
    return [
        "fix integrate all nve/sphere",
        f"fix ts all check/timestep/gran {every} "
        f"{deck_number(settings['rayleigh_fraction'] * 1.0001)} 1.0",
        "group am type 1",
        "group bc type 2",
        "variable n_am equal count(am)",
        "variable n_bc equal count(bc)",
        "variable fz equal f_piston[3]",
        "thermo_style custom step time atoms ke v_n_am v_n_bc v_fz f_ts[1] f_ts[3] cpu",
        f"thermo {every}",
        "thermo_modify lost ignore norm no flush yes",
    ]


def render_insertion_deck(settings: dict, protocol: Protocol, layout: dict) -> str:
    """Stage 1: insert the loose premixed plug in the barrel and the cone (lid closed)."""
    die, m = protocol.die, settings["materials"]
    inset = 0.5e-6
    f_am, f_bc = settings["number_fractions"]["AM"], settings["number_fractions"]["BC"]
    lines = _head(
        settings,
        f"region domain block {' '.join(deck_number(v) for v in layout['box'])} units box\n"
        "create_box 3 domain",
    )
    lines += _walls(layout["meshes"])
    for ptype, key in (("AM", "am"), ("BC", "bc")):
        lines.append(
            f"fix template_{key} all particletemplate/sphere {SEEDS[key]} atom_type "
            f"{ATOM_TYPES[ptype]} density constant {deck_number(m['density'][ptype])} "
            f"radius constant {deck_number(m['diameter'][ptype] / 2)} volume_limit 1e-24"
        )
    lines += [
        # number fractions: the formulation's volume fractions (MODEL.md)
        f"fix dist all particledistribution/discrete/numberbased {SEEDS['dist']} 2 "
        f"template_am {deck_number(f_am)} template_bc {deck_number(f_bc)}",
        f"region plug_barrel cylinder z 0.0 0.0 {deck_number(die.r_barrel - inset)} "
        f"{_z(die.cone_height)} {_z(layout['z_plug_top'])} units box volume_limit 1e-24",
        f"region plug_cone cone z 0.0 0.0 {deck_number(die.r_outlet - inset)} "
        f"{deck_number(die.r_barrel - inset)} {_z(inset)} {_z(die.cone_height)} units box "
        "volume_limit 1e-24",
    ]
    for region in ("barrel", "cone"):
        lines.append(
            f"fix plug_{region} all insert/pack seed {SEEDS[region]} distributiontemplate dist "
            "insert_every once overlapcheck yes all_in yes "
            f"volumefraction_region {deck_number(protocol.insert_volume_fraction)} "
            f"region plug_{region} ntry_mc 10000"
        )
    lines += _thermo(1, settings)
    lines += ["run 1", f"write_dump all custom dumps/inserted.dump {DUMP_COLUMNS}"]
    return "\n".join(lines) + "\n"


def render_motion_deck(
    settings: dict,
    layout: dict,
    phases: list[tuple[str, int, float]],
    thermo_every: int,
    frames: tuple[str, int] | None = None,
) -> str:
    """Read ``plug.data`` and run ``phases``: ``(name, steps, piston velocity)`` in turn
    (velocity 0: piston at rest), each ending with ``dumps/<name>.dump``; the last state
    is also ``dumps/final.dump``. ``frames = (name, every)`` dumps
    ``dumps/frame_<step>.dump`` during that phase."""
    lines = _head(settings, "read_data plug.data")
    lines += _walls(layout["meshes"])
    lines += _thermo(thermo_every, settings)
    for name, steps, velocity in phases:
        lines.append(f"# {name}")
        if velocity:
            lines.append(
                f"fix move_{name} all move/mesh mesh piston linear 0.0 0.0 {deck_number(velocity)}"
            )
        if frames and frames[0] == name:
            lines.append(f"dump frames all custom {frames[1]} dumps/frame_*.dump {DUMP_COLUMNS}")
        lines.append(f"run {steps}")
        if frames and frames[0] == name:
            lines.append("undump frames")
        if velocity:
            lines.append(f"unfix move_{name}")
        lines.append(f"write_dump all custom dumps/{name}.dump {DUMP_COLUMNS}")
    lines.append(f"write_dump all custom dumps/final.dump {DUMP_COLUMNS}")
    return "\n".join(lines) + "\n"


def write_data(path: Path, snap: dict, box: list[float], densities: dict[str, float]) -> None:
    """A LIGGGHTS ``read_data`` file (atom_style granular) of particles at rest; ``snap`` in the
    module's coordinates, ``box`` in LIGGGHTS's."""
    density = {ATOM_TYPES[k]: v for k, v in densities.items()}
    lines = [
        "LIGGGHTS data file: the compacted plug (cathode_dem.simulate.invariance)",
        "",
        f"{len(snap['id'])} atoms",
        "3 atom types",
        "",
        f"{deck_number(box[0])} {deck_number(box[1])} xlo xhi",
        f"{deck_number(box[2])} {deck_number(box[3])} ylo yhi",
        f"{deck_number(box[4])} {deck_number(box[5])} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    for k, (i, t) in enumerate(zip(snap["id"], snap["type"], strict=True)):
        x = snap["x"][k]
        lines.append(
            f"{int(i)} {int(t)} {deck_number(2.0 * snap['radius'][k])} "
            f"{deck_number(density[int(t)])} {deck_number(x[0])} {deck_number(x[1])} {_z(x[2])}"
        )
    write_text(path, "\n".join(lines) + "\n")


# -- running ---------------------------------------------------------------------------


def run_liggghts(
    workdir: Path,
    label: str,
    total_steps: int,
    progress: Progress = _stderr,
    timeout: float | None = None,
    expect: str = "dumps/final.dump",
) -> dict:
    """Run ``liggghts -in in.deck`` in ``workdir``; a progress line per thermo row (at most
    every 2 s); raise ``RuntimeError`` with LIGGGHTS's ERROR lines on failure (non-zero
    exit or no ``expect`` file)."""
    exe = shutil.which("liggghts")
    if exe is None:
        raise FileNotFoundError("liggghts is not on PATH")
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    cmd = [exe, "-in", "in.deck", "-log", "log.liggghts", "-echo", "none"]
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    screen_path, log_path = workdir / "screen.txt", workdir / "log.liggghts"
    log_path.unlink(missing_ok=True)
    with open(screen_path, "w") as screen:
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=screen, stderr=subprocess.STDOUT, env=env)
        # LIGGGHTS block-buffers its screen output; the log is flushed per thermo row
        header: list[str] | None = None
        offset, pending, last = 0, "", -1e9
        try:
            while True:
                code = proc.poll()
                if log_path.exists():
                    with open(log_path, errors="replace") as fh:
                        fh.seek(offset)
                        chunk = fh.read()
                        offset = fh.tell()
                    *complete, pending = (pending + chunk).split("\n")
                    for line in complete:
                        parts = line.split()
                        if parts[:1] == ["Step"]:
                            header = parts
                        elif header and len(parts) == len(header) and parts[0].isdigit():
                            step, elapsed = int(parts[0]), time.monotonic() - start
                            if elapsed - last >= 5.0 or step >= total_steps:
                                last = elapsed
                                share = step / max(total_steps, 1)
                                left = elapsed * (1 - share) / share if share > 0 else None
                                atoms = parts[header.index("Atoms")] if "Atoms" in header else "?"
                                progress(
                                    f"[invariance] {label}: step {step}/{total_steps} "
                                    f"({100 * share:.0f} %), {atoms} particles, elapsed "
                                    f"{elapsed:.0f} s"
                                    + (f", ~{left:.0f} s left" if left is not None else "")
                                )
                if code is not None:
                    break
                if timeout is not None and time.monotonic() - start > timeout:
                    raise TimeoutError(f"{label}: LIGGGHTS ran longer than {timeout} s")
                time.sleep(0.5)
        except BaseException:
            proc.kill()
            proc.wait()
            raise
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - usage.ru_utime - usage.ru_stime
    log_text = liggghts_log.read_log(log_path)
    if code != 0 or not (workdir / expect).exists():
        errors = liggghts_log.liggghts_errors(log_text, liggghts_log.read_log(screen_path))
        raise RuntimeError(
            f"{label}: LIGGGHTS failed (exit code {code}): "
            + ("; ".join(errors) or "no ERROR line, see screen.txt")
            + f"\n  run folder: {workdir}"
        )
    thermo = liggghts_log.thermo_by_header(log_text)
    particle_steps = sum(
        0.5 * (a["Atoms"] + b["Atoms"]) * (b["Step"] - a["Step"])
        for a, b in zip(thermo[:-1], thermo[1:], strict=True)
        if b["Step"] > a["Step"]
    )
    return {
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "thermo": thermo,
        "particle_steps": float(particle_steps),
        "warnings": liggghts_log.liggghts_warnings(log_text)[:20],
    }


def _fresh(workdir: Path) -> Path:
    """An empty run folder with ``dumps/`` (a previous run there is removed)."""
    workdir = Path(workdir)
    if workdir.exists():
        shutil.rmtree(workdir)
    (workdir / "dumps").mkdir(parents=True)
    return workdir


def prepare_plug(
    settings: dict, protocol: Protocol, speed: float, workdir: Path, progress: Progress = _stderr
) -> dict:
    """Stages 1 and 2: insert the loose plug, compact it to ``packing_fraction``, let it rest.

    Returns the plug (``dumps/final.dump`` of the compaction), the piston's height
    on it and the preparation's counts and times.
    """
    die = protocol.die
    workdir = _fresh(workdir)
    h_ins = protocol.insertion_height()
    z_plug_top = die.cone_height + h_ins
    z_piston = z_plug_top + protocol.piston_gap
    z_top = z_piston + protocol.barrel_above_piston
    layout = {
        "box": _box(die, z_top),
        "z_plug_top": z_plug_top,
        "meshes": ["barrel", "cone", "lid", "piston"],
    }
    stats = write_meshes(
        die_meshes(die, z_top, z_piston, protocol.piston_clearance, closed=True),
        workdir / "meshes",
    )
    label = f"plug ({settings['preset']} materials)"
    progress(f"[invariance] {label}: inserting a loose plug {1e6 * h_ins:.0f} um above the cone")
    (workdir / "in.deck").write_text(render_insertion_deck(settings, protocol, layout))
    inserted_run = run_liggghts(
        workdir, label + ", insertion", 1, progress, expect="dumps/inserted.dump"
    )
    inserted = _read(workdir / "dumps" / "inserted.dump")
    solid = float(np.sum(4.0 / 3.0 * math.pi * inserted["radius"] ** 3))
    z_target = (
        die.cone_height + (solid / protocol.packing_fraction - die.cone_volume) / die.barrel_area
    )
    if z_target >= z_piston:
        raise RuntimeError(
            f"{label}: the loose plug is already denser than {protocol.packing_fraction}"
        )
    dt = settings["dt"]
    fast = protocol.compaction_speed_factor * speed
    phases = [
        ("compaction", max(1, math.ceil((z_piston - z_target) / fast / dt)), -fast),
        ("unloading", max(1, math.ceil(protocol.unload / fast / dt)), fast),
        ("rest", max(10, math.ceil(protocol.hold_time / dt)), 0.0),
    ]
    total = sum(n for _, n, _ in phases)
    z_end = z_piston - phases[0][1] * dt * fast + phases[1][1] * dt * fast

    compact = _fresh(workdir / "compaction")
    shutil.copytree(workdir / "meshes", compact / "meshes")
    write_data(compact / "plug.data", inserted, layout["box"], settings["materials"]["density"])
    (compact / "in.deck").write_text(
        render_motion_deck(settings, layout, phases, max(1, total // protocol.thermo_points))
    )
    progress(
        f"[invariance] {label}: {len(inserted['id'])} particles, compacting to "
        f"{protocol.packing_fraction} at {1e3 * fast:.3g} mm/s, unloading by "
        f"{1e6 * protocol.unload:.2g} um, resting ({total} steps)"
    )
    compact_run = run_liggghts(compact, label + ", compaction", total, progress)
    plug = _read(compact / "dumps" / "final.dump")
    if len(plug["id"]) != len(inserted["id"]):
        raise RuntimeError(f"{label}: {len(inserted['id']) - len(plug['id'])} particles lost")
    x, r, t = plug["x"], plug["radius"], np.asarray(plug["type"])
    rb = die.r_barrel
    state = solid_fraction(
        x,
        r,
        t,
        lambda q: np.hypot(q[:, 0], q[:, 1]) <= die.radius_at(q[:, 2]),
        [-rb, -rb, 0.0],
        [rb, rb, z_end],
        protocol.monte_carlo_points,
        21,
    )
    return {
        "preset": settings["preset"],
        "dump": str(compact / "dumps" / "final.dump"),
        "z_piston": z_end,
        "insertion_height": h_ins,
        "inserted": {"AM": int((t == AM_TYPE).sum()), "BC": int((t == BC_TYPE).sum())},
        "insert_volume_fraction_achieved": solid
        / (die.cone_volume + die.barrel_area * (z_plug_top - die.cone_height)),
        "packing_fraction_target": protocol.packing_fraction,
        "solid_fraction_barrel_cone": state["solid_fraction"],
        "overlap": overlaps(x, r, t),
        "max_speed_at_end": float(np.linalg.norm(plug["v"], axis=1).max()),
        "plug_height": z_end - die.cone_height,
        "steps": {name: n for name, n, _ in phases},
        "compaction_speed": fast,
        "wall_time_s": inserted_run["wall_time_s"] + compact_run["wall_time_s"],
        "cpu_time_s": inserted_run["cpu_time_s"] + compact_run["cpu_time_s"],
        "mesh_quality": stats,
    }


# -- analysis --------------------------------------------------------------------------


def solid_fraction(
    x: np.ndarray,
    radius: np.ndarray,
    types: np.ndarray,
    inside: Callable[[np.ndarray], np.ndarray],
    lower: list[float],
    upper: list[float],
    n: int,
    seed: int,
) -> dict:
    """Monte-Carlo solid fraction of a region: the share of uniform points inside a sphere.

    ``n`` points uniform in the box ``lower``-``upper``, kept where ``inside``; every
    particle counts, also one whose centre lies outside the region. Exact per type
    (all radii of a type are equal): a point is solid when its nearest centre of
    some type is closer than that type's radius.
    """
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    pts = lo + (hi - lo) * rng.random((n, 3))
    pts = pts[np.asarray(inside(pts), dtype=bool)]
    if len(pts) == 0 or len(x) == 0:
        return {
            "solid_fraction": None if len(pts) == 0 else 0.0,
            "points": len(pts),
            "stderr": None,
        }
    solid = np.zeros(len(pts), dtype=bool)
    for t in np.unique(types):
        sel = types == t
        r = float(radius[sel].max())
        d, _ = cKDTree(x[sel]).query(pts, k=1, distance_upper_bound=r)
        solid |= d < r
    p = float(solid.mean())
    return {
        "solid_fraction": p,
        "points": int(len(pts)),
        "stderr": math.sqrt(p * (1 - p) / len(pts)),
    }


def overlaps(x: np.ndarray, radius: np.ndarray, types: np.ndarray) -> dict:
    """Particle-particle overlaps over reduced radius R*, all contacts and per type pair."""
    i, j = contact_pairs(x, radius, 0.0)
    delta = radius[i] + radius[j] - np.linalg.norm(x[i] - x[j], axis=1)
    keep = delta > 0
    i, j, delta = i[keep], j[keep], delta[keep]
    ratio = delta / (radius[i] * radius[j] / (radius[i] + radius[j]))

    def stats(sel: np.ndarray) -> dict:
        return {
            "contacts": int(sel.sum()),
            "mean": float(ratio[sel].mean()) if sel.any() else None,
            "max": float(ratio[sel].max()) if sel.any() else None,
        }

    lo, hi = np.minimum(types[i], types[j]), np.maximum(types[i], types[j])
    out = stats(np.ones(len(ratio), dtype=bool))
    out["per_pair"] = {
        name: stats((lo == a) & (hi == b))
        for name, (a, b) in {"AM-AM": (1, 1), "AM-BC": (1, 2), "BC-BC": (2, 2)}.items()
    }
    return out


def wall_overlaps(x: np.ndarray, radius: np.ndarray, die: Die, z_piston: float) -> dict:
    """Particle-wall overlaps over particle radius (tubes, cone, piston)."""
    rho, z = np.hypot(x[:, 0], x[:, 1]), x[:, 2]
    corners = np.array(
        [
            [die.r_outlet, -die.filament_length],
            [die.r_outlet, 0.0],
            [die.r_barrel, die.cone_height],
            [die.r_barrel, z_piston + 1.0],
        ]
    )
    p = np.stack([rho, z], axis=1)
    dist = np.full(len(p), np.inf)
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        ab = b - a
        t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
        dist = np.minimum(dist, np.linalg.norm(p - (a + t[:, None] * ab), axis=1))
    d_wall = np.where(rho < die.radius_at(z), radius - dist, 0.0)
    ratio = np.maximum(np.maximum(d_wall, radius - (z_piston - z)), 0.0) / radius
    touching = ratio > 0
    return {
        "contacts": int(touching.sum()),
        "mean": float(ratio[touching].mean()) if touching.any() else None,
        "max": float(ratio[touching].max()) if touching.any() else None,
    }


def am_am_rdf(section: dict, d_am: float, n_ref: int, seed: int) -> dict:
    """Partial RDFs of the section (``contacts.partial_rdfs``, edge-corrected with points
    uniform in the section cylinder); the AM-AM first-peak height, its bin and error.

    Bins of 0.1 AM diameter, the first ``[0.92, 1.02] d``: touching pairs (overlaps up
    to 8 % of d, gaps up to the contact tolerance) fall in one bin.
    """
    lo, hi = section["axial_range"]
    r_cyl = section["cylinder_radius"]
    rng = np.random.default_rng(seed)
    ref = np.empty((0, 3))
    while len(ref) < n_ref:
        t = rng.random((2 * n_ref, 3))
        u, w = (2 * t[:, 0] - 1) * r_cyl, (2 * t[:, 1] - 1) * r_cyl
        keep = np.hypot(u, w) <= r_cyl
        ref = np.vstack([ref, np.stack([u[keep], w[keep], -(lo + (hi - lo) * t[keep, 2])], axis=1)])
    types = np.asarray(section["types"])
    n_am = int((types == AM_TYPE).sum())
    empty = {"peak": None, "peak_stderr": None, "peak_r": None, "n_am": n_am}
    if n_am < 2 or (types == BC_TYPE).sum() < 2:
        return empty
    edges = d_am * np.arange(0.02, 3.0 + 1e-9, 0.1)
    rdf = partial_rdfs(section["x"], types, edges, ref[:n_ref])
    g, err, r = rdf["g"]["AM-AM"], rdf["g_stderr"]["AM-AM"], rdf["r"]
    window = (r > 0.9 * d_am) & (r < 1.5 * d_am) & np.isfinite(g)
    if not window.any():
        return empty
    k = np.flatnonzero(window)[np.argmax(g[window])]

    def clean(a: np.ndarray) -> list:
        return [float(v) if np.isfinite(v) else None for v in a]

    return {
        "peak": float(g[k]),
        "peak_stderr": float(err[k]) if np.isfinite(err[k]) else None,
        "peak_r": float(r[k]),
        "bin_width": float(edges[1] - edges[0]),
        "n_am": n_am,
        "r": r.tolist(),
        "g": {name: clean(v) for name, v in rdf["g"].items()},
    }


def analyse(snap: dict, settings: dict, protocol: Protocol, z_piston: float) -> dict:
    """Metrics of a state with the piston at ``z_piston``: filament section, criterion, overlaps."""
    die = protocol.die
    d_am = settings["materials"]["diameter"]["AM"]
    x, radius, types = snap["x"], snap["radius"], np.asarray(snap["type"])
    z = x[:, 2]
    in_die = (z >= -die.filament_length) & (z <= z_piston)
    cylinder = {
        "origin": [0.0, 0.0, 0.0],
        "axis": [0.0, 0.0, -1.0],
        "radius": die.r_outlet,
        "length": die.filament_length,
    }
    particles = {"ids": snap["id"], "types": types, "x": x, "v": snap["v"], "radius": radius}
    section = extract_section(particles, cylinder, d_am)
    section["cylinder_radius"] = die.r_outlet
    lo, hi = section["axial_range"]
    n_mc, r_f, r_b = protocol.monte_carlo_points, die.r_outlet, die.r_barrel

    def in_section(p: np.ndarray) -> np.ndarray:
        return (np.hypot(p[:, 0], p[:, 1]) <= r_f) & (p[:, 2] <= -lo) & (p[:, 2] >= -hi)

    def in_filament(p: np.ndarray) -> np.ndarray:
        return np.hypot(p[:, 0], p[:, 1]) <= r_f

    def in_upper(p: np.ndarray) -> np.ndarray:
        return np.hypot(p[:, 0], p[:, 1]) <= die.radius_at(p[:, 2])

    sec = solid_fraction(x, radius, types, in_section, [-r_f, -r_f, -hi], [r_f, r_f, -lo], n_mc, 11)
    tube = solid_fraction(
        x, radius, types, in_filament, [-r_f, -r_f, -die.filament_length], [r_f, r_f, 0.0], n_mc, 12
    )
    upper = solid_fraction(
        x, radius, types, in_upper, [-r_b, -r_b, 0.0], [r_b, r_b, z_piston], n_mc, 13
    )
    section_volume = math.pi * r_f**2 * (hi - lo)
    centre_sf = float(np.sum(4.0 / 3.0 * math.pi * section["radius"] ** 3) / section_volume)

    # BC particles without any particle contact, among all particles in the die
    xi, ri, ti = x[in_die], radius[in_die], types[in_die]
    i, j = contact_pairs(xi, ri, CONTACT_TOLERANCE)
    degree = np.bincount(i, minlength=len(xi)) + np.bincount(j, minlength=len(xi))
    bc, zi = ti == BC_TYPE, xi[:, 2]
    lonely = {}
    for name, sel in (
        ("all", bc),
        ("barrel_cone", bc & (zi >= 0.0)),
        ("filament", bc & (zi < 0.0)),
    ):
        n_sel = int(sel.sum())
        lonely[name] = {
            "bc_particles": n_sel,
            "without_contact": int((degree[sel] == 0).sum()),
            "fraction": float((degree[sel] == 0).mean()) if n_sel else None,
        }
    # BC particles farther than a BC diameter (+ tolerance) from the wall and the section
    # ends: every BC neighbour of theirs is in the section, so the BC-BC numbers are exact
    reach = settings["materials"]["diameter"]["BC"] * (1.0 + CONTACT_TOLERANCE)
    coord = (
        coordination_numbers(section, cylinder, CONTACT_TOLERANCE, boundary_distance=reach)
        if section["n_selected"]
        else {}
    )
    bc_numbers = coord.get("bc_coordination_distribution", {}).get("count", [])
    n_counted = coord.get("n_counted", {}).get("BC", 0)
    coord_std = None
    if n_counted > 1:
        values = np.repeat(np.arange(len(bc_numbers)), bc_numbers)
        coord_std = float(values.std(ddof=1) / math.sqrt(len(values)))
    rdf = am_am_rdf(section, d_am, protocol.rdf_reference_points, 14)
    in_fil = (z < 0) & (z >= -die.filament_length)
    return {
        "porosity": None if sec["solid_fraction"] is None else 1.0 - sec["solid_fraction"],
        "porosity_mc_stderr": sec["stderr"],
        "porosity_centre_based": 1.0 - centre_sf,
        "bc_bc_coordination": coord.get("bc_coordination_number"),
        "bc_bc_coordination_stderr": coord_std,
        "bc_bc_coordination_counted": n_counted,
        "coordination_numbers": coord.get("coordination_numbers"),
        "bc_coordination_distribution": coord.get("bc_coordination_distribution"),
        "am_am_rdf_peak": rdf["peak"],
        "am_am_rdf_peak_stderr": rdf["peak_stderr"],
        "rdf": rdf,
        "section_particles": int(section["n_selected"]),
        "section": {"cylinder": cylinder, "axial_range": [lo, hi], "end_margin": d_am},
        "solid_fraction": {
            "filament_section": sec["solid_fraction"],
            "filament_tube": tube["solid_fraction"],
            "barrel_cone": upper["solid_fraction"],
            "barrel_cone_zhi": z_piston,
        },
        "extrusion_front_depth": float(-z[in_fil].min()) if in_fil.any() else 0.0,
        "bc_without_contact": lonely,
        "overlap": overlaps(xi, ri, ti),
        "wall_overlap": wall_overlaps(xi, ri, die, z_piston),
        "counts": {
            "in_die": {"AM": int((ti == AM_TYPE).sum()), "BC": int(bc.sum())},
            "in_filament": {
                "AM": int((in_fil & (types == AM_TYPE)).sum()),
                "BC": int((in_fil & (types == BC_TYPE)).sum()),
            },
            "in_section": {
                "AM": int((section["types"] == AM_TYPE).sum()),
                "BC": int((section["types"] == BC_TYPE).sum()),
            },
            "total": {"AM": int((types == AM_TYPE).sum()), "BC": int((types == BC_TYPE).sum())},
        },
        "mean_speed": float(np.linalg.norm(snap["v"][in_die], axis=1).mean())
        if in_die.any()
        else None,
    }


def criteria(metrics: dict) -> dict:
    """The study's dense-suspension-flow criterion on one run's metrics."""
    lonely = metrics["bc_without_contact"]["all"]["fraction"]
    sf = metrics["solid_fraction"]
    out = {
        "bc_without_contact": lonely,
        "coherent": lonely is not None and lonely < MAX_BC_WITHOUT_CONTACT,
        "dense_barrel_cone": (sf["barrel_cone"] or 0.0) >= MIN_SOLID_FRACTION,
        "dense_filament": (sf["filament_section"] or 0.0) >= MIN_SOLID_FRACTION,
    }
    out["dense_suspension_flow"] = (
        out["coherent"] and out["dense_barrel_cone"] and out["dense_filament"]
    )
    return out


def piston_pressure(thermo: list[dict], first_step: float, area: float, ced: float) -> dict:
    """Mean piston pressure over the last quarter of the stroke; absolute and over CED (BC-BC)."""
    rows = [r for r in thermo if r["Step"] > first_step and "fz" in r]
    if not rows:
        return {"pressure": None, "over_ced_bc_bc": None}
    last = rows[-max(1, len(rows) // 4) :]
    pressure = float(np.mean([r["fz"] for r in last])) / area
    return {"pressure": pressure, "over_ced_bc_bc": pressure / ced if ced else None}


# -- one run, both runs, comparison ----------------------------------------------------


def schedule(settings: dict, protocol: Protocol, speed: float) -> dict:
    """Steps of the relaxation and the stroke: the same physical times at every reduction."""
    dt = settings["dt"]
    relax = max(10, math.ceil(protocol.relax_time / dt))
    drive = max(10, math.ceil(protocol.travel / speed / dt))
    thermo = max(1, (relax + drive) // protocol.thermo_points)
    drive = thermo * math.ceil(drive / thermo)
    dump_every = thermo * max(1, drive // thermo // protocol.dump_points)
    return {
        "relax_steps": relax,
        "drive_steps": drive,
        "thermo_every": thermo,
        "dump_every": dump_every,
        "relax_time": relax * dt,
        "drive_time": drive * dt,
        "travel": drive * dt * speed,
    }


def run_one(
    settings: dict,
    protocol: Protocol,
    plug: dict,
    speed: float,
    workdir: Path,
    progress: Progress = _stderr,
    timeout: float | None = None,
) -> dict:
    """Stage 3 for one preset: read the plug, relax, push, analyse the last state."""
    die = protocol.die
    workdir = _fresh(workdir)
    z_piston = plug["z_piston"]
    z_top = z_piston + protocol.barrel_above_piston
    sched = schedule(settings, protocol, speed)
    z_end = z_piston - sched["travel"]
    if z_end < die.cone_height + settings["materials"]["diameter"]["AM"]:
        raise ValueError(
            f"travel {sched['travel']:.3g} m brings the piston within one AM diameter of the "
            f"cone (plug height {plug['plug_height']:.3g} m)"
        )
    layout = {"box": _box(die, z_top), "meshes": ["barrel", "cone", "filament", "piston"]}
    write_meshes(
        die_meshes(die, z_top, z_piston, protocol.piston_clearance, closed=False),
        workdir / "meshes",
    )
    write_data(
        workdir / "plug.data",
        _read(plug["dump"]),
        layout["box"],
        settings["materials"]["density"],
    )
    (workdir / "in.deck").write_text(
        render_motion_deck(
            settings,
            layout,
            [("relaxation", sched["relax_steps"], 0.0), ("stroke", sched["drive_steps"], -speed)],
            sched["thermo_every"],
            ("stroke", sched["dump_every"]),
        )
    )
    total = sched["relax_steps"] + sched["drive_steps"]
    label = f"{settings['preset']} (E/{settings['reductions']['stiffness_divisor']:g})"
    progress(
        f"[invariance] {label}: dt {settings['dt']:.3g} s, {sched['relax_steps']} relaxation + "
        f"{sched['drive_steps']} stroke steps"
    )
    result = run_liggghts(workdir, label, total, progress, timeout)
    final = _read(workdir / "dumps" / "final.dump")
    relaxed = _read(workdir / "dumps" / "relaxation.dump")
    metrics = analyse(final, settings, protocol, z_end)
    n_in = plug["inserted"]
    n_end = metrics["counts"]["total"]
    ced = settings["materials"]["cohesion_energy_density"]["BC-BC"]
    area = math.pi * (die.r_barrel - protocol.piston_clearance) ** 2
    progress(f"[invariance] {label}: done in {result['wall_time_s']:.0f} s")
    return {
        "preset": settings["preset"],
        "settings": settings,
        "schedule": sched,
        "z_piston": {"start": z_piston, "end": z_end},
        "steps": total,
        "dt": settings["dt"],
        "simulated_time": total * settings["dt"],
        "wall_time_s": result["wall_time_s"],
        "cpu_time_s": result["cpu_time_s"],
        "particle_steps": result["particle_steps"],
        "particle_steps_per_cpu_s": result["particle_steps"] / max(result["cpu_time_s"], 1e-9),
        "particles": {
            "start": n_in,
            "start_total": n_in["AM"] + n_in["BC"],
            "end": n_end,
            "left_through_outlet": {k: n_in[k] - n_end[k] for k in n_in},
        },
        "after_relaxation": {
            "mean_speed": float(np.linalg.norm(relaxed["v"], axis=1).mean()),
            "max_speed": float(np.linalg.norm(relaxed["v"], axis=1).max()),
            "particles_in_filament": int((relaxed["x"][:, 2] < 0).sum()),
        },
        "piston": piston_pressure(result["thermo"], sched["relax_steps"], area, ced),
        "metrics": metrics,
        "criteria": criteria(metrics),
        "liggghts_warnings": result["warnings"],
        "workdir": str(workdir),
    }


def relative_difference(value: float | None, reference: float | None) -> float | None:
    """``(value - reference) / reference``, None when undefined."""
    if value is None or reference is None or reference == 0:
        return None
    if not (math.isfinite(value) and math.isfinite(reference)):
        return None
    return (value - reference) / reference


def compare(runs: dict, reference: str = "paper", candidate: str = "default") -> dict:
    """Relative differences candidate vs reference; agreement within ``TOLERANCE``."""
    ref, cand = runs[reference]["metrics"], runs[candidate]["metrics"]
    deciding = {}
    for key in DECIDING_METRICS:
        rel = relative_difference(cand[key], ref[key])
        entry = {
            reference: ref[key],
            candidate: cand[key],
            "relative_difference": rel,
            "tolerance": TOLERANCE,
            "agree": rel is not None and abs(rel) <= TOLERANCE,
        }
        err_key = {"am_am_rdf_peak": "am_am_rdf_peak_stderr"}.get(
            key,
            "bc_bc_coordination_stderr" if key == "bc_bc_coordination" else "porosity_mc_stderr",
        )
        errs = (ref.get(err_key), cand.get(err_key))
        if None not in errs and ref[key] and cand[key]:
            # statistical error of the ratio (Poisson / standard error of the mean / MC)
            entry["relative_difference_stderr"] = (cand[key] / ref[key]) * math.hypot(
                errs[0] / ref[key], errs[1] / cand[key]
            )
        deciding[key] = entry
    getters: dict[str, Callable[[dict], Any]] = {
        "solid_fraction_barrel_cone": lambda m: m["solid_fraction"]["barrel_cone"],
        "solid_fraction_filament_section": lambda m: m["solid_fraction"]["filament_section"],
        "solid_fraction_filament_tube": lambda m: m["solid_fraction"]["filament_tube"],
        "bc_without_contact": lambda m: m["bc_without_contact"]["all"]["fraction"],
        "section_particles": lambda m: m["section_particles"],
        "extrusion_front_depth": lambda m: m["extrusion_front_depth"],
        "mean_overlap": lambda m: m["overlap"]["mean"],
        "max_overlap": lambda m: m["overlap"]["max"],
    }
    informational = {}
    for key, get in getters.items():
        a, b = get(cand), get(ref)
        informational[key] = {
            reference: b,
            candidate: a,
            "relative_difference": relative_difference(a, b),
        }
    pr, pc = (runs[p]["piston"]["over_ced_bc_bc"] for p in (reference, candidate))
    informational["piston_pressure_over_ced"] = {
        reference: pr,
        candidate: pc,
        "relative_difference": relative_difference(pc, pr),
    }
    lr, lc = (
        sum(runs[p]["particles"]["left_through_outlet"].values()) for p in (reference, candidate)
    )
    informational["left_through_outlet"] = {
        reference: lr,
        candidate: lc,
        "relative_difference": relative_difference(lc, lr),
    }
    return {
        "reference": reference,
        "candidate": candidate,
        "deciding": deciding,
        "agree": all(e["agree"] for e in deciding.values()),
        "informational": informational,
        "computed_from": {p: runs[p]["workdir"] for p in (reference, candidate)},
    }


def run_check(
    root: Path,
    mode: str = "full",
    cohesion: str = "low",
    workdir: Path | None = None,
    out: Path | None = None,
    tip_diameter: float | None = None,
    progress: Progress = _stderr,
    protocol: Protocol | None = None,
    command: str = "",
    timeout: float | None = None,
    overlay: dict | None = None,
) -> dict:
    """Prepare the plug, run both reductions, compare; write the JSON to ``out`` (atomically).

    ``overlay`` is deep-merged into both presets' configs (``preset_configs``) and
    recorded in the result, with the cohesion set it produced.
    """
    root = Path(root)
    protocol = protocol or PROTOCOLS[mode]
    configs = preset_configs(root, overlay)
    if protocol.packing_fraction is None:
        protocol = replace(
            protocol, packing_fraction=float(configs["default"]["feed"]["packing_fraction"])
        )
    speed = piston_speed(root, configs["default"], "C", tip_diameter)
    base = Path(workdir or root / "results" / "invariance" / "work") / f"{protocol.mode}_{cohesion}"
    started = time.monotonic()
    settings = {p: run_settings(configs[p], cohesion, p) for p in ("paper", "default")}
    plug = prepare_plug(
        settings[protocol.prepare_preset], protocol, speed["value"], base / "plug", progress
    )
    runs = {
        p: run_one(settings[p], protocol, plug, speed["value"], base / p, progress, timeout)
        for p in ("default", "paper")
    }
    result = {
        "check": "reductions of the default preset against the paper preset's (the study's)",
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "command": command,
        "mode": protocol.mode,
        "cohesion": cohesion,
        "overlay": overlay or {},
        "cohesion_energy_density": {
            p: configs[p]["cohesion"][cohesion] for p in ("paper", "default")
        },
        "protocol": asdict(protocol),
        "die_half_angle_deg": protocol.die.half_angle_deg,
        "piston_speed": speed,
        "plug": plug,
        "reductions": {p: runs[p]["settings"]["reductions"] for p in runs},
        "runs": runs,
        "comparison": compare(runs),
        "thresholds": {
            "tolerance": TOLERANCE,
            "bc_without_contact_below": MAX_BC_WITHOUT_CONTACT,
            "solid_fraction_at_least": MIN_SOLID_FRACTION,
            "contact_tolerance": CONTACT_TOLERANCE,
        },
        "wall_time_s": time.monotonic() - started,
    }
    if out is not None:
        write_json(out, result)
    return result


def with_divisor(config: dict, divisor: float) -> dict:
    """``config`` with its stiffness divisor replaced by ``divisor``, every static group kept.

    CED follows through ``reductions.cohesion_exponent``; gravity is scaled by the
    ratio of the divisors, so the gravity overlap and the Bond numbers stay as in
    ``config`` and only inertia against the static forces changes (by the ratio).
    """
    reductions = config["reductions"]
    factor = reductions.get("gravity_factor", 1.0) * reductions["stiffness_divisor"] / divisor
    return deep_merge(
        config, {"reductions": {"stiffness_divisor": divisor, "gravity_factor": factor}}
    )


def run_sweep(
    root: Path,
    divisors: list[float],
    reference: dict,
    workdir: Path,
    out: Path | None = None,
    progress: Progress = _stderr,
    command: str = "",
    timeout: float | None = None,
) -> dict:
    """The default's reduction at other stiffness divisors against a finished check's paper run.

    ``reference`` is a full check's result (``run_check``): its plug and its paper run
    are reused, so each divisor costs one candidate run. The reference must have been
    computed with today's paper settings, else the comparison would be with another
    material.
    """
    cohesion = reference["cohesion"]
    configs = preset_configs(Path(root), reference.get("overlay") or None)
    paper_now = json.loads(json.dumps(run_settings(configs["paper"], cohesion, "paper")))
    if paper_now != reference["runs"]["paper"]["settings"]:
        raise ValueError(
            "the reference check was computed with other paper settings than config's today; "
            "re-run `python bench/invariance.py` (with the same --cohesion) first"
        )
    proto = reference["protocol"]
    protocol = replace(PROTOCOLS[reference["mode"]], packing_fraction=proto["packing_fraction"])
    if json.loads(json.dumps(asdict(protocol))) != proto:
        raise ValueError("the reference check was run with another protocol than today's")
    speed = reference["piston_speed"]["value"]
    started = time.monotonic()
    points = []
    for divisor in divisors:
        settings = run_settings(with_divisor(configs["default"], divisor), cohesion, "default")
        run = run_one(
            settings,
            protocol,
            reference["plug"],
            speed,
            Path(workdir) / f"{divisor:g}",
            progress,
            timeout,
        )
        runs = {"paper": reference["runs"]["paper"], "default": run}
        points.append({"stiffness_divisor": divisor, "run": run, "comparison": compare(runs)})
    result = {
        "check": "the default's reduction at other stiffness divisors against the paper preset's",
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "command": command,
        "cohesion": cohesion,
        "reference": {k: reference[k] for k in ("date", "command", "mode", "protocol")},
        "paper": reference["runs"]["paper"],
        "points": points,
        "wall_time_s": time.monotonic() - started,
    }
    if out is not None:
        write_json(out, result)
    return result


def sweep_table(result: dict) -> str:
    """The sweep as Markdown: one row per divisor, the paper run last."""
    head = (
        f"Stiffness sweep, cohesion `{result['cohesion']}`, {result['date']}: "
        f"`{result['command']}` (reference: `{result['reference']['command']}`, "
        f"{result['reference']['date']}). Every static group is kept; inertia against the "
        "static forces grows as the divisor.\n\n"
        "| reduction | dt (s) | steps | porosity | BC-BC coordination | "
        "AM-AM RDF peak | filament solid fraction | within 10 % | wall time (s) |\n"
        "|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for point in result["points"]:
        run, dec = point["run"], point["comparison"]["deciding"]
        cells = [
            f"{_fmt(dec[k]['default'])} ({_pct(dec[k]['relative_difference'])}"
            + (
                f" +- {100 * dec[k]['relative_difference_stderr']:.1f} %)"
                if dec[k].get("relative_difference_stderr") is not None
                else ")"
            )
            for k in DECIDING_METRICS
        ]
        rows.append(
            f"| {_reduction_label(run)} | {run['dt']:.3g} | {run['steps']} | "
            + " | ".join(cells)
            + f" | {_fmt(run['metrics']['solid_fraction']['filament_section'])} | "
            f"{'yes' if point['comparison']['agree'] else '**no**'} | "
            f"{run['wall_time_s']:.0f} |"
        )
    paper = result["paper"]
    m = paper["metrics"]
    rows.append(
        f"| paper: {_reduction_label(paper)} | "
        f"{paper['dt']:.3g} | {paper['steps']} | "
        + " | ".join(_fmt(m[k]) for k in DECIDING_METRICS)
        + f" | {_fmt(m['solid_fraction']['filament_section'])} | reference | "
        f"{paper['wall_time_s']:.0f} |"
    )
    return head + "\n".join(rows) + "\n"


# -- report ----------------------------------------------------------------------------


def _fmt(v: Any, digits: int = 3) -> str:
    """A table cell: ``-`` for None, yes/no for booleans, 3 significant figures."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int | str):
        return str(v)
    if v != 0 and (abs(v) >= 1e4 or abs(v) < 1e-3):
        return f"{v:.{digits}g}"
    return f"{v:.{digits}f}" if abs(v) < 100 else f"{v:.0f}"


def _pct(v: float | None) -> str:
    """A relative difference as a signed percentage (empty for None)."""
    return "" if v is None else f"{100 * v:+.1f} %"


def _reduction_label(run: dict) -> str:
    """A preset's reductions in a few words (stiffness, cap, CED and gravity factors)."""
    s = run["settings"]
    r = s["reductions"]
    text = f"E/{r['stiffness_divisor']:g}"
    if r.get("stiffness_contrast_cap"):
        text += f" (cap {r['stiffness_contrast_cap']:g}x BC)"
    text += f", CED x{s['cohesion_scale']:g}, g x{r.get('gravity_factor', 1.0):g}"
    return text


def markdown_table(result: dict) -> str:
    """The check as Markdown for docs/model.md: a caption (date, command, setup) and a table."""
    runs, comp = result["runs"], result["comparison"]
    p, d = runs["paper"], runs["default"]
    pm, dm = p["metrics"], d["metrics"]
    rows = []
    labels = {
        "porosity": "porosity, filament section",
        "bc_bc_coordination": "BC-BC coordination number (AM removed)",
        "am_am_rdf_peak": "AM-AM RDF first-peak height",
    }
    for key, label in labels.items():
        e = comp["deciding"][key]
        err = e.get("relative_difference_stderr")
        rel = _pct(e["relative_difference"]) + (f" (+- {100 * err:.1f} %)" if err else "")
        rows.append(
            f"| {label} | {_fmt(e['paper'])} | {_fmt(e['default'])} | {rel} | "
            f"{'yes' if e['agree'] else '**no**'} |"
        )

    def row(label: str, a: Any, b: Any, rel: float | None = None) -> None:
        rows.append(f"| {label} | {_fmt(a)} | {_fmt(b)} | {_pct(rel)} | |")

    info = comp["informational"]
    row(
        "particles in the section",
        pm["section_particles"],
        dm["section_particles"],
        info["section_particles"]["relative_difference"],
    )
    row(
        "BC without contact (< 5 % wanted)",
        pm["bc_without_contact"]["all"]["fraction"],
        dm["bc_without_contact"]["all"]["fraction"],
    )
    row(
        "solid fraction, barrel + cone (>= 0.5 wanted)",
        pm["solid_fraction"]["barrel_cone"],
        dm["solid_fraction"]["barrel_cone"],
        info["solid_fraction_barrel_cone"]["relative_difference"],
    )
    row(
        "solid fraction, filament section (>= 0.5 wanted)",
        pm["solid_fraction"]["filament_section"],
        dm["solid_fraction"]["filament_section"],
        info["solid_fraction_filament_section"]["relative_difference"],
    )
    row(
        "dense suspension flow (all three)",
        p["criteria"]["dense_suspension_flow"],
        d["criteria"]["dense_suspension_flow"],
    )
    row(
        "extrusion front below the die exit (um)",
        1e6 * pm["extrusion_front_depth"],
        1e6 * dm["extrusion_front_depth"],
    )
    row(
        "particles left through the outlet",
        info["left_through_outlet"]["paper"],
        info["left_through_outlet"]["default"],
        info["left_through_outlet"]["relative_difference"],
    )
    row(
        "mean / max particle overlap over R*",
        f"{_fmt(pm['overlap']['mean'])} / {_fmt(pm['overlap']['max'])}",
        f"{_fmt(dm['overlap']['mean'])} / {_fmt(dm['overlap']['max'])}",
    )
    pp = info["piston_pressure_over_ced"]
    row(
        "piston pressure / CED (BC-BC), last quarter",
        pp["paper"],
        pp["default"],
        pp["relative_difference"],
    )
    row("particles in the plug", p["particles"]["start_total"], d["particles"]["start_total"])
    row("steps (dt)", f"{p['steps']} ({p['dt']:.3g} s)", f"{d['steps']} ({d['dt']:.3g} s)")
    row(
        "wall / CPU time (s)",
        f"{p['wall_time_s']:.0f} / {p['cpu_time_s']:.0f}",
        f"{d['wall_time_s']:.0f} / {d['cpu_time_s']:.0f}",
    )
    sp, proto, plug = result["piston_speed"], result["protocol"], result["plug"]
    die = proto["die"]
    caption = (
        f"Invariance check, {result['mode']} mode, cohesion `{result['cohesion']}`, "
        f"{result['date']}: `{result['command']}`. A plug of {p['particles']['start_total']} "
        f"particles (inserted at {proto['insert_volume_fraction']}, compacted to "
        f"{proto['packing_fraction']} with the {plug['preset']} preset's materials, the same "
        f"start for both runs) is pushed at the case-C tip speed {1e3 * sp['value']:.2f} mm/s "
        f"({sp['rpm']:g} rpm, tip diameter {1e6 * sp['tip_diameter']:.1f} um) over "
        f"{1e6 * p['schedule']['travel']:.0f} um from a barrel of "
        f"{1e6 * die['barrel_diameter']:.0f} um "
        f"through a {1e6 * die['cone_height']:.0f} um cone (half-angle "
        f"{result['die_half_angle_deg']:.1f} deg) into a {1e6 * die['outlet_diameter']:.0f} x "
        f"{1e6 * die['filament_length']:.0f} um filament. Agreement within "
        f"{100 * TOLERANCE:.0f} % on the first three rows: "
        f"**{'pass' if comp['agree'] else 'fail'}**."
    )
    if result.get("overlay"):
        ced = result["cohesion_energy_density"]["paper"]
        pairs = ", ".join(f"{k} {v:g}" for k, v in ced.items() if v)
        caption += f" Config overlay applied to both presets; CED `{result['cohesion']}` (J/m3, "
        caption += f"at E/1000): {pairs}."
    header = [
        f"| metric | paper: {_reduction_label(p)} | default: {_reduction_label(d)} | "
        "default vs paper | within 10 % |",
        "|---|---|---|---|---|",
    ]
    return caption + "\n\n" + "\n".join(header + rows) + "\n"
