"""Benchmark 2: overhead of the simulate stage against one plain LIGGGHTS run.

Case C of the default preset with ``simulation.max_revolutions`` cut to a few segments
(``--segments``, default segment length). Stage: ``runcontrol.CaseRun.run`` (one
LIGGGHTS process per segment: restart read/write, dumps, thermo monitoring,
progress file, steady-state test) plus ``CaseRun.finalize`` (snapshots.h5, VTK, run.json).
Baseline: the same plan rendered by ``deck.render_deck`` run as one LIGGGHTS
process from step 0 to the same final step, with the monitoring stripped
(``check/timestep/gran`` removed, thermo reduced to ``step atoms``); it still writes
its final restart and dump, as the deck requires. Then the plain deck on 1 and 2
MPI ranks (``processors 1 1 N``). Runs are interleaved and repeated (medians). The
target is judged on CPU time (user + sys of LIGGGHTS and the driver), which other
users' load on a shared machine does not inflate; wall times are listed too.
"""

from __future__ import annotations

import argparse
import copy
import os
import resource
import shutil
import subprocess
import tempfile
from pathlib import Path

import yaml
from cathode_dem.geometry import build, lab
from cathode_dem.io import read_json
from cathode_dem.simulate import initial_state, runcontrol, runplan
from cathode_dem.simulate.deck import INITIAL_STATE_FILE, render_deck
from cathode_dem.startup import validate
from common import ROOT, liggghts_version, median, row, timed, write_result

TARGET_OVERHEAD = 0.05


def cpu_timed(fn):
    """Wall time, CPU time (user + sys of this process and its reaped children) and result."""
    who = (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
    before = [resource.getrusage(w) for w in who]
    wall, out = timed(fn)
    after = [resource.getrusage(w) for w in who]
    cpu = sum(
        a.ru_utime + a.ru_stime - b.ru_utime - b.ru_stime
        for a, b in zip(after, before, strict=True)
    )
    return wall, cpu, out


def _launcher(ranks: int) -> list[str]:
    if os.geteuid() == 0:
        os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return ["mpirun", "--oversubscribe", "--bind-to", "none", "-n", str(ranks)]


def run_liggghts(workdir: Path, deck: str, variables: dict, ranks: int = 1) -> str:
    """Run ``deck`` (written to ``in.bench``) in ``workdir`` with ``variables`` as
    ``-var`` pairs; return its log. A failed run raises RuntimeError with its output's end."""
    (workdir / "in.bench").write_text(deck)
    cmd = [*_launcher(ranks), "liggghts", "-in", "in.bench", "-log", "log.bench", "-echo", "none"]
    for key, value in variables.items():
        cmd += ["-var", key, str(value)]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"LIGGGHTS failed ({workdir}):\n{res.stdout[-2000:]}")
    return (workdir / "log.bench").read_text()


def plain_deck(plan: dict) -> str:
    """The case's deck without monitoring: no time-step check, thermo ``step atoms``."""
    lines = []
    for line in render_deck(plan).splitlines():
        if line.startswith("fix timestep_check"):
            continue
        if line.startswith("thermo_style"):
            line = "thermo_style custom step atoms"
        lines.append(line)
    return "\n".join(lines) + "\n"


def particle_steps(log_text: str) -> tuple[int, float]:
    """Final step and particle-steps (trapezoid over thermo rows) of a LIGGGHTS log."""
    rows, width, col = [], 0, None
    for line in log_text.splitlines():
        parts = line.split()
        if parts[:1] == ["Step"] and "Atoms" in parts:
            width, col = len(parts), parts.index("Atoms")
        elif col is not None and len(parts) == width and parts[0].isdigit():
            rows.append((int(parts[0]), float(parts[col])))
        elif line.startswith("Loop time"):
            col = None
    steps = sum(
        (b[0] - a[0]) * 0.5 * (a[1] + b[1]) for a, b in zip(rows[:-1], rows[1:], strict=True)
    )
    return rows[-1][0], steps


def run_plain(plan: dict, geometry_dir: Path, workdir: Path, ranks: int) -> dict:
    """One LIGGGHTS process from step 0 to the plan's final step."""
    shutil.rmtree(workdir, ignore_errors=True)
    (workdir / "meshes").mkdir(parents=True)
    for name in [*plan["wall_meshes"], "outlet"]:
        shutil.copyfile(geometry_dir / f"{name}.stl", workdir / "meshes" / f"{name}.stl")
    # the same packed start as the stage's (none if the plan starts otherwise)
    initial_state.write_for_plan(plan, workdir / "meshes", workdir / INITIAL_STATE_FILE)
    upto = plan["max_segments"] * plan["segment_steps"]
    variables = dict(
        resume=0,
        restart_in="none",
        upto=upto,
        restart_out="final.restart",
        snapshot_out="final.dump",
        feed_am=1,
        feed_bc=1,
    )
    wall, cpu, log_text = cpu_timed(
        lambda: run_liggghts(workdir, plain_deck(plan), variables, ranks)
    )
    step, psteps = particle_steps(log_text)
    return {"wall": wall, "cpu": cpu, "step": step, "particle_steps": psteps}


def run_stage(plan: dict, geometry_dir: Path, workdir: Path) -> dict:
    """The simulate stage: CaseRun.run (segments) and finalize, from a fresh work folder."""
    shutil.rmtree(workdir, ignore_errors=True)
    case = runcontrol.CaseRun(plan, render_deck(plan), geometry_dir, workdir / "work", _launcher(1))
    wall_run, cpu_run, progress = cpu_timed(case.run)
    wall_fin, _ = timed(
        lambda: case.finalize(
            progress, workdir / "run.json", workdir / "snapshots.h5", workdir / "vtk", "bench"
        )
    )
    segs = progress["segments"]
    return {
        "wall": wall_run,
        "cpu": cpu_run,
        "wall_with_finalize": wall_run + wall_fin,
        "step": segs[-1]["step_end"],
        "particle_steps": sum(
            particle_steps((workdir / "work" / s["log"]).read_text())[1] for s in segs
        ),
        "segments": len(segs),
        "atoms": segs[-1]["atoms"],
        "liggghts_wall": sum(s["wall_time"] for s in segs),
    }


def make_plans(segments: int, quick: bool, tmp: Path) -> tuple[dict, dict, Path]:
    """Plans of case C (1 and 2 ranks) and the geometry folder, built into ``tmp``."""
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    if quick:  # smallest: the smoke preset's short segments
        smoke = yaml.safe_load((ROOT / "config/smoke.yaml").read_text())
        config["simulation"]["segment_revolutions"] = smoke["simulation"]["segment_revolutions"]
        config["simulation"]["thermo_per_segment"] = 2
    sim = config["simulation"]
    sim["max_revolutions"] = segments * sim["segment_revolutions"]
    # a fixed number of segments is timed, not a steady state: the window fits the run
    config["steady_state"]["window_segments"] = segments
    cases = {c["case"]: c for c in validate(config, ROOT)}
    g = config["geometry"]
    build.build_geometry(
        lab=lab.load_lab_parameters(ROOT / g["lab_parameters"]),
        outlet_diameter=g["outlet_diameter"],
        keep_length_fraction=g["keep_length_fraction"],
        filament_length_diameters=g["filament_length_diameters"],
        resolution=g.get("resolution", {}),
        min_clearance=g["min_clearance"],
        outdir=tmp / "geometry",
    )
    geo = read_json(tmp / "geometry/geometry.json")
    plan1 = runplan.build_plan(config, cases["C"], geo)
    config2 = copy.deepcopy(config)
    config2["simulation"]["mpi_ranks"] = 2
    plan2 = runplan.build_plan(config2, cases["C"], geo)
    return plan1, plan2, tmp / "geometry"


def run(quick: bool, repeats: int, segments: int, out: Path) -> None:
    with tempfile.TemporaryDirectory(prefix="bench_dem_") as tmpdir:
        tmp = Path(tmpdir)
        plan1, plan2, geo = make_plans(segments, quick, tmp)
        res: dict[str, list[dict]] = {"stage": [], "plain": [], "plain2": []}
        for k in range(repeats):
            res["stage"].append(run_stage(plan1, geo, tmp / f"stage{k}"))
            res["plain"].append(run_plain(plan1, geo, tmp / f"plain{k}", 1))
            res["plain2"].append(run_plain(plan2, geo, tmp / f"plain2_{k}", 2))
            print({key: v[-1] for key, v in res.items()}, flush=True)
    med = {
        key: {f: median([r[f] for r in v]) for f in ("wall", "cpu", "particle_steps")}
        for key, v in res.items()
    }
    med["stage"]["wall_with_finalize"] = median([r["wall_with_finalize"] for r in res["stage"]])
    steps = res["plain"][0]["step"]
    assert all(r["step"] == steps for v in res.values() for r in v), "runs ended at different steps"
    rate = {key: m["particle_steps"] / m["wall"] for key, m in med.items()}
    overhead = med["stage"]["wall"] / med["plain"]["wall"] - 1
    overhead_fin = med["stage"]["wall_with_finalize"] / med["plain"]["wall"] - 1
    overhead_cpu = med["stage"]["cpu"] / med["plain"]["cpu"] - 1
    ok = overhead_cpu <= TARGET_OVERHEAD
    rows = [
        row(
            "case C, 1 rank",
            "simulate stage (CaseRun.run), particle-steps/s",
            rate["stage"],
            "1/s",
            "plain deck, one process",
            rate["plain"],
            ratio=rate["stage"] / rate["plain"],
        ),
        row(
            "case C, 1 rank",
            "simulate stage CPU time (LIGGGHTS + driver)",
            med["stage"]["cpu"],
            "s",
            "plain deck, one process",
            med["plain"]["cpu"],
            f"overhead <= {TARGET_OVERHEAD:.0%}",
            ok,
            f"overhead {overhead_cpu:+.1%}"
            + ("" if ok else f", target missed by {overhead_cpu - TARGET_OVERHEAD:.1%} points"),
        ),
        row(
            "case C, 1 rank",
            "simulate stage wall time",
            med["stage"]["wall"],
            "s",
            "plain deck, one process",
            med["plain"]["wall"],
            note=f"overhead {overhead:+.1%}; wall time on a shared machine, other users' "
            "load dominates: the CPU row is the measure",
        ),
        row(
            "case C, 1 rank",
            "simulate stage + finalize wall time",
            med["stage"]["wall_with_finalize"],
            "s",
            "plain deck, one process",
            med["plain"]["wall"],
            note=f"overhead {overhead_fin:+.1%} (snapshots.h5, VTK, run.json)",
        ),
        row(
            "case C, plain deck",
            "2 MPI ranks, particle-steps/s",
            rate["plain2"],
            "1/s",
            "1 rank",
            rate["plain"],
            note="processors 1 1 2",
        ),
    ]
    setup = {
        "case": "C (side_by_side, low cohesion, 500 rpm), default preset",
        "segments": res["stage"][0]["segments"],
        "segment_steps": plan1["segment_steps"],
        "final_step": steps,
        "simulated_time_s": runplan.simulated_time(plan1, steps),
        "particles_at_end": res["stage"][0]["atoms"],
        "particle_steps": med["plain"]["particle_steps"],
        "repeats": repeats,
        "liggghts": liggghts_version(),
        "mpi": subprocess.run(
            ["mpirun", "--version"], capture_output=True, text=True
        ).stdout.splitlines()[0],
    }
    write_result(out, "dem", "DEM stage overhead", setup, rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 smoke-length segments, once")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--segments", type=int, default=6)
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/dem.json")
    args = ap.parse_args()
    segments = 2 if args.quick else args.segments
    run(args.quick, 1 if args.quick else args.repeats, segments, args.out)


if __name__ == "__main__":
    main()
