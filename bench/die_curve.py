"""The die's flow curve: the pressure it takes to push the paste through the die at a
given rate, at several stiffness divisors (CED and gravity scaled alike, so only
inertia changes against the static forces; ``invariance.check.with_divisor``).

A premixed plug in a barrel above a converging cone into the 60 um outlet is pushed by
a piston at fractions of the case-C flight-tip speed. ``--die check``: the comparison
check's plug and die (``invariance.configuration``, compacted with the study's
materials; a 100 um barrel, the last 50 um of the cone). ``--die extruder``: the
extruder's own die as an axisymmetric cone of the same length and the same entry area
(the die mesh's top section, two barrel lobes), compacted with the default's
materials. Per divisor and speed: the piston pressure (last quarter of the stroke; Pa
and over the BC-BC CED), the cone's axial force over its projected area (what was
measured on the extruder's die, docs/model.md), the mass flow through the die exit
(the fall of the mass above it, fitted over the second half of the stroke's frames),
the AM share of the volume that left against the AM share above the exit (does the
die sieve a premix?) and the solid fraction of barrel and cone at the end.

    python bench/die_curve.py [--die check|extruder] [--divisor 1e6 --divisor 1e4 ...]
        [--speed 1 --speed 0.25 ...] [--cohesion low] [--protocol full] [--max-steps 8e5]
        [--overlay bench/overlays/am_rich_plug.yaml ...] [--jobs 2]
        [--out results/invariance/die_curve_<die>_<cohesion>.json] [--workdir ...]

``--overlay FILE`` (repeatable, in order) deep-merges a YAML file into every preset's
config, as ``bench/invariance.py`` does: ``bench/overlays/am_rich_plug.yaml`` makes the
plug of the unmixed AM side of a side-by-side die cone. Its stems join the default
names (``die_curve_extruder_low_overlay-am_rich_plug.json``).

A point whose relaxation and stroke would take more than ``--max-steps`` steps is
listed as skipped. The JSON is rewritten as each point finishes (``complete`` false
until the last). Progress goes to stderr, a Markdown table to stdout.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from cathode_dem import budget  # noqa: E402
from cathode_dem.config import preset_configs  # noqa: E402
from cathode_dem.invariance.check import run_one, schedule, with_divisor  # noqa: E402
from cathode_dem.invariance.configuration import (  # noqa: E402
    PROTOCOLS,
    Die,
    Protocol,
    piston_speed,
    run_settings,
)
from cathode_dem.invariance.running import prepare_plug, read_die_dump  # noqa: E402
from cathode_dem.io import write_json  # noqa: E402
from cathode_dem.vocabulary import TYPE_NAMES  # noqa: E402
from common import add_preset_options, read_overlays  # noqa: E402

#: Frames dumped over the stroke (at least): the die flow is fitted over the second half.
FRAMES = 20


def extruder_die(config: dict, root: Path) -> Die:
    """The extruder's die as an axisymmetric cone of its length and outlet, whose entry
    has the area of the die mesh's top section (``die_projected_area`` of geometry.json
    plus the outlet's; ``budget.dimension_model``)."""
    geometry = budget.dimension_model(config, root)
    scaled = geometry["scaled"]
    r_out = 0.5 * scaled["outlet_diameter"]
    entry = geometry["volumes"]["die_projected_area"] + math.pi * r_out**2
    return Die(
        barrel_diameter=2.0 * math.sqrt(entry / math.pi),
        cone_height=scaled["die_length"],
        outlet_diameter=scaled["outlet_diameter"],
        filament_length=scaled["filament_length"],
    )


def extruder_protocol(config: dict, root: Path) -> Protocol:
    """The plug in the extruder's die: 60 um of barrel above the cone, a 40 um stroke,
    compacted with the default's materials (the study's would take ~100 times longer)."""
    return Protocol(
        mode="extruder_die",
        die=extruder_die(config, root),
        plug_height=60e-6,
        travel=40e-6,
        prepare_preset="default",
    )


def die_mass_flow(frames: list[dict], densities: dict[str, float], dt: float) -> dict:
    """Mass flow through the die exit (kg/s): minus the slope of the mass above z = 0
    (barrel and cone, die coordinates) against time, least squares over ``frames``; and
    what left is made of: the AM share of the volume flow (the slopes of AM and of all
    solid volume above z = 0) against the AM share of the volume above z = 0 in the
    first frame (does the die pass the paste as it is, or sieve one powder out?)."""
    if len(frames) < 2:
        return {"value": None, "frames": len(frames)}
    times, masses, volumes, am_volumes = [], [], [], []
    for snap in frames:
        names = np.array([TYPE_NAMES[int(t)] for t in snap["type"]])
        rho = np.array([densities[n] for n in names])
        above = snap["x"][:, 2] >= 0.0
        volume = 4.0 / 3.0 * math.pi * snap["radius"] ** 3
        masses.append(float(np.sum(rho[above] * volume[above])))
        volumes.append(float(np.sum(volume[above])))
        am_volumes.append(float(np.sum(volume[above & (names == "AM")])))
        times.append(snap["step"] * dt)
    slope = float(np.polyfit(times, masses, 1)[0])
    volume_slope = float(np.polyfit(times, volumes, 1)[0])
    am_slope = float(np.polyfit(times, am_volumes, 1)[0])
    return {
        "value": -slope,
        "frames": len(frames),
        "from_time": times[0],
        "to_time": times[-1],
        "am_volume_fraction": am_slope / volume_slope if volume_slope < 0.0 else None,
        "am_volume_fraction_above": am_volumes[0] / volumes[0] if volumes[0] > 0 else None,
    }


def stroke_frames(workdir: Path, first_step: int) -> list[dict]:
    """The stroke's frame dumps and its final state, in step order, from ``first_step`` on."""
    dumps = Path(workdir) / "dumps"
    # frame_<step>.dump: only the frames from first_step on are read
    late = [p for p in dumps.glob("frame_*.dump") if int(p.stem[6:]) >= first_step]
    by_step = {snap["step"]: snap for snap in map(read_die_dump, [*late, dumps / "final.dump"])}
    return [by_step[step] for step in sorted(by_step)]


def measure_point(
    settings: dict, protocol: Protocol, plug: dict, speed: float, workdir: Path
) -> dict:
    """One point of the curve: the plug pushed at ``speed``; pressures, die flow, density."""
    run = run_one(settings, protocol, plug, speed, workdir, stressed=("cone",))
    sched = run["schedule"]
    half = sched["relax_steps"] + sched["drive_steps"] // 2
    flow = die_mass_flow(
        stroke_frames(run["workdir"], half), settings["materials"]["density"], settings["dt"]
    )
    die = protocol.die
    cone_force = run["wall_forces"]["cone"]
    cone_area = math.pi * (die.r_barrel**2 - die.r_outlet**2)
    metrics = run["metrics"]
    return {
        "stiffness_divisor": settings["reductions"]["stiffness_divisor"],
        "piston_speed": speed,
        "piston_pressure": run["piston"]["pressure"],
        "piston_pressure_over_ced": run["piston"]["over_ced_bc_bc"],
        # the paste pushes the cone down: a negative z force, a positive stress
        "cone_axial_force": cone_force,
        "cone_stress": None if cone_force is None else -cone_force / cone_area,
        "die_mass_flow": flow,
        "solid_fraction_barrel_cone": metrics["solid_fraction"]["barrel_cone"],
        "solid_fraction_filament_section": metrics["solid_fraction"]["filament_section"],
        "left_through_outlet": sum(run["particles"]["left_through_outlet"].values()),
        "steps": run["steps"],
        "dt": run["dt"],
        "wall_time_s": run["wall_time_s"],
        "workdir": run["workdir"],
    }


def _number(value: float | None) -> str:
    return "-" if value is None else f"{value:.3g}"


def markdown_table(result: dict) -> str:
    """The curve as a Markdown table (for docs/model.md)."""
    rows = [
        "| stiffness divisor | piston speed (mm/s; of tip speed) | die mass flow (kg/s) | "
        "piston pressure (Pa) | over CED (BC-BC) | cone stress (Pa) | "
        "solid fraction barrel + cone | AM volume fraction, out / above | steps | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    tip = result["tip_speed"]["value"]
    for p in result["points"]:
        speed = f"{1e3 * p['piston_speed']:.3g} ({p['piston_speed'] / tip:.3g})"
        if p.get("skipped") or p.get("pending"):
            why = f"skipped: {p['skipped']}" if p.get("skipped") else "not measured (stopped)"
            rows.append(f"| {p['stiffness_divisor']:g} | {speed} | {why} |")
            continue
        flow = p["die_mass_flow"]
        rows.append(
            f"| {p['stiffness_divisor']:g} | {speed} | {_number(flow['value'])} | "
            f"{_number(p['piston_pressure'])} | {_number(p['piston_pressure_over_ced'])} | "
            f"{_number(p['cone_stress'])} | {p['solid_fraction_barrel_cone']:.3f} | "
            f"{_number(flow.get('am_volume_fraction'))} / "
            f"{_number(flow.get('am_volume_fraction_above'))} | "
            f"{p['steps']} | {p['wall_time_s']:.0f} |"
        )
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--die",
        default="check",
        choices=("check", "extruder"),
        help="the comparison check's die, or the extruder's (axisymmetric equivalent)",
    )
    parser.add_argument(
        "--divisor",
        type=float,
        action="append",
        default=[],
        metavar="D",
        help="stiffness divisor (repeatable; default 1e6, the default preset's)",
    )
    parser.add_argument(
        "--speed",
        type=float,
        action="append",
        default=[],
        metavar="F",
        help="piston speed as a fraction of the case-C flight-tip speed (repeatable; default 1)",
    )
    parser.add_argument(
        "--protocol",
        default="full",
        choices=sorted(PROTOCOLS),
        help="with --die check: the comparison check's plug and stroke (full: 4897 particles)",
    )
    parser.add_argument(
        "--max-steps", type=float, default=8e5, help="skip points needing more steps than this"
    )
    add_preset_options(parser, "YAML deep-merged into every preset's config (repeatable, in order)")
    parser.add_argument("--jobs", type=int, default=2, help="LIGGGHTS runs at a time")
    parser.add_argument("--out", type=Path, default=None, help="result JSON")
    parser.add_argument("--workdir", type=Path, default=None, help="run folders")
    args = parser.parse_args(argv)
    if any(d <= 0 for d in args.divisor) or any(f <= 0 for f in args.speed):
        raise SystemExit("--divisor and --speed must be > 0")
    if args.jobs < 1:
        raise SystemExit(f"--jobs {args.jobs}: must be >= 1")
    command = "python bench/die_curve.py " + " ".join(
        shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)
    )
    overlay, tag = read_overlays(args.overlay)
    divisors, fractions = args.divisor or [1e6], args.speed or [1.0]
    name = f"die_curve_{args.die}_{args.cohesion}{tag}"
    out = args.out or ROOT / "results" / "invariance" / f"{name}.json"
    workdir = args.workdir or ROOT / "results" / "invariance" / f"work_{name}"
    started = time.monotonic()

    configs = preset_configs(args.root, overlay)
    base = (
        PROTOCOLS[args.protocol]
        if args.die == "check"
        else extruder_protocol(configs["default"], args.root)
    )
    protocol = replace(
        base,
        packing_fraction=float(configs["default"]["feed"]["packing_fraction"]),
        dump_points=max(base.dump_points, FRAMES),
    )
    tip = piston_speed(args.root, configs["default"], "C")
    plug = prepare_plug(
        run_settings(configs[protocol.prepare_preset], args.cohesion, protocol.prepare_preset),
        protocol,
        tip["value"],
        workdir / "plug",
    )
    result = {
        "measurement": "the die's flow curve: piston pressure against die mass flow",
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "command": command.strip(),
        "die": args.die,
        "die_half_angle_deg": protocol.die.half_angle_deg,
        "cohesion": args.cohesion,
        "cohesion_energy_density": configs["default"]["cohesion"][args.cohesion],
        "overlay": overlay,
        "protocol": asdict(protocol),
        "tip_speed": tip,
        "plug": plug,
        "points": [],
        "complete": False,
    }
    pending = {}
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for divisor in divisors:
            settings = run_settings(
                with_divisor(configs["default"], divisor), args.cohesion, "default"
            )
            for fraction in fractions:
                speed = fraction * tip["value"]
                sched = schedule(settings, protocol, speed)
                steps = sched["relax_steps"] + sched["drive_steps"]
                point = {"stiffness_divisor": divisor, "piston_speed": speed}
                if steps > args.max_steps:
                    point["skipped"] = f"{steps} steps > --max-steps {args.max_steps:g}"
                else:
                    folder = workdir / f"D{divisor:g}_v{fraction:g}"
                    job = pool.submit(measure_point, settings, protocol, plug, speed, folder)
                    pending[job] = len(result["points"])
                    point["pending"] = True
                result["points"].append(point)
        # each point is written as it finishes: a stopped run keeps what it measured
        for job in as_completed(pending):
            result["points"][pending[job]] = job.result()
            write_json(out, result | {"wall_time_s": time.monotonic() - started})
    result |= {"complete": True, "wall_time_s": time.monotonic() - started}
    write_json(out, result)
    print(markdown_table(result))
    print(f"[die_curve] written {out} ({result['wall_time_s']:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
