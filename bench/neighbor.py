"""Benchmark 5: LIGGGHTS throughput of the default's dense extruder against the neighbour skin.

The neighbour skin only decides how many pairs each step checks and how often the
lists are rebuilt (``neigh_modify check yes`` rebuilds before any particle can
reach an unlisted partner), not which contacts exist: every variant computes the
same forces up to summation order. Each variant runs the same steps from the same
state: a run's restart (``--restart``, with that run's deck beside it; by default the
newest restart of case C of the default study under ``--results``, a filled extruder)
or, without one, case C's packed start from step 0.
Variants: skins in BC diameters (``--skins``; the baseline is the config's
``simulation.neighbor_skin_bc_diameters``), and atom sorting off and every 100
steps at the baseline skin (LIGGGHTS sorts every 1000 steps by default). Runs are
interleaved and repeated (medians of LIGGGHTS's loop time).
"""

from __future__ import annotations

import argparse
import re
import shutil
import tempfile
from pathlib import Path

import yaml
from cathode_dem.io import read_json
from cathode_dem.simulate import initial_state
from cathode_dem.simulate.deck import INITIAL_STATE_FILE, render_deck
from common import ROOT, liggghts_version, median, row, write_result
from dem import make_plans, run_liggghts

NEIGHBOR_LINE = re.compile(r"^neighbor \S+ bin$", re.MULTILINE)


def variant_deck(deck: str, skin: float, sort: int | None) -> str:
    """``deck`` with skin ``skin`` (m) and, if ``sort`` is given, atoms sorted that often
    (0: never); without its final restart and dump, which a benchmark does not need."""
    line = f"neighbor {skin:.6g} bin" + ("" if sort is None else f"\natom_modify sort {sort} 0.0")
    deck, n = NEIGHBOR_LINE.subn(line, deck)
    if n != 1:
        raise ValueError("the deck has no single 'neighbor <skin> bin' line")
    kept = [ln for ln in deck.splitlines() if not ln.startswith(("write_restart", "write_dump"))]
    return "\n".join(kept) + "\n"


def loop_time(log_text: str) -> tuple[float, int]:
    """LIGGGHTS's loop time (s) and the atoms at its end, from a log."""
    m = re.search(r"Loop time of (\S+) on \d+ procs for \d+ steps with (\d+) atoms", log_text)
    if m is None:
        raise RuntimeError("no 'Loop time' line in the LIGGGHTS log")
    return float(m.group(1)), int(m.group(2))


def run_variant(workdir: Path, deck: str, variables: dict) -> dict:
    """One LIGGGHTS process on ``deck`` in ``workdir`` (meshes and state already there)."""
    seconds, atoms = loop_time(run_liggghts(workdir, deck, variables))
    return {"loop": seconds, "atoms": atoms}


def prepare(restart: Path | None, steps_periods: int, quick: bool, tmp: Path) -> tuple:
    """Work folder, the deck to vary, the LIGGGHTS variables, a description of the state,
    the thermo period (steps) and the simulated BC diameter (the plan's: skins are counted
    in it, as ``runplan.neighbor_skin`` does)."""
    work = tmp / "work"
    (work / "meshes").mkdir(parents=True)
    first = 0
    if restart is not None:
        rundir = restart.parent.parent
        deck = (rundir / "in.liggghts").read_text()
        for stl in (rundir / "meshes").glob("*.stl"):
            shutil.copyfile(stl, work / "meshes" / stl.name)
        shutil.copyfile(restart, work / "state.restart")
        first = restart_step(rundir, restart)
        variables = dict(resume=1, restart_in="state.restart")
        state = f"restart {restart.name} of {rundir.parent.name} ({rundir.parent}), step {first}"
        plan = read_json(rundir.parent / "plan.json")
    else:
        plan, _, geometry_dir = make_plans(2, quick, tmp)
        for name in [*plan["wall_meshes"], "outlet"]:
            shutil.copyfile(geometry_dir / f"{name}.stl", work / "meshes" / f"{name}.stl")
        initial_state.write_for_plan(plan, work / "meshes", work / INITIAL_STATE_FILE)
        deck = render_deck(plan)
        variables = dict(resume=0, restart_in="none")
        state = "case C's packed start (step 0)" + (", smoke preset's segments" if quick else "")
    # thermo rows and the time-step check share a period: run whole periods
    period = int(re.search(r"^thermo (\d+)$", deck, re.MULTILINE).group(1))
    variables.update(
        upto=first + steps_periods * period,
        restart_out="none",
        snapshot_out="none",
        feed_am=1,
        feed_bc=1,
    )
    return work, deck, variables, state, period, plan["materials"]["diameter"]["BC"]


def _segments(rundir: Path) -> list[dict]:
    """The segment records of a run's work folder (its progress.json; none if absent)."""
    progress = rundir / "progress.json"
    return read_json(progress)["segments"] if progress.exists() else []


def restart_step(rundir: Path, restart: Path) -> int:
    """The step a segment's restart was written at (its record in progress.json)."""
    for seg in _segments(rundir):
        if Path(seg["restart"]).name == restart.name:
            return int(seg["step_end"])
    raise ValueError(f"{restart.name} is not in {rundir / 'progress.json'}")


def run(args: argparse.Namespace) -> None:
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    baseline = float(config["simulation"]["neighbor_skin_bc_diameters"])
    skins = [baseline] + [s for s in args.skins if s != baseline]
    variants = {f"skin {s:g} BC diameters": (s, None) for s in skins}
    variants[f"skin {baseline:g} BC diameters, atoms never sorted"] = (baseline, 0)
    variants[f"skin {baseline:g} BC diameters, atoms sorted every 100 steps"] = (baseline, 100)
    times: dict[str, list[float]] = {name: [] for name in variants}
    with tempfile.TemporaryDirectory(prefix="bench_neighbor_") as tmpdir:
        work, deck, variables, state, period, bc_diameter = prepare(
            args.restart, args.periods, args.quick, Path(tmpdir)
        )
        for k in range(args.repeats):
            for name, (skin, sort) in variants.items():
                res = run_variant(work, variant_deck(deck, skin * bc_diameter, sort), variables)
                times[name].append(res["loop"])
                print(
                    f"repeat {k + 1}: {name}: {res['loop']:.1f} s, {res['atoms']} atoms", flush=True
                )
    med = {name: median(v) for name, v in times.items()}
    base = f"skin {baseline:g} BC diameters"
    rows = [
        row(
            state,
            f"LIGGGHTS loop time, {name}",
            med[name],
            "s",
            f"{base} (config)",
            med[base],
            ratio=med[base] / med[name],
            note=f"speed-up over the baseline; runs {', '.join(f'{t:.1f}' for t in times[name])} s",
        )
        for name in variants
    ]
    setup = {
        "state": state,
        "steps": args.periods * period,
        "repeats": args.repeats,
        "bc_diameter_m": bc_diameter,
        "liggghts": liggghts_version(),
        "ratio": "baseline loop time / variant loop time (the speed-up)",
    }
    write_result(args.out, "neighbor", "Neighbour skin and atom sorting", setup, rows)


def newest_restart(workdir: Path) -> Path | None:
    """The newest segment restart a run recorded in ``workdir``, if there is one."""
    paths = [workdir / seg["restart"] for seg in _segments(workdir)]
    existing = [p for p in paths if p.exists()]
    return existing[-1] if existing else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--restart", type=Path, help="a run's segment restart (work/restart/...)")
    ap.add_argument("--skins", type=float, nargs="+", default=[1.0, 0.35, 0.25])
    ap.add_argument("--periods", type=int, default=2, help="thermo periods per run")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="smoke preset's packed start, once")
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/neighbor.json")
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    args = ap.parse_args()
    if args.quick:
        args.repeats, args.skins, args.restart = 1, [1.0], None
    elif args.restart is None:
        args.restart = newest_restart(args.results / "default/sim/C/work")
    run(args)


if __name__ == "__main__":
    main()
