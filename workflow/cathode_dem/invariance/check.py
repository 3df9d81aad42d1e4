"""The check itself: one preset's run on the plug (stage 3), the comparison of two runs,
both reductions on one plug (``run_check``) and the stiffness sweep (``run_sweep``)."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from cathode_dem.config import deep_merge, preset_configs
from cathode_dem.invariance.analysis import (
    CONTACT_TOLERANCE,
    MAX_BC_WITHOUT_CONTACT,
    MIN_SOLID_FRACTION,
    analyse,
    criteria,
    last_quarter_mean,
    piston_pressure,
)
from cathode_dem.invariance.configuration import (
    PROTOCOLS,
    Protocol,
    piston_speed,
    run_settings,
)
from cathode_dem.invariance.decks import write_data
from cathode_dem.invariance.meshes import die_meshes, simulation_box, write_meshes
from cathode_dem.invariance.running import (
    Progress,
    prepare_plug,
    progress_to_stderr,
    read_die_dump,
    run_motion,
)
from cathode_dem.io import write_json
from cathode_dem.vocabulary import stiffness_label

#: The metrics whose agreement decides the check, and the tolerance (relative).
DECIDING_METRICS = ("porosity", "bc_bc_coordination", "am_am_rdf_peak")
TOLERANCE = 0.10


def schedule(settings: dict, protocol: Protocol, speed: float) -> dict:
    """Steps of the relaxation and the stroke: the same physical times at every reduction."""
    dt = settings["dt"]
    relax = max(10, math.ceil(protocol.relax_time / dt))
    drive = max(10, math.ceil(protocol.travel / speed / dt))
    thermo = max(1, (relax + drive) // protocol.thermo_points)
    drive = thermo * math.ceil(drive / thermo)
    dump_every = thermo * max(1, drive // thermo // protocol.dump_points)
    return {
        "segment_steps": thermo * protocol.segment_rows,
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
    progress: Progress = progress_to_stderr,
    timeout: float | None = None,
    seed: int = 0,
    stressed: tuple[str, ...] = (),
) -> dict:
    """Stage 3 for one preset: read the plug, relax, push, analyse the last state
    (``seed``: the plug's, for the analysis's Monte-Carlo points; ``stressed``: static
    meshes whose axial force is averaged like the piston's, in ``wall_forces``)."""
    die = protocol.die
    workdir = Path(workdir)
    z_piston = plug["z_piston"]
    z_top = z_piston + protocol.barrel_above_piston
    sched = schedule(settings, protocol, speed)
    z_end = z_piston - sched["travel"]
    if z_end < die.cone_height + settings["materials"]["diameter"]["AM"]:
        raise ValueError(
            f"travel {sched['travel']:.3g} m brings the piston within one AM diameter of the "
            f"cone (plug height {plug['plug_height']:.3g} m)"
        )
    layout = {"box": simulation_box(die, z_top), "meshes": ["barrel", "cone", "filament", "piston"]}
    write_meshes(
        die_meshes(die, z_top, z_piston, protocol.piston_clearance, closed=False),
        workdir / "meshes",
    )
    write_data(
        workdir / "plug.data",
        read_die_dump(plug["dump"]),
        layout["box"],
        settings["materials"]["density"],
    )
    total = sched["relax_steps"] + sched["drive_steps"]
    label = f"{settings['preset']} ({stiffness_label(settings['reductions']['stiffness_divisor'])})"
    progress(
        f"[invariance] {label}: dt {settings['dt']:.3g} s, {sched['relax_steps']} relaxation + "
        f"{sched['drive_steps']} stroke steps"
    )
    result = run_motion(
        settings,
        layout,
        [("relaxation", sched["relax_steps"], 0.0), ("stroke", sched["drive_steps"], -speed)],
        sched["thermo_every"],
        workdir,
        label,
        progress,
        ("stroke", sched["dump_every"]),
        stressed,
        sched["segment_steps"],
        timeout,
    )
    final = read_die_dump(workdir / "dumps" / "final.dump")
    relaxed = read_die_dump(workdir / "dumps" / "relaxation.dump")
    metrics = analyse(final, settings, protocol, z_end, seed)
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
        "segments": result["segments"],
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
        "wall_forces": {
            name: last_quarter_mean(result["thermo"], sched["relax_steps"], f"fz_{name}")
            for name in stressed
        },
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
    progress: Progress = progress_to_stderr,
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
    progress: Progress = progress_to_stderr,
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
