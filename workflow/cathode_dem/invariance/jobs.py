"""The reduction check as workflow jobs (rules/invariance.smk): one plug per cohesion set and
seed, one piston run per plug, reduction and drive, and the comparison checks that assemble
them. Every job writes its result atomically. A plug's folder is rebuilt from scratch (a
killed plug job is run again); a piston run resumes after its last finished segment
(``segments``), so a run longer than a sitting finishes over several.

Names (path parts of ``results/invariance/{protocol}/``):

- *protocol*: ``full``, ``quick`` or ``test`` (``configuration.PROTOCOLS``);
- *reduction*: ``paper`` (the study's, the paper preset) or ``D<divisor>``: the default
  preset with its stiffness divisor replaced (``check.with_divisor``; ``D1e6`` is the
  default itself);
- *drive*: ``<case>_<stroke>um``: the piston at the flight-tip speed of that case of the
  case table, over that stroke;
- *seed*: the plug's packing realization (``decks.insertion_seeds``, ``analysis.rng_seed``).

The plug of a cohesion set and seed is prepared once, with the study's materials, and
every reduction and drive starts from it.
"""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import asdict
from pathlib import Path

from cathode_dem.config import preset_configs
from cathode_dem.invariance import comparisons, kept
from cathode_dem.invariance.analysis import section_properties
from cathode_dem.invariance.check import run_one
from cathode_dem.invariance.comparisons import COMPARED_METRICS, REPORTED_METRICS
from cathode_dem.invariance.configuration import (
    STUDY_REDUCTION,
    case_row,
    drive_name,
    parse_drive,
    piston_speed,
    reduction_divisor,
    reduction_name,
    resolved_protocol,
    run_settings,
)
from cathode_dem.invariance.kept import reduction_settings
from cathode_dem.invariance.running import Progress, progress_to_stderr, read_die_dump
from cathode_dem.io import read_json, write_json
from cathode_dem.machine import describe
from cathode_dem.vocabulary import INVARIANCE_RESULTS

#: The compared metrics a run takes from its section's electrode properties.
SECTION_METRICS = (
    "solid_percolating_fraction",
    "electrical_conductivity",
    "effective_diffusivity",
    "tortuosity_factor",
)
#: The two comparisons: what varies, and which value is subtracted from which (speed: the
#: slower case's, config ``invariance.speed``, minus the faster's; E and C by default).
COMPARISONS = {
    "cohesion": {"factor": "cohesion", "first": "high", "second": "low"},
    "speed": {"factor": "case", "first": "E", "second": "C"},
}


def _levels(results: list[dict], comparison: str) -> tuple[str, str, str]:
    """The factor of a comparison and its two levels, first minus second."""
    spec = COMPARISONS[comparison]
    if comparison != "speed":
        return spec["factor"], spec["first"], spec["second"]
    rpm = {r["drive"]["case"]: r["drive"]["rpm"] for r in results}
    if len(rpm) != 2 or len(set(rpm.values())) != 2:
        raise ValueError(f"speed check: two cases at two screw speeds wanted, got {rpm}")
    slow, fast = sorted(rpm, key=rpm.get)
    return spec["factor"], slow, fast


def default_divisor(root: Path) -> float:
    """The default preset's stiffness divisor (config/config.yaml)."""
    return float(preset_configs(Path(root))["default"]["reductions"]["stiffness_divisor"])


def _copy_atomic(src: Path, dest: Path) -> None:
    tmp = dest.with_name(f".{dest.name}.tmp{os.getpid()}")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dest)


def plug_job(
    root: Path,
    protocol: str,
    cohesion: str,
    seed: int,
    out: Path,
    dump: Path,
    workdir: Path,
    progress: Progress = progress_to_stderr,
) -> dict:
    """Prepare the plug of ``cohesion`` and ``seed`` (insertion, compaction, rest, with the
    study's materials); write its final state to ``dump`` and its record to ``out``."""
    from cathode_dem.invariance.running import prepare_plug

    root = Path(root)
    configs = preset_configs(root)
    prot = resolved_protocol(protocol, configs["default"])
    speed = piston_speed(root, configs["default"], "C")
    settings = run_settings(configs[prot.prepare_preset], cohesion, prot.prepare_preset)
    plug = prepare_plug(settings, prot, speed["value"], Path(workdir), progress, seed=seed)
    Path(dump).parent.mkdir(parents=True, exist_ok=True)
    _copy_atomic(Path(plug["dump"]), Path(dump))
    plug.update(
        dump=str(dump),
        seed=seed,
        cohesion=cohesion,
        protocol=asdict(prot),
        piston_speed=speed,
        settings=settings,
        date=time.strftime("%Y-%m-%d %H:%M %Z"),
    )
    write_json(out, plug)
    return plug


def run_job(
    root: Path,
    protocol: str,
    cohesion: str,
    reduction: str,
    drive: str,
    seed: int,
    plug_path: Path,
    out: Path,
    workdir: Path,
    progress: Progress = progress_to_stderr,
) -> dict:
    """One piston run on a plug at one reduction and drive; its metrics (with the section's
    electrode properties by the properties stage's solvers) written to ``out``."""
    root = Path(root)
    configs = preset_configs(root)
    case, travel = parse_drive(drive)
    # the drive name holds the stroke in um (to 1e-6 um): the protocol's own is taken exactly
    stroke_fraction = travel / resolved_protocol(protocol, configs["default"]).travel
    if abs(stroke_fraction - 1.0) < 1e-9:
        stroke_fraction = 1.0
    prot = resolved_protocol(protocol, configs["default"], stroke_fraction)
    settings = reduction_settings(configs, cohesion, reduction)
    speed = piston_speed(root, configs["default"], case)
    plug = read_json(plug_path)
    if plug["seed"] != seed or plug["cohesion"] != cohesion:
        raise ValueError(f"{plug_path}: a plug of seed {plug['seed']}, cohesion {plug['cohesion']}")
    run = run_one(settings, prot, plug, speed["value"], Path(workdir), progress, seed=seed)
    final = read_die_dump(Path(run["workdir"]) / "dumps" / "final.dump")
    props = section_properties(final, settings, prot.die, configs["default"]["properties"], seed)
    run["metrics"]["section_properties"] = props
    for key in SECTION_METRICS:
        run["metrics"][key] = props.get(key)
    result = {
        "protocol": protocol,
        "cohesion": cohesion,
        "reduction": reduction,
        "stiffness_divisor": settings["reductions"]["stiffness_divisor"],
        "drive": {
            "name": drive,
            "case": case,
            "rpm": speed["rpm"],
            "speed": speed["value"],
            "travel": run["schedule"]["travel"],
            "travel_requested": travel,
        },
        "seed": seed,
        "plug": str(plug_path),
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "provenance": kept.provenance(root, protocol, cohesion, reduction, drive, seed),
        "run": run,
    }
    write_json(out, result)
    return result


def metric_value(run: dict, key: str) -> float | None:
    """One metric of a run result (``run_job``), compared or reported."""
    m = run["metrics"]
    getters = {
        "solid_fraction_filament_section": lambda: m["solid_fraction"]["filament_section"],
        "solid_fraction_barrel_cone": lambda: m["solid_fraction"]["barrel_cone"],
        "bc_without_contact": lambda: m["bc_without_contact"]["all"]["fraction"],
        "left_through_outlet": lambda: sum(run["particles"]["left_through_outlet"].values()),
        "mean_overlap": lambda: m["overlap"]["mean"],
    }
    return getters[key]() if key in getters else m.get(key)


def _factor(result: dict, factor: str) -> str:
    return result["cohesion"] if factor == "cohesion" else result["drive"]["case"]


def comparison_check(results: list[dict], comparison: str, command: str = "") -> dict:
    """Judge one comparison from run results (``run_job``) at the study's reduction and at
    every candidate divisor: per metric the absolute values and the differences (mean and
    spread over seeds), each candidate's verdict and the largest divisor that keeps it."""
    factor, first, second = _levels(results, comparison)
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in results:
        groups.setdefault((r["reduction"], _factor(r, factor)), []).append(r)
    reductions = sorted({red for red, _ in groups}, key=lambda n: reduction_divisor(n) or 0.0)
    missing = [
        f"{red}/{level}"
        for red in reductions
        for level in (first, second)
        if (red, level) not in groups
    ]
    if STUDY_REDUCTION not in reductions or missing:
        raise ValueError(
            f"{comparison} check: runs missing for "
            + (", ".join(missing) if missing else f"the study's reduction ({STUDY_REDUCTION})")
        )
    metrics = {}
    for key in (*COMPARED_METRICS, *REPORTED_METRICS):
        absolute = {
            red: {
                level: comparisons.summarize(
                    metric_value(r["run"], key) for r in groups[(red, level)]
                ).as_dict()
                for level in (first, second)
            }
            for red in reductions
        }
        entry: dict = {"absolute": absolute}
        if key in COMPARED_METRICS:
            diffs = {
                red: comparisons.difference(
                    comparisons.summarize(
                        metric_value(r["run"], key) for r in groups[(red, first)]
                    ),
                    comparisons.summarize(
                        metric_value(r["run"], key) for r in groups[(red, second)]
                    ),
                )
                for red in reductions
            }
            candidates = {
                reduction_divisor(red): d for red, d in diffs.items() if red != STUDY_REDUCTION
            }
            entry["judgement"] = comparisons.judge(diffs[STUDY_REDUCTION], candidates)
        metrics[key] = entry
    strokes: dict[str, list[float]] = {}
    for r in results:
        strokes.setdefault(r["drive"]["name"], []).append(r["drive"]["travel"])
    return {
        "check": f"{comparison} comparison ({first} minus {second}) at candidate reductions "
        f"against the study's ({STUDY_REDUCTION})",
        "comparison": comparison,
        "difference": f"{first} minus {second} ({factor})",
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "command": command,
        "machine": describe(),
        "protocol": sorted({r["protocol"] for r in results}),
        "cohesion": sorted({r["cohesion"] for r in results}),
        # the stroke each run made (whole thermo intervals: within a few % of the requested)
        "drives": [
            {"name": n, "travel_min": min(t), "travel_max": max(t)}
            for n, t in sorted(strokes.items())
        ],
        "reductions": {
            red: {
                "stiffness_divisor": groups[(red, first)][0]["stiffness_divisor"],
                "seeds": {
                    level: sorted(r["seed"] for r in groups[(red, level)])
                    for level in (first, second)
                },
            }
            for red in reductions
        },
        "rules": {
            "decided_beyond_spreads": comparisons.DECIDED_SPREADS,
            "size_factor": comparisons.SIZE_FACTOR,
            "spread": "standard error of the difference of the means over seeds",
        },
        "metrics": metrics,
        "runs": [
            {
                "protocol": r["protocol"],
                "reduction": r["reduction"],
                "cohesion": r["cohesion"],
                "drive": r["drive"]["name"],
                "seed": r["seed"],
                "steps": r["run"]["steps"],
                "wall_time_s": r["run"]["wall_time_s"],
                "workdir": r["run"]["workdir"],
                "input_hash": r.get("provenance", {}).get("input_hash"),
                "file": r.get("file"),
            }
            for r in results
        ],
    }


def check_job(
    run_paths: list[Path], comparison: str, out_json: Path, out_md: Path, command: str = ""
) -> dict:
    """Assemble a comparison check from run result files; write its JSON and Markdown."""
    from cathode_dem.invariance.report import comparison_table
    from cathode_dem.io import write_text

    results = [{**read_json(p), "file": str(p)} for p in run_paths]
    check = comparison_check(results, comparison, command)
    write_json(out_json, check)
    write_text(out_md, comparison_table(check))
    return check


def run_path(protocol: str, cohesion: str, reduction: str, drive: str, seed: int) -> str:
    """The result file of one run (rule invariance_run)."""
    folder = f"{INVARIANCE_RESULTS}/{protocol}/runs/{cohesion}/{reduction}/{drive}"
    return f"{folder}/seed{seed}/result.json"


def check_runs(root: Path, invariance: dict, protocol: str, comparison: str) -> list[str]:
    """The run results a comparison check of ``protocol`` needs, from config's ``invariance``
    section: every seed at the study's reduction and at each candidate divisor (the
    default's own among them), for both levels of the comparison. A run kept in the
    repository with this checkout's input hash is taken from there (``kept``), not run."""
    root = Path(root)
    configs = preset_configs(root)
    settings = invariance["protocols"][protocol]
    divisors = sorted({*map(float, settings["divisors"]), default_divisor(root)})
    reductions = [STUDY_REDUCTION, *(reduction_name(d) for d in divisors)]
    travel = resolved_protocol(protocol, configs["default"]).travel
    speed = invariance["speed"]
    if comparison == "cohesion":
        spec = COMPARISONS["cohesion"]
        cells = [
            (level, drive_name(speed["fast_case"], travel))
            for level in (spec["second"], spec["first"])
        ]
    elif comparison == "speed":
        cohesions = {
            case_row(root, configs["default"], case)["cohesion"]
            for case in (speed["fast_case"], speed["slow_case"])
        }
        if len(cohesions) != 1:
            raise ValueError(
                f"invariance.speed: cases {speed['fast_case']} and {speed['slow_case']} differ "
                f"in cohesion ({', '.join(sorted(cohesions))}), not only in speed"
            )
        (cohesion,) = cohesions
        stroke = travel * float(speed["stroke_fraction"])
        cells = [
            (cohesion, drive_name(c, stroke)) for c in (speed["fast_case"], speed["slow_case"])
        ]
    else:
        raise ValueError(f"comparison {comparison!r}: one of {', '.join(COMPARISONS)}")
    return [
        str(
            kept.reusable(root, protocol, cohesion, reduction, drive, int(seed))
            or run_path(protocol, cohesion, reduction, drive, int(seed))
        )
        for cohesion, drive in cells
        for reduction in reductions
        for seed in settings["seeds"]
    ]
