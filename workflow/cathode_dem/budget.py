"""What every case will cost, and whether its numbers make sense, before any job runs.

At start-up each case's run plan is built (``runplan.build_plan``) on the
extruder's dimension model (``geometry.build.dimension_model``, no files written). From
the plan come the case's predicted cost (``cost.estimate_cost``: steps,
particles at fill, particle-steps, memory; :func:`property_grid`: the voxels
of its property job) and its predicted overlaps (``groups``, recorded in the
plan) and travel per time step. :func:`check` refuses the first prediction
above the ceilings under ``limits`` in the config, as one ``ConfigError`` line
naming the case, the prediction, the ceiling's key and the keys the user set
that it derives from; :func:`report` is what ``snakemake`` prints per case.
The cost ceilings depend on the machine (``limits.machine``: laptop or
cluster); the overlap and travel limits do not, they are about the physics.
"""

from __future__ import annotations

import math
from pathlib import Path

from cathode_dem import config as config_mod
from cathode_dem.config import ROOT, ConfigError, short_value
from cathode_dem.geometry.build import dimension_model
from cathode_dem.simulate import runplan
from cathode_dem.simulate.cost import estimate_cost
from cathode_dem.simulate.decomposition import MIN_PARTICLES_PER_RANK

#: Memory of the properties job per voxel of its grid: 909 MB maximum RSS for the
#: default's 432 x 96 x 96 grid (3.98e6 voxels; BENCHMARKS.md, "study default",
#: properties), interpreter and both solves included.
BYTES_PER_VOXEL = 230.0
#: The properties job's memory request: its predicted memory times this margin (the
#: prediction is one measured maximum RSS; other packings label a little differently)...
PROPERTIES_MEMORY_MARGIN = 1.25
#: ... and at least this (MB): the interpreter with numpy, scipy and h5py loaded holds
#: 80-200 MB before any grid (BENCHMARKS.md: geometry 83 MB, structure 152 MB), and a
#: small grid's solver state is not proportional to its voxels.
PROPERTIES_MIN_MB = 1000

#: The config keys (prefixes) each prediction derives from, to name the ones a user set.
_TIME_STEP_KEYS = (
    "simulation.rayleigh_fraction",
    "reductions",
    "materials.AM",
    "materials.BC",
    "formulation.components",
)
_STEP_KEYS = (
    "simulation.max_revolutions",
    "simulation.segment_revolutions",
    "simulation.thermo_per_segment",
    *_TIME_STEP_KEYS,
)
_PARTICLE_KEYS = (
    "geometry",
    "feed.packing_fraction",
    "materials.AM.diameter",
    "materials.BC.diameter",
    "formulation",
)
_VOXEL_KEYS = (
    "properties.voxels_per_bc_diameter",
    "properties.resolution_study",
    "materials.BC.diameter",
    "materials.AM.diameter",
    "section.end_margin_diameters",
    "geometry.outlet_diameter",
    "geometry.filament_length_diameters",
)
_OVERLAP_KEYS = (
    "reductions",
    "materials",
    "cohesion",
    "formulation.components",
    "feed",
    "cohesion_criterion.coordination_number",
    "geometry",
    "simulation.gravity",
)
_TRAVEL_KEYS = ("simulation.neighbor_skin_bc_diameters", "feed", "geometry", *_TIME_STEP_KEYS)

#: Cost ceilings under limits.<machine>: prediction key, what it counts, derived from,
#: whether the case's rpm enters. Checked in this order (the total work first).
COSTS = (
    ("particles", "particles at fill", _PARTICLE_KEYS, False),
    ("particle_steps", "particle-steps", (*_STEP_KEYS, *_PARTICLE_KEYS), True),
    ("steps", "steps", _STEP_KEYS, True),
    ("memory_mb", "MB of memory", None, False),  # keys: those of the larger job
    ("voxels", "voxels in the property grid", _VOXEL_KEYS, False),
    ("monte_carlo_points", "Monte Carlo points", ("properties.monte_carlo_points",), False),
)


def property_grid(config: dict) -> dict:
    """The largest voxel grid the properties job labels and solves, and its memory.

    Sized as ``voxels.voxelize`` sizes it: voxels of the BC diameter over the finest
    of ``voxels_per_bc_diameter`` and the resolution study; across, the filament's
    diameter; along, the filament section (less the end margins) less one AM
    diameter (``voxels.voxel_window``: the largest radius at each end).
    """
    p, mats, g = config["properties"], config["materials"], config["geometry"]
    finest = max([p["voxels_per_bc_diameter"], *(p.get("resolution_study") or [])])
    h = mats["BC"]["diameter"] / finest
    am = mats["AM"]["diameter"]
    length = (
        g["filament_length_diameters"] * g["outlet_diameter"]
        - 2.0 * config["section"]["end_margin_diameters"] * am
        - am
    )
    n0 = max(0, math.floor(length / h + 1e-9))
    n1 = math.ceil(g["outlet_diameter"] / h - 1e-9)
    voxels = n0 * n1 * n1
    return {
        "voxels_per_bc_diameter": finest,
        "shape": [n0, n1, n1],
        "voxels": voxels,
        "memory_mb": voxels * BYTES_PER_VOXEL / 1e6,
    }


def properties_request_mb(memory_mb: float, attempt: int = 1) -> int:
    """Memory (MB) the properties job asks for: the predicted ``memory_mb`` with a margin,
    at least :data:`PROPERTIES_MIN_MB`, times the retry ``attempt``."""
    return max(PROPERTIES_MIN_MB, math.ceil(PROPERTIES_MEMORY_MARGIN * memory_mb)) * attempt


def _largest_overlap(reductions: dict) -> tuple[float, str]:
    """The largest predicted overlap over reduced radius of any pair, and what it is."""
    found = [
        (value, f"{pair}, {key.replace('_over_radius', '').replace('_', ' ')}")
        for pair, groups in reductions["dimensionless_groups"].items()
        for key, value in groups.items()
        if key.endswith("_over_radius") or "_over_radius_" in key
        if value is not None
    ]
    return max(found)


def predict(config: dict, cases: list[dict], root: Path = ROOT) -> list[dict]:
    """Each case's predicted cost and overlaps from its run plan (see module docstring)."""
    geometry = dimension_model(config, root)
    grid = property_grid(config)
    out = []
    for case in cases:
        plan = runplan.build_plan(config, case, geometry)
        cost = estimate_cost(plan)
        red = plan["reductions"]
        overlap, overlap_what = _largest_overlap(red)
        speed = max(red["tip_speed"], red["feed_speed"])
        out.append(
            {
                "case": case["case"],
                "rpm": case["rpm"],
                "dt": plan["dt"],
                "mpi_ranks": plan["mpi_ranks"],
                "ranks_key": runplan.ranks_key(config, case["case"]),
                "steps": cost["steps"],
                "particles": cost["particles"],
                "particles_by_part": cost["particles_by_part"],
                "particle_steps": cost["particle_steps"],
                "hours": cost["seconds"] / 3600.0,
                "particle_steps_per_second": cost["particle_steps_per_second"],
                "simulate_memory_mb": cost["mem_mb"],
                "voxels": grid["voxels"],
                "voxel_grid": grid["shape"],
                "properties_memory_mb": grid["memory_mb"],
                "memory_mb": max(cost["mem_mb"], grid["memory_mb"]),
                "monte_carlo_points": config["properties"]["monte_carlo_points"],
                "overlap_over_radius": overlap,
                "overlap_what": overlap_what,
                # two particles closing at the fastest predicted speed, per step
                "speed": speed,
                "neighbor_skin": plan["neighbor_skin"],
                "travel_over_skin": 2.0 * speed * plan["dt"] / plan["neighbor_skin"],
                "overridden_inputs": red["overridden_inputs"],
            }
        )
    return out


def rank_warnings(predictions: list[dict]) -> list[str]:
    """A line for each case whose ranks would each hold fewer than
    ``MIN_PARTICLES_PER_RANK`` of its predicted particles, naming the largest count that
    does not. Not refused: the run is correct, only its allocation is wasted."""
    lines = []
    for p in predictions:
        per_rank = p["particles"] / p["mpi_ranks"]
        if p["mpi_ranks"] > 1 and per_rank < MIN_PARTICLES_PER_RANK:
            better = max(1, int(p["particles"] // MIN_PARTICLES_PER_RANK))
            lines.append(
                f"case {p['case']}: {p['ranks_key']} = {p['mpi_ranks']} leaves "
                f"~{per_rank:.0f} of its {p['particles']:.3g} predicted particles per rank, "
                f"fewer than {MIN_PARTICLES_PER_RANK}: communication outweighs the work "
                f"each rank shares; {better} ranks or fewer use the allocation better"
            )
    return lines


def _source(config: dict, keys, prediction: dict, with_rpm: bool, root: Path) -> str:
    """The user-set keys a prediction derives from, with their values (and the case's rpm)."""
    named = [
        f"{k} = {short_value(config_mod.get_key(config, k))}"
        for k in config_mod.changed_keys(config, keys, root)
    ]
    if named:
        shown = ", ".join(named[:5]) + (f" and {len(named) - 5} more" if len(named) > 5 else "")
        return f"from {shown}"
    if with_rpm:
        return f"from the case's rpm = {prediction['rpm']!r}, other inputs as in config/config.yaml"
    return f"from {', '.join(keys)} as in config/config.yaml"


def check(config: dict, cases: list[dict], root: Path = ROOT) -> list[dict]:
    """Refuse the first case whose prediction exceeds a ceiling; return all predictions.

    Cost ceilings: ``limits.<limits.machine>``; overlaps: ``limits.max_overlap_over_radius``;
    travel per step: ``limits.max_travel_over_skin``. Raises ConfigError (one line).
    """
    limits = config["limits"]
    machine = limits["machine"]
    ceilings = limits[machine]
    predictions = predict(config, cases, root)
    for p in predictions:
        where = f"case {p['case']} ({p['rpm']:g} rpm): predicted"
        for name, label, keys, with_rpm in COSTS:
            if p[name] <= ceilings[name]:
                continue
            if keys is None:  # memory: the larger of the two jobs
                keys = (
                    (*_PARTICLE_KEYS, p["ranks_key"])
                    if p["simulate_memory_mb"] >= p["properties_memory_mb"]
                    else _VOXEL_KEYS
                )
            if machine == "laptop":
                hint = (
                    f"; on a cluster set limits.machine: cluster "
                    f"(ceiling {limits['cluster'][name]:g})"
                )
            else:
                hint = f"; raise limits.{machine}.{name} if your allocation affords it"
            raise ConfigError(
                f"{where} {p[name]:.3g} {label} ({_detail(p, name)}) exceed "
                f"limits.{machine}.{name} = {ceilings[name]:g}{hint}; "
                f"{_source(config, keys, p, with_rpm, root)}"
            )
        if p["overlap_over_radius"] > limits["max_overlap_over_radius"]:
            raise ConfigError(
                f"{where} overlap of {p['overlap_over_radius']:.3g} reduced radii "
                f"({p['overlap_what']}) exceeds limits.max_overlap_over_radius = "
                f"{limits['max_overlap_over_radius']:g}: Hertz contacts need small overlaps; "
                f"{_source(config, _OVERLAP_KEYS, p, True, root)}"
            )
        if p["travel_over_skin"] > limits["max_travel_over_skin"]:
            raise ConfigError(
                f"{where} travel per time step of {p['travel_over_skin']:.3g} neighbour skins "
                f"(2 x {p['speed']:.3g} m/s x dt {p['dt']:.3g} s / {p['neighbor_skin']:.3g} m) "
                f"exceeds limits.max_travel_over_skin = {limits['max_travel_over_skin']:g}: "
                f"contacts would be missed; {_source(config, _TRAVEL_KEYS, p, True, root)}"
            )
    return predictions


def _detail(p: dict, name: str) -> str:
    """How a predicted quantity arises, for its refusal message."""
    if name in ("particle_steps", "steps"):
        return (
            f"{p['steps']:.3g} steps of {p['dt']:.3g} s x {p['particles']:.3g} particles, "
            f"~{_duration(p['hours'])} on {p['mpi_ranks']} rank(s)"
        )
    if name == "particles":
        return "what the modelled free volume holds at the feed packing"
    if name == "memory_mb":
        return (
            f"simulate {p['simulate_memory_mb']:.0f} MB, properties "
            f"{p['properties_memory_mb']:.0f} MB for {p['voxels']:.3g} voxels"
        )
    if name == "voxels":
        return "x".join(map(str, p["voxel_grid"])) + " voxels"
    return "the samples of the exact porosity"


def _duration(hours: float) -> str:
    if hours < 1.0:
        return f"{60 * hours:.0f} min"
    return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:.0f} days"


def describe(p: dict) -> str:
    """One line: the case's predicted cost, overlap and travel per step."""
    parts = ", ".join(f"{k.replace('_', ' ')} {v:.2g}" for k, v in p["particles_by_part"].items())
    return (
        f"case {p['case']} ({p['rpm']:g} rpm): {p['steps']:.3g} steps x "
        f"{p['particles']:.3g} particles at fill ({parts}) = "
        f"{p['particle_steps']:.3g} particle-steps "
        f"(~{_duration(p['hours'])} on {p['mpi_ranks']} rank(s) at "
        f"{p['particle_steps_per_second']:.2g} per core-second), "
        f"{p['simulate_memory_mb']:.0f} MB; "
        f"properties {p['voxels']:.3g} voxels, {p['properties_memory_mb']:.0f} MB, "
        f"{p['monte_carlo_points']:.3g} Monte Carlo points; overlap up to "
        f"{p['overlap_over_radius']:.2g} R* ({p['overlap_what']}), travel per step "
        f"{p['travel_over_skin']:.2g} skin"
    )


def target_hours(predictions: list[dict], cases: list[str], cores: int | None) -> float:
    """Predicted wall hours of a target's cases on ``cores`` cores.

    Longest-first onto the cores (each case on its ranks' cores), as snakemake runs
    independent jobs: the latest finishing core sets the time. ``None`` (a cluster run
    without ``--cores``): every case at once, so the longest one.
    """
    by_case = {p["case"]: p for p in predictions}
    if cores is None:
        return max(by_case[c]["hours"] for c in cases)
    loads = [0.0] * max(1, cores)
    for p in sorted((by_case[c] for c in cases), key=lambda p: -p["hours"]):
        loads.sort()
        width = min(p["mpi_ranks"], len(loads))  # the case's ranks start together
        end = loads[width - 1] + p["hours"]
        loads[:width] = [end] * width
    return max(loads)


def report(
    config: dict,
    predictions: list[dict],
    targets: dict[str, dict[str, list[str]]] | None = None,
    cores: int | None = 1,
) -> str:
    """What snakemake prints at start-up: the ceilings, one line per case, each target's total.

    ``targets``: the cases of rule all and rule speed (``figures.targets.target_split``).
    """
    limits = config["limits"]
    machine = limits["machine"]
    ceilings = ", ".join(f"{k} {v:g}" for k, v in limits[machine].items())
    head = (
        f"Predicted cost of each case run to simulation.max_revolutions (limits.machine: "
        f"{machine}; ceilings {ceilings}; "
        f"overlap {limits['max_overlap_over_radius']:g} R*, travel "
        f"{limits['max_travel_over_skin']:g} skin):"
    )
    lines = [head, *(describe(p) for p in predictions), *overrides(predictions)]
    by_case = {p["case"]: p for p in predictions}
    for name, part in (targets or {}).items():
        if part["cases"]:
            ranks = [by_case[c]["mpi_ranks"] for c in part["cases"]]
            if cores and max(ranks) <= cores:
                hours = target_hours(predictions, part["cases"], cores)
                where = f"on {cores} core(s)"
            else:  # a case wider than --cores runs only as a cluster job on its own ranks
                hours = target_hours(predictions, part["cases"], None)
                where = (
                    f"with every case at once on its own ranks ({sum(ranks)} ranks in all, "
                    "a cluster allocation)"
                )
            lines.append(
                f"target {name} ({', '.join(part['cases'])}): ~{_duration(hours)} of simulation "
                f"{where} at most (the steady-state stop may end cases sooner)"
            )
    return "\n".join(lines) + "\n"


def overrides(predictions: list[dict]) -> list[str]:
    """One line per input a reduction replaced beyond its stated rule, in any case."""
    seen: dict[str, dict] = {}
    for p in predictions:
        for o in p["overridden_inputs"]:
            seen.setdefault(o["key"], o)
    return [
        f"{o['by']} replaces {key} = {o['configured']:.3g} ({o['reduced']:.3g} after the "
        f"stiffness divisor) by {o['used']:.3g} (x {o['factor']:.3g}; recorded in run.json "
        "under reductions.overridden_inputs)"
        for key, o in seen.items()
    ]
