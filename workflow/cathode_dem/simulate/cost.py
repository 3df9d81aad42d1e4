"""A case's predicted cost and its cluster request, from its run plan.

``snakemake -n`` shows the prediction for every case (``budget``), the simulate rule
asks the cluster for it (``cluster_request``) and ``run.json`` sets it beside the
measured cost (``outputs``).
"""

from __future__ import annotations

import math

from cathode_dem.io import read_json

#: Single-core throughput of this contact model in a filled default extruder, with the
#: load of the laptop study (two cases at a time, one per core, nothing else running):
#: 1.4e6 particle-steps per second, between the whole-run rates of cases A (1.50e6) and C
#: (1.34e6) run so from the packed start on 2026-12-22 (AMD EPYC, 2 vCPUs). A segment's
#: rate falls as the paste compacts (2.3e6 in a fresh start's first segment, 1.2-1.3e6
#: at a fill of 0.57), and the shared machine varies by ~30 % from night to night.
PARTICLE_STEPS_PER_SECOND = 1.4e6

#: Single-core throughput by stiffness divisor, each measured on a flowing state: at
#: D = 1e6, ``PARTICLE_STEPS_PER_SECOND`` (the study's screw length at D = 1e6 ran at
#: 1.36e6 on a quiet core); at the paper preset's D = 1000, 1.73e6 on the study's screw
#: length after 0.2 revolution continued at the paper preset's moduli, time step and
#: skin (``bench/paper_throughput.py``, 2026-12-25, quiet machine; 4.9 against 6.8
#: neighbours per particle and 25 against 137 neighbour builds in 2508 steps). A plan
#: takes the rate measured at the divisor nearest to its own (in log).
RATE_BY_DIVISOR = {1e6: PARTICLE_STEPS_PER_SECOND, 1e3: 1.73e6}

#: What each rank beyond the first adds to a case's throughput, by the case's particles
#: (a plan takes the count nearest to its own, in log): the default's case E (6.2e4)
#: alone on both cores ran 1.31-1.38 times faster on 2 ranks than on 1 (docs/notes,
#: 2026-12-24, case E's first segments); the study's screw length (2.35e5) 1.94-1.96
#: times on a quiet machine, at either physics (``bench/paper_throughput.py``).
EFFICIENCY_BY_PARTICLES = {6.2e4: 0.35, 2.35e5: 0.95}

#: The fullest brick over the mean of ``processors 1 1 N`` on the study's screw length
#: after 0.1 revolution, from positions (docs/notes, 2026-12-24, the study's screw
#: length). LIGGGHTS here has no load balancing, so ``N`` over it caps the speed-up.
IMBALANCE = {1: 1.0, 2: 1.04, 16: 2.26, 32: 2.38, 64: 2.39, 128: 2.43}


def _nearest_in_log(table: dict[float, float], value: float) -> float:
    return table[min(table, key=lambda k: abs(math.log(k / value)))]


def single_core_rate(plan: dict) -> float:
    """Particle-steps per second of one core, measured at the plan's stiffness divisor."""
    return _nearest_in_log(RATE_BY_DIVISOR, plan["reductions"]["stiffness_divisor"])


def imbalance(ranks: int) -> float:
    """``IMBALANCE`` at ``ranks``, linear in log ranks between the counts measured (the
    largest beyond them)."""
    counts = sorted(IMBALANCE)
    if ranks >= counts[-1]:
        return IMBALANCE[counts[-1]]
    upper = next(n for n in counts if n >= ranks)
    lower = max(n for n in counts if n <= ranks)
    if upper == lower:
        return IMBALANCE[upper]
    f = math.log(ranks / lower) / math.log(upper / lower)
    return IMBALANCE[lower] + f * (IMBALANCE[upper] - IMBALANCE[lower])


def speedup(ranks: int, particles: float) -> float:
    """A case's speed-up on ``ranks``: each rank beyond the first adds the efficiency
    measured nearest its particle count, at most ``ranks`` over the grid's imbalance."""
    linear = 1 + _nearest_in_log(EFFICIENCY_BY_PARTICLES, particles) * (ranks - 1)
    return min(linear, ranks / imbalance(ranks))


#: Resident memory of LIGGGHTS per particle a rank holds (its own and its ghosts): 312 MB
#: for the study's 2.2e5-particle packed start on one rank, 200-205 MB per rank for
#: 1.14e5 each on two ranks, flowing (docs/notes, 2026-12-24 and 2026-12-25, the study's
#: screw length), each less ``RANK_BASE_MB``.
MB_PER_PARTICLE = 1.3e-3

#: A LIGGGHTS rank's memory before particles: 63 MB holding the reduction check's
#: ~4900-particle plug.
RANK_BASE_MB = 60.0

#: The Python driver of a simulate job: 294-309 MB at its peak, packing the study's
#: 2.2e5-particle start.
DRIVER_MB = 400.0

#: Room above the measured memory: contact histories grow as the paste compacts, and a
#: cluster job killed for memory loses its allocation.
MEMORY_MARGIN = 1.5


def estimate_cost(plan: dict) -> dict:
    """Predicted cost of a case at its maximum length, and its cluster request.

    The particle count is what the modelled free volume, the flood feed's layer in the
    throat and the filament tube hold at the feed packing; the throughput is the
    single-core rate measured at the plan's stiffness divisor (``single_core_rate``),
    times the ranks' ``speedup``. Returns the particles (and their parts), steps,
    particle-steps and predicted seconds, and the request: runtime (minutes, with a
    margin) and memory (MB, ``memory_mb``).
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
    particle_steps_per_second = single_core_rate(plan)
    seconds = particles * steps / (particle_steps_per_second * speedup(ranks, particles))
    return {
        "particles": particles,
        "particles_by_part": parts,
        "steps": steps,
        "steps_per_revolution": next(iter(plan["screws"].values()))["period"] / plan["dt"],
        "particle_steps": particles * steps,
        "seconds": seconds,
        "particle_steps_per_second": particle_steps_per_second,
        "runtime_minutes": max(10, math.ceil(1.5 * seconds / 60.0) + 5),
        "mem_mb": max(1000, math.ceil(memory_mb(plan, particles))),
    }


def ghost_share(plan: dict) -> float:
    """Ghost particles over owned ones under the plan's ``processors`` grid: each cut
    axis adds, per subdomain, two layers one interaction cutoff (the largest diameter
    plus the neighbour skin) thick."""
    grid = [int(n) for n in plan["processors"].split()]
    box = plan["box"]
    cutoff = max(plan["materials"]["diameter"].values()) + plan["neighbor_skin"]
    return sum(
        2.0 * cutoff * n / (box[2 * axis + 1] - box[2 * axis])
        for axis, n in enumerate(grid)
        if n > 1
    )


def memory_mb(plan: dict, particles: float) -> float:
    """Predicted memory of a simulate job (MB): the driver, each rank's base and the
    particles with their ghosts at ``MB_PER_PARTICLE``, times ``MEMORY_MARGIN``."""
    ranks = plan["mpi_ranks"]
    held = particles * (1.0 + ghost_share(plan))
    return MEMORY_MARGIN * (DRIVER_MB + ranks * RANK_BASE_MB + MB_PER_PARTICLE * held)


def cluster_request(plan_path: str, attempt: int) -> dict:
    """Runtime (minutes) and memory (MB) of the simulate job, growing with the retry attempt.

    A retried job resumes from its restart files, so a longer request per
    attempt lets a walltime-killed case finish.
    """
    cost = estimate_cost(read_json(plan_path))
    return {"runtime": cost["runtime_minutes"] * attempt, "mem_mb": cost["mem_mb"] * attempt}
