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

#: What each rank beyond the first adds to a case's throughput: case E alone on both cores
#: ran 1.31-1.38 times faster on 2 ranks than on 1 (docs/notes, 2026-12-24, case E's first
#: segments). From 16 ranks up the static processor grid alone caps it near 1/2.4
#: (docs/notes, 2026-12-24, the study's screw length), so 0.35 is kept for every count.
PARALLEL_EFFICIENCY = 0.35

#: Resident memory of LIGGGHTS per particle a rank holds (its own and its ghosts): 312 MB
#: for the study's 2.2e5-particle packed start on one rank, 200-205 MB per rank for
#: 1.14e5 each on two ranks, flowing (docs/notes, 2026-12-24 and 2026-12-25, the study's
#: screw length), each less ``RANK_BASE_MB``.
MB_PER_PARTICLE = 1.3e-3

#: A LIGGGHTS rank's memory before particles: 63 MB holding the reduction check's
#: ~4900-particle plug.
RANK_BASE_MB = 60.0

#: The Python driver of a simulate job: 294 MB at its peak, packing the study's
#: 2.2e5-particle start.
DRIVER_MB = 400.0

#: Room above the measured memory: contact histories grow as the paste compacts, and a
#: cluster job killed for memory loses its allocation.
MEMORY_MARGIN = 1.5


def estimate_cost(plan: dict, particle_steps_per_second: float = PARTICLE_STEPS_PER_SECOND) -> dict:
    """Predicted cost of a case at its maximum length, and its cluster request.

    The particle count is what the modelled free volume, the flood feed's layer in the
    throat and the filament tube hold at the feed packing; the throughput is the
    measured single-core rate of this contact model, shared by the ranks at
    ``PARALLEL_EFFICIENCY``. Returns the particles (and their parts), steps,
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
    speedup = 1 + PARALLEL_EFFICIENCY * (ranks - 1)
    seconds = particles * steps / (particle_steps_per_second * speedup)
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
