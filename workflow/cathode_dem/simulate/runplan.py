"""The run plan of one case: every number the deck and the run control need.

``build_plan`` resolves config, the case row and the scaled geometry into one
JSON-ready dict (time step, segment length, feed rates, seeds, screw motion,
reductions and their dimensionless groups), so the deck is a pure rendering
of the plan and ``run.json`` can record exactly what was simulated.
"""

from __future__ import annotations

import math

from cathode_dem.simulate import feed_layer, groups, materials
from cathode_dem.vocabulary import FEEDING_INLETS, PARTICLE_TYPES

#: Config sections the plan reads; a change elsewhere never reruns a simulation.
PLAN_CONFIG_KEYS = (
    "study",
    "formulation",
    "materials",
    "contact",
    "cohesion",
    "cohesion_criterion",
    "reductions",
    "feed",
    "simulation",
    "steady_state",
)


def _seed(base: int, offset: int) -> int:
    """A prime > 10000 derived deterministically from the study seed (LIGGGHTS wants primes)."""
    n = 10007 + (abs(int(base)) * 7919 + offset * 104729) % 900000
    while not _is_prime(n):
        n += 1
    return n


def _is_prime(n: int) -> bool:
    if n < 2 or n % 2 == 0:
        return n == 2
    return all(n % k for k in range(3, int(math.isqrt(n)) + 1, 2))


def time_share(cycle_segments: int, ptype: str, formulation) -> float:
    """Share of a sequential-feeding cycle during which ``ptype`` is fed."""
    phi = formulation.am_volume_fraction
    fed = sum(
        feed_schedule("sequential", k, cycle_segments, phi)[ptype == "BC"]
        for k in range(cycle_segments)
    )
    return fed / cycle_segments


def feed_schedule(strategy: str, segment: int, cycle_segments: int, am_volume_fraction: float):
    """Which powders are fed in ``segment``: (feed_am, feed_bc) as 0/1.

    Premix and side-by-side feed both powders always. Sequential feeding uses
    cycles of ``cycle_segments`` segments, BC first then AM; the BC part of a cycle
    (``bc_segments``) spends a share equal to BC's volume fraction on BC.
    """
    if strategy != "sequential":
        return 1, 1
    return (
        (0, 1)
        if segment % cycle_segments < bc_segments(cycle_segments, am_volume_fraction)
        else (1, 0)
    )


def bc_segments(cycle_segments: int, am_volume_fraction: float) -> int:
    """Segments of a sequential cycle that feed BC: BC's volume share of it, at least one
    and at most all but one."""
    n_bc = math.floor(cycle_segments * (1.0 - am_volume_fraction) + 0.5)
    return max(1, min(cycle_segments - 1, n_bc))


def segment_feed(plan: dict, segment: int, before: list[dict] | None = None) -> tuple[int, int]:
    """Which powders ``segment`` of the plan's case feeds: (feed_am, feed_bc) as 0/1.

    The strategy's schedule (``feed_schedule``). Under ``feed.hold_formulation_within``
    the feed also holds back the powder that is ahead, judged by AM's share of the solid
    volume fed in the segments ``before`` this one against the formulation's, so that a
    flood feed whose powders do not enter alike (a BC sphere finds a hole in a full
    layer where an AM sphere does not) still takes in the formulation, as the lab's
    gravimetric feeders deliver it. A simultaneous feed (premix, side by side) more than
    the tolerance above the formulation offers only BC, more than it below only AM, and
    keeps holding until the share crosses the formulation (a hold released at the band's
    edge would keep the fed share at that edge: a segment offering both takes in the
    powder that was ahead). A sequential feed keeps its cycle and its order and moves
    the cycle's switch from BC to AM (``_held_sequential_feed``).
    """
    feeding = plan["feeding"]
    cycle = plan["sequential_cycle_segments"]
    target = plan["formulation"]["am_volume_fraction"]
    am, bc = feed_schedule(feeding, segment, cycle, target)
    hold = plan["feed_hold_formulation_within"]
    if hold is None or not before:
        return am, bc
    fed = {t: sum(s["mass_in"][t] for s in before) for t in PARTICLE_TYPES}
    share = materials.am_volume_fraction_of(fed, plan["materials"]["density"])
    if share is None:
        return am, bc
    if feeding == "sequential":
        return _held_sequential_feed(plan, segment, before, fed, hold)
    if abs(share - target) > hold:
        return (0, bc) if share > target else (am, 0)
    latest = before[-1]["feed"]
    if latest["AM"] and not latest["BC"] and share < target:
        return am, 0
    if latest["BC"] and not latest["AM"] and share > target:
        return 0, bc
    return am, bc


def _held_sequential_feed(
    plan: dict, segment: int, before: list[dict], fed: dict[str, float], hold: float
) -> tuple[int, int]:
    """A held sequential feed: each cycle one BC band, then one AM band, whose switch
    falls where the cycle ends nearest the formulation (``fed``: each powder's mass fed
    in the segments ``before``, not all zero).

    A cycle that has offered AM offers AM to its end. Before that, each choice (BC now
    and AM for the rest of the cycle, or AM from now on) is projected to AM's share of
    all that will have been fed at the cycle's end, each segment taking in what the
    latest segment offering that powder took in. A powder not yet offered is projected
    at the volume the other powder's latest segment took in (the screws take in a
    volume, whichever powder fills it), at most its own offer; its offer before either
    was offered. The schedule's choice stands while its projection is within ``hold`` of the
    formulation; otherwise the nearer one is taken. Intake at the schedule's rates keeps
    the schedule; a flood feed whose BC enters faster than its AM gets a shorter BC
    band. The bands keep the cycle's period, so the steady state still judges whole
    cycles.
    """
    cycle = plan["sequential_cycle_segments"]
    target = plan["formulation"]["am_volume_fraction"]
    position = segment % cycle
    if position and any(s["feed"]["AM"] for s in before[-position:]):
        return 1, 0
    per_segment = plan["segment_steps"] * plan["dt"]
    density = plan["materials"]["density"]
    latest = {}  # each offered powder's intake in the latest segment offering it
    for ptype in PARTICLE_TYPES:
        offering = [s for s in before if s["feed"][ptype]]
        if offering:
            latest[ptype] = offering[-1]["mass_in"][ptype]
    intake = {}
    for ptype, other in zip(PARTICLE_TYPES, reversed(PARTICLE_TYPES), strict=True):
        offer = plan["feed"][ptype]["mass_rate"] * per_segment
        if ptype in latest:
            intake[ptype] = latest[ptype]
        elif other in latest:
            intake[ptype] = min(offer, latest[other] / density[other] * density[ptype])
        else:
            intake[ptype] = offer
    am_after = cycle - position - 1  # AM segments after this one

    def miss(bc_now: bool) -> float:
        """How far the cycle's end lands from the formulation after this choice."""
        end = {
            "AM": fed["AM"] + (am_after + (not bc_now)) * intake["AM"],
            "BC": fed["BC"] + bc_now * intake["BC"],
        }
        return abs(materials.am_volume_fraction_of(end, density) - target)

    scheduled = position < bc_segments(cycle, target)
    bc_now = scheduled if miss(scheduled) <= hold else miss(True) < miss(False)
    return (0, 1) if bc_now else (1, 0)


def times_revolutions_per_second(value: float, rpm: float) -> float:
    """``value`` times the screws' revolutions per second at ``rpm`` (the one rpm / 60).

    A quantity per revolution (volume conveyed, angle turned) becomes one per
    second; a time in seconds becomes screw revolutions.
    """
    return value * rpm / 60.0


def simulated_time(plan: dict, steps: int) -> float:
    """Simulated seconds in ``steps`` time steps of the plan."""
    return steps * plan["dt"]


def revolutions(plan: dict, steps: int) -> float:
    """Screw revolutions in ``steps`` time steps of the plan."""
    return float(times_revolutions_per_second(simulated_time(plan, steps), plan["rpm"]))


def needs_soft_particles(sim: materials.SimulatedMaterials) -> bool:
    """Does LIGGGHTS need ``soft_particles yes`` (a Young's modulus below 5e6 or above 1e9 Pa)?"""
    return min(sim.youngs_modulus.values()) < 5e6 or max(sim.youngs_modulus.values()) > 1e9


def neighbor_skin(sim_cfg: dict, sim: materials.SimulatedMaterials) -> float:
    """Neighbour-list skin: ``neighbor_skin_bc_diameters`` BC diameters."""
    return sim_cfg["neighbor_skin_bc_diameters"] * sim.diameter["BC"]


def build_plan(config: dict, case: dict, geometry: dict) -> dict:
    """Resolve one case into its run plan (see module docstring)."""
    study = config["study"]
    sim_cfg = config["simulation"]
    feed_cfg = config["feed"]
    formulation = materials.config_formulation(config)
    sim = materials.config_materials(config, case["cohesion"])
    dt, t_rayleigh, limiting = materials.time_step(sim, sim_cfg["rayleigh_fraction"])
    rpm = float(case["rpm"])
    period = 60.0 / rpm
    # Segments and the limit are counted in screw revolutions, so a slower case gets
    # the same number of turns (and proportionally more simulated time).
    segment_time = sim_cfg["segment_revolutions"] * period
    segment_steps = max(1, round(segment_time / dt))
    thermo_every = max(1, round(segment_steps / sim_cfg["thermo_per_segment"]))
    segment_steps = thermo_every * sim_cfg["thermo_per_segment"]
    segment_time = segment_steps * dt
    max_time = sim_cfg["max_revolutions"] * period
    # Segments are whole steps long, so slightly shorter or longer than asked;
    # a shortfall under 10 % of a segment does not add a segment.
    max_segments = max(1, math.ceil(max_time / segment_time - 0.1))

    capacity = conveying_capacity(geometry["scaled"], rpm)
    solid_rate = feed_solid_rate(feed_cfg, geometry["volumes"]["free_volume"], capacity)
    strategy = case["feeding"]
    inlets = geometry["inlets"]
    volume_share = {"AM": formulation.am_volume_fraction, "BC": formulation.bc_volume_fraction}
    feed = {}
    for ptype in PARTICLE_TYPES:
        inlet = FEEDING_INLETS[strategy][ptype]
        block = feed_layer.inlet_block(
            inlets[inlet]["block"], feed_cfg, sim.diameter["AM"], geometry
        )
        cut_out = feed_layer.exclusions(block, feed_cfg, geometry)
        open_share = feed_layer.open_fraction(block, cut_out)
        share = volume_share[ptype]
        if strategy == "sequential":
            # One powder at a time, at the rate that gives its volume fraction over a cycle.
            share /= time_share(feed_cfg["sequential_cycle_segments"], ptype, formulation)
        mass_rate = solid_rate * share * sim.density[ptype]
        particle_volume = math.pi / 6.0 * sim.diameter[ptype] ** 3
        velocity = _feed_velocity(block, open_share, solid_rate * share, feed_cfg)
        feed[ptype] = {
            "block": block,
            "exclusions": cut_out,
            "open_fraction": open_share,
            "mass_rate": mass_rate,
            "volume_rate": solid_rate * share,
            "insert_every": _insert_every(
                block, open_share, solid_rate * share, particle_volume, dt, velocity, feed_cfg
            ),
            "velocity": velocity,
        }

    block_top = max(f["block"][5] for f in feed.values())
    lid_z = feed_layer.lid_height(feed_cfg, block_top, geometry)
    layer_top = block_top if lid_z is None else lid_z
    crammer = feed_crammer(config, sim, case["cohesion"], geometry, layer_top, volume_share)
    contact = config["contact"]
    plan = {
        "study": study["name"],
        "case": case["case"],
        "feeding": strategy,
        "cohesion": case["cohesion"],
        "rpm": rpm,
        "processors": f"1 1 {int(sim_cfg['mpi_ranks'])}",
        "mpi_ranks": int(sim_cfg["mpi_ranks"]),
        "box": geometry["box"],
        "wall_meshes": sorted(geometry["meshes"]),
        # the axis LIGGGHTS turns each screw about carries its sense; "sense" itself signs
        # the snapshots' angles about the geometry's own (unsigned) axis
        "screws": {
            name: {
                "origin": s["origin"],
                "axis": [c * s["sense"] for c in s["axis"]],
                "sense": s["sense"],
                "period": period,
            }
            for name, s in geometry["screws"].items()
        },
        "soft_particles": needs_soft_particles(sim),
        "neighbor_skin": neighbor_skin(sim_cfg, sim),
        "gravity": sim.gravity,
        "dt": dt,
        "rayleigh_time": t_rayleigh,
        "rayleigh_fraction": sim_cfg["rayleigh_fraction"],
        "rayleigh_limiting_type": limiting,
        "segment_steps": segment_steps,
        "segment_time": segment_time,
        "thermo_every": thermo_every,
        "max_segments": max_segments,
        "max_time": max_time,
        "max_revolutions": sim_cfg["max_revolutions"],
        "feed_packing_fraction": feed_cfg["packing_fraction"],
        "free_volume": geometry["volumes"]["free_volume"],
        # None for a geometry.json written before the die's area was recorded
        "die_projected_area": geometry["volumes"].get("die_projected_area"),
        "feed_inlet_base": feed_cfg["inlet_base"],
        "feed_lid_z": lid_z,
        "feed_crammer": crammer,
        "feed_hold_formulation_within": feed_cfg.get("hold_formulation_within"),
        "feed_layer_volume": feed_layer.layer_volume(feed_cfg, geometry, layer_top),
        "filament_volume": geometry["volumes"]["filament_volume"],
        # the modelled free volume (barrel and die less the screws) lies between these planes
        "fill_region": {
            "zlo": geometry["scaled"]["z_outlet"],
            "zhi": geometry["scaled"]["z_throat_bottom"],
        },
        "feed_mode": feed_cfg["mode"],
        "conveying_capacity": capacity,
        "feed_solid_rate": solid_rate,
        "feed": feed,
        "sequential_cycle_segments": feed_cfg["sequential_cycle_segments"],
        "formulation": {
            "am_volume_fraction": formulation.am_volume_fraction,
            "bc_volume_fraction": formulation.bc_volume_fraction,
            "am_mass_fraction": formulation.am_mass_fraction,
            "bc_mass_fraction": formulation.bc_mass_fraction,
        },
        "materials": {
            "diameter": sim.diameter,
            "density": sim.density,
            "youngs_modulus": {**sim.youngs_modulus},
            "poisson_ratio": {**sim.poisson_ratio},
            "restitution": contact["restitution"],
            "friction": contact["friction"],
            "rolling_friction": contact["rolling_friction"],
            "cohesion_energy_density": materials.pair_keyed(sim.cohesion_energy_density),
        },
        "seeds": {
            "AM": [_seed(study["seed"], k) for k in (1, 2, 3, 4)],
            "BC": [_seed(study["seed"], k) for k in (5, 6, 7, 8)],
        },
        "prefill": _prefill(
            feed_cfg["prefill"],
            geometry,
            formulation,
            strategy,
            feed,
            (feed_cfg["sequential_cycle_segments"], sim_cfg["segment_revolutions"]),
        ),
        "filament_support": filament_support(
            sim_cfg["filament_support"],
            geometry,
            sim.gravity,
            config["materials"]["BC"]["diameter"],
        ),
        "steady_state": config["steady_state"],
        "lost_fraction_limit": sim_cfg["lost_fraction_limit"],
        "snapshot_every_segments": sim_cfg["snapshot_every_segments"],
        "reductions": groups.reduction_report(
            config,
            sim,
            geometry,
            times_revolutions_per_second(2.0 * math.pi, rpm),
            max(f["velocity"] for f in feed.values()),
            None if crammer is None else crammer["pressure"],
        ),
    }
    plan["reductions"]["initial_state"] = initial_state_record(plan["prefill"])
    return plan


def feed_crammer(
    config: dict,
    sim: materials.SimulatedMaterials,
    cohesion: str,
    geometry: dict,
    layer_top: float,
    volume_share: dict[str, float],
) -> dict | None:
    """The crammer of ``feed.crammer_pressure_over_strength`` (``feed_layer.crammer``) on
    the layer from the cut plane to ``layer_top``: the Rumpf strength, from the BC-BC
    pull-off force at the preset's reduction and the feed's packing, of a paste of the
    set ``feed.crammer_strength_of`` (null: the case's own ``cohesion``, whose
    materials ``sim`` holds)."""
    feed_cfg = config["feed"]
    if feed_cfg.get("crammer_pressure_over_strength") is None:
        return None
    strength_of = feed_cfg.get("crammer_strength_of") or cohesion
    if strength_of != cohesion:
        sim = materials.config_materials(config, strength_of)
    bc_r = sim.radius["BC"]
    pull_off = materials.pull_off_force(
        sim.cohesion_energy_density[("BC", "BC")],
        sim.e_star("BC", "BC"),
        materials.reduced_radius(bc_r, bc_r),
    )
    strength = materials.rumpf_strength(
        feed_cfg["packing_fraction"],
        config["cohesion_criterion"]["coordination_number"],
        pull_off,
        sim.diameter["BC"],
    )
    solid_density = sum(volume_share[t] * sim.density[t] for t in PARTICLE_TYPES)
    return feed_layer.crammer(
        feed_cfg["crammer_pressure_over_strength"],
        strength,
        [*geometry["box"][:4], geometry["scaled"]["z_throat_bottom"], layer_top],
        feed_layer.throat_volume(geometry, layer_top),
        solid_density * feed_cfg["packing_fraction"],
    ) | {"strength_of": strength_of}


def filament_support(kind: str, geometry: dict, gravity: float, margin: float) -> dict:
    """How the extrudate below the die exit is held (``simulation.filament_support``).

    ``hanging``: the filament hangs from the die in the open tube, its weight pulling it
    out. ``belt``: the weight of everything below the die exit is carried, as the lab's
    conveyor belt carries the extrudate it moves away: LIGGGHTS adds each particle's
    weight back upward inside the tube (and ``margin``, one BC diameter, past its end,
    where the outlet face deletes it), so only the die's push moves the filament.
    """
    if kind == "hanging":
        return {"kind": "hanging"}
    scaled = geometry["scaled"]
    return {
        "kind": "belt",
        "gravity": gravity,
        "cylinder": filament_cylinder(
            geometry, 1.0, scaled["z_filament_end"] - margin, scaled["z_outlet"]
        ),
    }


def filament_cylinder(geometry: dict, radius_share: float, zlo: float, zhi: float) -> dict:
    """A z-cylinder on the filament tube's axis, ``radius_share`` of its radius, zlo to zhi."""
    fil = geometry["filament"]
    return {
        "x": fil["origin"][0],
        "y": fil["origin"][1],
        "radius": fil["radius"] * radius_share,
        "zlo": zlo,
        "zhi": zhi,
    }


def initial_state_record(prefill: dict | None) -> dict:
    """What a fresh start begins with, as run.json states it under ``reductions``."""
    if prefill is None:
        return {"region": "none", "what": "an empty extruder, as the study started"}
    if prefill["region"] == "extruder":
        return {
            "region": "extruder",
            "solid_fraction_asked": prefill["volume_fraction"],
            "layout": prefill["layout"]["feeding"],
            "what": "barrel and die, less the screws, packed the way the case feeds them; "
            "the filament tube empty. Skips the study's filling transient: the screws "
            "convey a filled channel from the first step",
        }
    return {
        "region": prefill["region"],
        "solid_fraction": sum(prefill["volume_fraction"].values()),
        "layout": "premix",
        "what": "a premixed plug in the die and filament tube; the screws start empty",
    }


def _prefill(
    cfg: dict, geometry: dict, formulation, strategy: str, feed: dict, cycle: tuple[int, float]
) -> dict | None:
    """The particles a fresh start begins with, or None (an empty extruder, the study's start).

    ``die_and_filament``: a plug of premixed paste in the die and filament tube (a cylinder
    of the outlet radius, which fits inside the converging die), inserted by LIGGGHTS.
    ``extruder``: the modelled free volume (barrel and die, less the screws) packed the way
    the case feeds it (``initial_state``), read by LIGGGHTS from a data file; the filament
    tube starts empty. ``cycle``: a sequential feed's segments per cycle and revolutions
    per segment.
    """
    if cfg["region"] == "none":
        return None
    scaled = geometry["scaled"]
    phi = cfg["volume_fraction"]
    if cfg["region"] == "extruder":
        box = geometry["box"]
        layout: dict = {"feeding": strategy}
        if strategy == "sequential":
            # one feeding cycle lays one band per pitch conveyed in its revolutions
            segments, segment_revolutions = cycle
            layout.update(
                band_period=scaled["pitch_cut"] * segments * segment_revolutions,
                bc_share=time_share(segments, "BC", formulation),
                z_reference=scaled["z_outlet"],
            )
        elif strategy == "side_by_side":
            block = feed["AM"]["block"]
            layout["am_side_x"] = 0.5 * (block[0] + block[1])
        return {
            "region": "extruder",
            "volume_fraction": phi,
            "am_volume_fraction": formulation.am_volume_fraction,
            "layout": layout,
            "box": [*box[:4], scaled["z_outlet"], scaled["z_throat_bottom"]],
        }
    return {
        "region": cfg["region"],
        "cylinder": filament_cylinder(
            geometry,
            0.98,
            scaled["z_filament_end"] + 0.01 * geometry["filament"]["length"],
            scaled["z_die_top"],
        ),
        "volume_fraction": {
            "AM": phi * formulation.am_volume_fraction,
            "BC": phi * formulation.bc_volume_fraction,
        },
    }


def _feed_velocity(block, open_share, volume_rate, feed_cfg) -> float:
    """Insertion speed: the configured one, or faster when the inlet needs it to pass the rate.

    Each batch fills ``batch_fill_fraction`` of the block's open part (``open_share`` of
    it, outside cut-out cones) and must leave it before the next batch arrives, so the
    stream needs volume_rate / (fraction * open area).
    """
    area = (block[1] - block[0]) * (block[3] - block[2]) * open_share
    return max(feed_cfg["velocity"], volume_rate / (feed_cfg["batch_fill_fraction"] * area))


def _insert_every(block, open_share, volume_rate, particle_volume, dt, velocity, feed_cfg) -> int:
    """Steps between insertion batches.

    A batch fills at most ``batch_fill_fraction`` of the inlet block's open part, and
    the previous batch has moved a quarter of the block height before the next
    arrives, so the feed is a stream rather than a few large slugs; a batch
    holds at least one particle.
    """
    block_volume = (
        (block[1] - block[0]) * (block[3] - block[2]) * (block[5] - block[4]) * open_share
    )
    by_volume = feed_cfg["batch_fill_fraction"] * block_volume / (volume_rate * dt)
    by_motion = 0.25 * (block[5] - block[4]) / (velocity * dt)
    at_least_one = math.ceil(particle_volume / (volume_rate * dt))
    return max(1, at_least_one, int(min(by_volume, by_motion)))


def conveying_capacity(scaled: dict, rpm: float) -> float:
    """Volume per second both modelled screws convey as a plug filling their channels.

    Channel cross-section at the cut end (annulus between root and flight tip, less
    the flight land) times one pitch per revolution: an upper bound of the drag flow.
    """
    area = (
        math.pi
        / 4.0
        * (scaled["screw_tip_diameter_cut"] ** 2 - scaled["screw_root_diameter_cut"] ** 2)
    )
    open_share = 1.0 - scaled["flight_width_feed"] / scaled["pitch_feed"]
    return times_revolutions_per_second(2.0 * area * open_share * scaled["pitch_cut"], rpm)


def feed_solid_rate(feed_cfg: dict, free_volume: float, capacity: float) -> float:
    """Solid volume per second the feeders offer.

    ``flood``: ``flood_factor`` times what the screws can take as a packed plug; at
    1 or more the throat stays full and the screws take what they convey (surplus
    finds no room in the inlet blocks and is not inserted), below 1 the screws are
    starve-fed at that share of their capacity, as gravimetric feeders run a twin-screw
    extruder. ``metered``: a packed volume equal to the free volume arrives in
    ``fill_time`` (one pass into an empty extruder).
    """
    if feed_cfg["mode"] == "flood":
        return feed_cfg["flood_factor"] * feed_cfg["packing_fraction"] * capacity
    return feed_cfg["packing_fraction"] * free_volume / feed_cfg["fill_time"]


#: Single-core throughput of this contact model in a filled default extruder, with the
#: load of the laptop study (two cases at a time, one per core, nothing else running):
#: 1.4e6 particle-steps per second, between the whole-run rates of cases A (1.50e6) and C
#: (1.34e6) run so from the packed start on 2026-12-22 (AMD EPYC, 2 vCPUs). A segment's
#: rate falls as the paste compacts (2.3e6 in a fresh start's first segment, 1.2-1.3e6
#: at a fill of 0.57), and the shared machine varies by ~30 % from night to night.
PARTICLE_STEPS_PER_SECOND = 1.4e6


def estimate_cost(plan: dict, particle_steps_per_second: float = PARTICLE_STEPS_PER_SECOND) -> dict:
    """Predicted cost of a case at its maximum length, and its cluster request.

    The particle count is what the modelled free volume, the flood feed's layer in the
    throat and the filament tube hold at the feed packing; the throughput is the
    measured single-core rate of this contact model, shared by the ranks (scaling
    taken as 70 % efficient). Returns the particles (and their parts), steps,
    particle-steps and predicted seconds, and the request: runtime (minutes, with a
    margin) and memory (MB).
    """
    d = plan["materials"]["diameter"]
    phi = plan["formulation"]["am_volume_fraction"]
    mean_volume = 1.0 / (
        phi / (math.pi / 6 * d["AM"] ** 3) + (1 - phi) / (math.pi / 6 * d["BC"] ** 3)
    )
    per_volume = plan["feed_packing_fraction"] / mean_volume
    parts = {
        "extruder": plan["free_volume"] * per_volume,
        "feed_layer": plan["feed_layer_volume"] * per_volume,
        "filament": plan["filament_volume"] * per_volume,
    }
    particles = sum(parts.values())
    steps = plan["max_segments"] * plan["segment_steps"]
    ranks = plan["mpi_ranks"]
    seconds = particles * steps / (particle_steps_per_second * (1 + 0.7 * (ranks - 1)))
    return {
        "particles": particles,
        "particles_by_part": parts,
        "steps": steps,
        "steps_per_revolution": next(iter(plan["screws"].values()))["period"] / plan["dt"],
        "particle_steps": particles * steps,
        "seconds": seconds,
        "particle_steps_per_second": particle_steps_per_second,
        "runtime_minutes": max(10, math.ceil(1.5 * seconds / 60.0) + 5),
        "mem_mb": max(1000, math.ceil(500 + 2e-3 * particles) * ranks),
    }


def cluster_request(plan_path: str, attempt: int) -> dict:
    """Runtime (minutes) and memory (MB) of the simulate job, growing with the retry attempt.

    A retried job resumes from its restart files, so a longer request per
    attempt lets a walltime-killed case finish.
    """
    from cathode_dem.io import read_json

    cost = estimate_cost(read_json(plan_path))
    return {"runtime": cost["runtime_minutes"] * attempt, "mem_mb": cost["mem_mb"] * attempt}
