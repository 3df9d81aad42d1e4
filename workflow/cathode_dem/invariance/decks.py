"""The LIGGGHTS decks: the insertion of the loose plug, the piston's motion phases, and the
``read_data`` file that hands a plug from one run to the next."""

from __future__ import annotations

from pathlib import Path

from cathode_dem.invariance.configuration import Protocol
from cathode_dem.invariance.meshes import Z_OFFSET
from cathode_dem.invariance.segments import Segment
from cathode_dem.io import write_text
from cathode_dem.simulate.deck import PAIR_STYLE, deck_number, physics_lines
from cathode_dem.simulate.restarts import part_name
from cathode_dem.vocabulary import ATOM_TYPES

#: LIGGGHTS seeds of plug 0 (primes > 10000).
SEEDS = {"am": 15485863, "bc": 15485867, "dist": 32452843, "barrel": 49979687, "cone": 67867967}
#: Plug ``k`` draws its seeds from the primes above ``SEEDS + k * SEED_STRIDE``.
SEED_STRIDE = 1000


def _is_prime(n: int) -> bool:
    if n < 2 or n % 2 == 0:
        return n == 2
    return all(n % f for f in range(3, int(n**0.5) + 1, 2))


def insertion_seeds(seed: int = 0) -> dict[str, int]:
    """The LIGGGHTS seeds of plug ``seed`` (a packing realization): ``SEEDS`` for 0, else
    for each the first prime above ``SEEDS[key] + seed * SEED_STRIDE`` not taken by an
    earlier key (LIGGGHTS refuses two templates with one seed)."""
    if seed < 0:
        raise ValueError(f"plug seed {seed}: must be >= 0")
    if seed == 0:
        return dict(SEEDS)
    out: dict[str, int] = {}
    for key, value in SEEDS.items():
        n = value + seed * SEED_STRIDE
        while not _is_prime(n) or n in out.values():
            n += 1
        out[key] = n
    return out


WALL_TYPE = ATOM_TYPES["wall"]
#: The columns of every dump the decks write.
DUMP_COLUMNS = "id type x y z vx vy vz radius"


def _deck_z(z: float) -> str:
    """A height in LIGGGHTS's coordinates."""
    return deck_number(z + Z_OFFSET)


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


def _resumed_head(settings: dict, restart: str) -> list[str]:
    """Deck start from a restart file (it holds the box, the particles, their contacts and
    the mesh fixes' state), then what it does not hold: materials and contact model."""
    return [
        "atom_modify map array",
        "processors 1 1 1",
        f"read_restart {restart}",
        "newton off",
        "communicate single vel yes",
        *physics_lines(settings),
    ]


def _walls(names: list[str], stressed: tuple[str, ...] = ()) -> list[str]:
    """Static meshes, the piston (with its force), and the one mesh wall fix listing all;
    the static meshes in ``stressed`` also sum the force the particles put on them."""
    lines = [
        f"fix {name} all mesh/surface{'/stress' if name in stressed else ''} "
        f"file meshes/{name}.stl type {WALL_TYPE} curvature_tolerant yes"
        for name in names
        if name != "piston"
    ]
    lines.append(f"fix piston all mesh/surface/stress file meshes/piston.stl type {WALL_TYPE}")
    return lines + [
        f"fix walls all wall/gran {PAIR_STYLE} mesh n_meshes {len(names)} meshes {' '.join(names)}"
    ]


def _thermo(every: int, settings: dict, stressed: tuple[str, ...] = ()) -> list[str]:
    """Integrator, time-step check and thermo output: counts, the piston's axial force
    (``fz``) and each stressed mesh's (``fz_<mesh>``)."""
    forces = [f"variable fz_{name} equal f_{name}[3]" for name in stressed]
    columns = "".join(f" v_fz_{name}" for name in stressed)
    return [
        "fix integrate all nve/sphere",
        f"fix ts all check/timestep/gran {every} "
        f"{deck_number(settings['rayleigh_fraction'] * 1.0001)} 1.0",
        "group am type 1",
        "group bc type 2",
        "variable n_am equal count(am)",
        "variable n_bc equal count(bc)",
        "variable fz equal f_piston[3]",
        *forces,
        f"thermo_style custom step time atoms ke v_n_am v_n_bc v_fz{columns} f_ts[1] f_ts[3] cpu",
        f"thermo {every}",
        "thermo_modify lost ignore norm no flush yes",
    ]


def render_insertion_deck(settings: dict, protocol: Protocol, layout: dict, seed: int = 0) -> str:
    """Stage 1: insert the loose premixed plug in the barrel and the cone (lid closed);
    ``seed`` picks the packing realization (``insertion_seeds``)."""
    die, m = protocol.die, settings["materials"]
    seeds = insertion_seeds(seed)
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
            f"fix template_{key} all particletemplate/sphere {seeds[key]} atom_type "
            f"{ATOM_TYPES[ptype]} density constant {deck_number(m['density'][ptype])} "
            f"radius constant {deck_number(m['diameter'][ptype] / 2)} volume_limit 1e-24"
        )
    lines += [
        # number fractions: the formulation's volume fractions (MODEL.md)
        f"fix dist all particledistribution/discrete/numberbased {seeds['dist']} 2 "
        f"template_am {deck_number(f_am)} template_bc {deck_number(f_bc)}",
        f"region plug_barrel cylinder z 0.0 0.0 {deck_number(die.r_barrel - inset)} "
        f"{_deck_z(die.cone_height)} {_deck_z(layout['z_plug_top'])} units box "
        "volume_limit 1e-24",
        f"region plug_cone cone z 0.0 0.0 {deck_number(die.r_outlet - inset)} "
        f"{deck_number(die.r_barrel - inset)} {_deck_z(inset)} {_deck_z(die.cone_height)} "
        "units box volume_limit 1e-24",
    ]
    for region in ("barrel", "cone"):
        lines.append(
            f"fix plug_{region} all insert/pack seed {seeds[region]} distributiontemplate dist "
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
    segment: Segment,
    thermo_every: int,
    frames: tuple[str, int] | None = None,
    stressed: tuple[str, ...] = (),
) -> str:
    """One segment of the piston's motion phases (``segments.plan_segments``): read
    ``plug.data`` (the first) or the restart of the one before, run to its last step with
    the piston at the phase's velocity (0: at rest), write its restart and, where it ends
    a phase, ``dumps/<phase>.dump`` (the last also ``dumps/final.dump``), each under its
    temporary name. ``frames = (phase, every)`` dumps ``dumps/frame_<step>.dump`` during
    that phase; the static meshes in ``stressed`` report their axial force."""
    restart_in = segment.restart_in
    lines = (
        _head(settings, "read_data plug.data")
        if restart_in is None
        else _resumed_head(settings, restart_in)
    )
    lines += _walls(layout["meshes"], stressed)
    lines += _thermo(thermo_every, settings, stressed)
    lines.append(f"# {segment.phase}: segment {segment.index + 1} of {segment.count}")
    if segment.velocity:
        # the same fix ID in every segment of the phase: a restart carries its motion on
        lines.append(
            f"fix move_{segment.phase} all move/mesh mesh piston linear 0.0 0.0 "
            f"{deck_number(segment.velocity)}"
        )
    if frames and frames[0] == segment.phase:
        lines.append(f"dump frames all custom {frames[1]} dumps/frame_*.dump {DUMP_COLUMNS}")
    lines += [f"run {segment.end} upto", f"write_restart {part_name(segment.restart_out)}"]
    lines += [f"write_dump all custom {part_name(name)} {DUMP_COLUMNS}" for name in segment.dumps]
    return "\n".join(lines) + "\n"


def write_data(path: Path, snap: dict, box: list[float], densities: dict[str, float]) -> None:
    """A LIGGGHTS ``read_data`` file (atom_style granular) of particles at rest; ``snap`` in the
    die's coordinates (die exit at z = 0), ``box`` in LIGGGHTS's."""
    density = {ATOM_TYPES[k]: v for k, v in densities.items()}
    lines = [
        "LIGGGHTS data file: the compacted plug (cathode_dem.invariance)",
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
            f"{deck_number(density[int(t)])} {deck_number(x[0])} {deck_number(x[1])} "
            f"{_deck_z(x[2])}"
        )
    write_text(path, "\n".join(lines) + "\n")
