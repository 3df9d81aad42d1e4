"""LIGGGHTS throughput of a flowing paper-scale state at the paper's physics, on 1 and 2 ranks.

The state is a segment restart of a run on the study's screw length (by default the
newest of case C of ``results/screws30``: ``bench/overlays/screws30.yaml``, the
default's reduction, 2.2-2.4e5 particles after the screws have turned). From it, the
same steps are run with two decks rendered from the run's plan (``deck.render_deck``),
each on 1 and 2 ranks with the plan's grid ``1 1 N``:

- the run's own physics (the baseline: moduli / 1e6, its time step and skin);
- the paper preset's physics for the same case (``config/paper.yaml``: moduli / 1000,
  its time step, skin and gravity; ``deck.physics_lines``), the feed inserting as often
  in simulated time, everything else the run's.

Switching to the stiffer moduli turns the run's overlaps into larger forces for the few
contact times it takes them to relax (a few hundred of the paper's steps); the rows give
the neighbour-list builds, neighbours per particle and particles at start and end so that a reader
sees what each rate was measured on. The rate (particle-steps per second of LIGGGHTS
loop time) is what ``simulate/cost.py`` plans with; the ratio compares each variant with
the run's own physics on one rank, measured in the same invocation. Run it on a quiet
machine: the 2-rank rows need both cores.

    .venv/bin/python bench/paper_throughput.py
    .venv/bin/python bench/paper_throughput.py --restart \\
        results/screws30/sim/C/work/restart/segment_00004.restart --periods 3
"""

from __future__ import annotations

import argparse
import re
import shutil
import tempfile
from pathlib import Path

from cathode_dem.budget import dimension_model
from cathode_dem.config import preset_configs
from cathode_dem.io import read_json
from cathode_dem.simulate import runplan
from cathode_dem.simulate.deck import render_deck
from cathode_dem.startup import validate
from common import ROOT, liggghts_version, row, write_result
from dem import run_liggghts
from neighbor import newest_restart, restart_step

#: The plan's keys that ``deck.physics_lines`` and the time-step check read.
PHYSICS_KEYS = (
    "materials",
    "dt",
    "neighbor_skin",
    "gravity",
    "soft_particles",
    "rayleigh_fraction",
)


def paper_physics(plan: dict, root: Path = ROOT) -> dict:
    """The paper preset's physics keys for the plan's case (``config/paper.yaml``), and
    the run's feed inserting as often in simulated time (every insertion rebuilds the
    neighbour lists, so inserting as often in steps would overstate the rebuilds)."""
    config = preset_configs(root)["paper"]
    case = next(c for c in validate(config) if c["case"] == plan["case"])
    paper = runplan.build_plan(config, case, dimension_model(config, root))
    steps_per_step = plan["dt"] / paper["dt"]
    feed = {
        ptype: {**f, "insert_every": round(f["insert_every"] * steps_per_step)}
        for ptype, f in plan["feed"].items()
    }
    return {**{key: paper[key] for key in PHYSICS_KEYS}, "feed": feed}


def variant_deck(plan: dict, physics: dict, ranks: int) -> str:
    """The run's deck with ``physics`` and the grid ``1 1 ranks``, without its final
    restart and dump."""
    deck = render_deck({**plan, **physics, "processors": f"1 1 {ranks}", "mpi_ranks": ranks})
    kept = [ln for ln in deck.splitlines() if not ln.startswith(("write_restart", "write_dump"))]
    return "\n".join(kept) + "\n"


def log_figures(log_text: str) -> dict:
    """Loop time, steps, atoms at the end, neighbour builds, neighbours per particle and
    LIGGGHTS's memory per rank, from a log."""

    def number(pattern: str) -> float | None:
        m = re.search(pattern, log_text, re.MULTILINE)
        return float(m.group(1)) if m else None

    m = re.search(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", log_text)
    if m is None:
        raise RuntimeError("no 'Loop time' line in the LIGGGHTS log")
    return {
        "loop": float(m.group(1)),
        "steps": int(m.group(3)),
        "atoms_end": int(m.group(4)),
        "atoms_start": number(r"^\s*(\d+) atoms$"),  # read_restart's count
        "builds": number(r"Neighbor list builds = (\d+)"),
        "neighbours_per_atom": number(r"Ave neighs/atom = (\S+)"),
        "memory_mb": number(r"Memory usage per processor = (\S+) Mbytes"),
    }


def run(args: argparse.Namespace) -> None:
    restart = args.restart.resolve()
    rundir = restart.parent.parent
    plan = read_json(rundir.parent / "plan.json")
    first = restart_step(rundir, restart)
    own = {key: plan[key] for key in (*PHYSICS_KEYS, "feed")}
    physics = {"run's own physics": own, "paper preset's physics": paper_physics(plan)}
    period = plan["thermo_every"]
    variables = dict(
        resume=1,
        restart_in="state.restart",
        upto=first + args.periods * period,
        restart_out="none",
        snapshot_out="none",
        feed_am=1,
        feed_bc=1,
    )
    measured: dict[tuple[str, int], dict] = {}
    with tempfile.TemporaryDirectory(prefix="bench_paper_throughput_") as tmpdir:
        work = Path(tmpdir)
        shutil.copytree(rundir / "meshes", work / "meshes")
        shutil.copyfile(restart, work / "state.restart")
        for ranks in args.ranks:
            for name, values in physics.items():
                log_text = run_liggghts(work, variant_deck(plan, values, ranks), variables, ranks)
                res = log_figures(log_text)
                res["rate"] = res["atoms_end"] * res["steps"] / res["loop"]
                measured[(name, ranks)] = res
                print(
                    f"{name}, {ranks} rank(s): {res['steps']} steps in {res['loop']:.1f} s, "
                    f"{res['rate']:.3g} particle-steps/s, {res['builds']:.0f} neighbour builds, "
                    f"{res['neighbours_per_atom']} neighbours per particle, "
                    f"{res['memory_mb']} MB per rank",
                    flush=True,
                )
    state = f"restart {restart.name} of {rundir.parent} (step {first})"
    base_key = ("run's own physics", min(args.ranks))
    base = measured[base_key]
    rows = []
    for (name, ranks), res in measured.items():
        rows.append(
            row(
                state,
                f"LIGGGHTS throughput, {name}, {ranks} rank(s)",
                res["rate"],
                "particle-steps/s",
                f"{base_key[0]}, {base_key[1]} rank(s)",
                base["rate"],
                note=(
                    f"{res['steps']} steps, {res['atoms_start']:.0f} particles at the start and "
                    f"{res['atoms_end']} at the end, {res['builds']:.0f} neighbour builds, "
                    f"{res['neighbours_per_atom']} neighbours per particle, "
                    f"{res['memory_mb']} MB per rank (LIGGGHTS), loop {res['loop']:.1f} s"
                ),
            )
        )
    setup = {
        "state": state,
        "steps": args.periods * period,
        "ranks": args.ranks,
        "physics": {
            name: {k: v for k, v in p.items() if k not in ("materials", "feed")}
            | {"insert_every": {t: f["insert_every"] for t, f in p["feed"].items()}}
            for name, p in physics.items()
        },
        "liggghts": liggghts_version(),
        "ratio": "variant rate / the run's own physics on the fewest ranks",
    }
    write_result(
        args.out, "paper_throughput", "Throughput of a flowing paper-scale state", setup, rows
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--restart", type=Path, help="a segment restart of a run on the study's screws")
    ap.add_argument("--periods", type=int, default=3, help="thermo periods per run (>= 2000 steps)")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/paper_throughput.json")
    args = ap.parse_args()
    if args.restart is None:
        args.restart = newest_restart(args.results / "screws30/sim/C/work")
        if args.restart is None:
            raise SystemExit(
                f"no segment restart under {args.results}/screws30/sim/C/work: run "
                "bench/overlays/screws30.yaml first (docs/benchmarks.md)"
            )
    run(args)


if __name__ == "__main__":
    main()
