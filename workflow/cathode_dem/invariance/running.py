"""Running LIGGGHTS (progress from its log, errors raised with its ERROR lines), a motion
run in resumable segments, and the plug's preparation (stages 1 and 2: insertion and
compaction)."""

from __future__ import annotations

import math
import os
import resource
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cathode_dem.invariance import segments
from cathode_dem.invariance.analysis import (
    AM_TYPE,
    BC_TYPE,
    overlaps,
    rng_seed,
    solid_fraction,
)
from cathode_dem.invariance.configuration import Protocol
from cathode_dem.invariance.decks import (
    render_insertion_deck,
    render_motion_deck,
    write_data,
)
from cathode_dem.invariance.meshes import (
    Z_OFFSET,
    die_meshes,
    simulation_box,
    write_meshes,
)
from cathode_dem.simulate import liggghts_log
from cathode_dem.simulate.restarts import part_name
from cathode_dem.simulate.snapshots import read_dump

#: Where progress lines go: one call per line.
Progress = Callable[[str], None]


def progress_to_stderr(line: str) -> None:
    """Default progress sink: one line to stderr."""
    print(line, file=sys.stderr, flush=True)


def read_die_dump(path: Path | str) -> dict:
    """A LIGGGHTS dump with its heights in the die's coordinates (die exit at z = 0)."""
    snap = read_dump(path)
    snap["x"][:, 2] -= Z_OFFSET
    return snap


def run_liggghts(
    workdir: Path,
    label: str,
    total_steps: int,
    progress: Progress = progress_to_stderr,
    timeout: float | None = None,
    expect: str = "dumps/final.dump",
    log: str = "log.liggghts",
    first_step: int = 0,
) -> dict:
    """Run ``liggghts -in in.deck`` in ``workdir`` (its log to ``log``); a progress line per
    thermo row (at most every 5 s; ``first_step``: where a run resumed from a restart
    starts, for the time left); raise ``RuntimeError`` with LIGGGHTS's ERROR lines on
    failure (non-zero exit or no ``expect`` file)."""
    exe = shutil.which("liggghts")
    if exe is None:
        raise FileNotFoundError("liggghts is not on PATH")
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    cmd = [exe, "-in", "in.deck", "-log", log, "-echo", "none"]
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    log_path = workdir / log
    screen_path = log_path.with_suffix(".screen")
    log_path.unlink(missing_ok=True)
    with open(screen_path, "w") as screen:
        proc = subprocess.Popen(cmd, cwd=workdir, stdout=screen, stderr=subprocess.STDOUT, env=env)
        # LIGGGHTS block-buffers its screen output; the log is flushed per thermo row
        header: list[str] | None = None
        offset, pending, last = 0, "", -1e9
        try:
            while True:
                code = proc.poll()
                if log_path.exists():
                    with open(log_path, errors="replace") as fh:
                        fh.seek(offset)
                        chunk = fh.read()
                        offset = fh.tell()
                    *complete, pending = (pending + chunk).split("\n")
                    for line in complete:
                        parts = line.split()
                        if parts[:1] == ["Step"]:
                            header = parts
                        elif header and len(parts) == len(header) and parts[0].isdigit():
                            step, elapsed = int(parts[0]), time.monotonic() - start
                            if elapsed - last >= 5.0 or step >= total_steps:
                                last = elapsed
                                share = step / max(total_steps, 1)
                                done = step - first_step
                                left = elapsed * (total_steps - step) / done if done > 0 else None
                                atoms = parts[header.index("Atoms")] if "Atoms" in header else "?"
                                progress(
                                    f"[invariance] {label}: step {step}/{total_steps} "
                                    f"({100 * share:.0f} %), {atoms} particles, elapsed "
                                    f"{elapsed:.0f} s"
                                    + (f", ~{left:.0f} s left" if left is not None else "")
                                )
                if code is not None:
                    break
                if timeout is not None and time.monotonic() - start > timeout:
                    raise TimeoutError(f"{label}: LIGGGHTS ran longer than {timeout} s")
                time.sleep(0.5)
        except BaseException:
            proc.kill()
            proc.wait()
            raise
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - usage.ru_utime - usage.ru_stime
    log_text = liggghts_log.read_log(log_path)
    if code != 0 or not (workdir / expect).exists():
        errors = liggghts_log.liggghts_errors(log_text, liggghts_log.read_log(screen_path))
        raise RuntimeError(
            f"{label}: LIGGGHTS failed (exit code {code}): "
            + ("; ".join(errors) or f"no ERROR line, see {screen_path.name}")
            + f"\n  run folder: {workdir}"
        )
    thermo = liggghts_log.thermo_by_header(log_text)
    return {
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "thermo": thermo,
        "particle_steps": segments.particle_steps(thermo),
        "warnings": liggghts_log.liggghts_warnings(log_text)[:20],
    }


def run_motion(
    settings: dict,
    layout: dict,
    phases: list[tuple[str, int, float]],
    thermo_every: int,
    workdir: Path,
    label: str,
    progress: Progress = progress_to_stderr,
    frames: tuple[str, int] | None = None,
    stressed: tuple[str, ...] = (),
    segment_steps: int | None = None,
    timeout: float | None = None,
) -> dict:
    """The piston's ``phases`` on ``workdir/plug.data`` (meshes in ``workdir/meshes``), in
    segments of ``segment_steps`` (None: one per phase), continuing after the segments a
    killed call with the same decks finished (``segments``); ``timeout`` is per launch.
    Returns the run's times, thermo rows and particle-steps over all its segments."""
    workdir = Path(workdir)
    plan = segments.plan_segments(phases, segment_steps)
    decks = [
        render_motion_deck(settings, layout, seg, thermo_every, frames, stressed) for seg in plan
    ]
    fp = segments.fingerprint(decks, workdir)
    done = segments.resume_point(workdir, fp)
    total, resumed = plan[-1].end, len(done)
    if done:
        progress(
            f"[invariance] {label}: resuming after segment {len(done)} of {len(plan)} "
            f"(step {plan[len(done) - 1].end} of {total})"
        )
    for seg, deck in list(zip(plan, decks, strict=True))[resumed:]:
        (workdir / "in.deck").write_text(deck)
        run = run_liggghts(
            workdir,
            label if len(plan) == 1 else f"{label}, segment {seg.index + 1}/{seg.count}",
            total,
            progress,
            timeout,
            expect=part_name(seg.restart_out),
            log=f"logs/segment_{seg.index:03d}.log",
            first_step=seg.start,
        )
        segments.record_segment(workdir, fp, done, seg, run)
    return segments.combined(done, len(plan) - resumed)


def fresh_run_folder(workdir: Path) -> Path:
    """An empty run folder with ``dumps/`` (a previous run there is removed)."""
    workdir = Path(workdir)
    if workdir.exists():
        shutil.rmtree(workdir)
    (workdir / "dumps").mkdir(parents=True)
    return workdir


def prepare_plug(
    settings: dict,
    protocol: Protocol,
    speed: float,
    workdir: Path,
    progress: Progress = progress_to_stderr,
    seed: int = 0,
) -> dict:
    """Stages 1 and 2: insert the loose plug, compact it to ``packing_fraction``, let it rest;
    ``seed`` picks the packing realization (``decks.insertion_seeds``, ``analysis.rng_seed``).

    Returns the plug (``dumps/final.dump`` of the compaction), the piston's height
    on it and the preparation's counts and times.
    """
    die = protocol.die
    workdir = fresh_run_folder(workdir)
    h_ins = protocol.insertion_height()
    z_plug_top = die.cone_height + h_ins
    z_piston = z_plug_top + protocol.piston_gap
    z_top = z_piston + protocol.barrel_above_piston
    layout = {
        "box": simulation_box(die, z_top),
        "z_plug_top": z_plug_top,
        "meshes": ["barrel", "cone", "lid", "piston"],
    }
    stats = write_meshes(
        die_meshes(die, z_top, z_piston, protocol.piston_clearance, closed=True),
        workdir / "meshes",
    )
    label = f"plug ({settings['preset']} materials)"
    progress(f"[invariance] {label}: inserting a loose plug {1e6 * h_ins:.0f} um above the cone")
    (workdir / "in.deck").write_text(render_insertion_deck(settings, protocol, layout, seed))
    inserted_run = run_liggghts(
        workdir, label + ", insertion", 1, progress, expect="dumps/inserted.dump"
    )
    inserted = read_die_dump(workdir / "dumps" / "inserted.dump")
    solid = float(np.sum(4.0 / 3.0 * math.pi * inserted["radius"] ** 3))
    z_target = (
        die.cone_height + (solid / protocol.packing_fraction - die.cone_volume) / die.barrel_area
    )
    if z_target >= z_piston:
        raise RuntimeError(
            f"{label}: the loose plug is already denser than {protocol.packing_fraction}"
        )
    dt = settings["dt"]
    fast = protocol.compaction_speed_factor * speed
    phases = [
        ("compaction", max(1, math.ceil((z_piston - z_target) / fast / dt)), -fast),
        ("unloading", max(1, math.ceil(protocol.unload / fast / dt)), fast),
        ("rest", max(10, math.ceil(protocol.hold_time / dt)), 0.0),
    ]
    total = sum(n for _, n, _ in phases)
    z_end = z_piston - phases[0][1] * dt * fast + phases[1][1] * dt * fast

    compact = fresh_run_folder(workdir / "compaction")
    shutil.copytree(workdir / "meshes", compact / "meshes")
    write_data(compact / "plug.data", inserted, layout["box"], settings["materials"]["density"])
    progress(
        f"[invariance] {label}: {len(inserted['id'])} particles, compacting to "
        f"{protocol.packing_fraction} at {1e3 * fast:.3g} mm/s, unloading by "
        f"{1e6 * protocol.unload:.2g} um, resting ({total} steps)"
    )
    compact_run = run_motion(
        settings,
        layout,
        phases,
        max(1, total // protocol.thermo_points),
        compact,
        label + ", compaction",
        progress,
    )
    plug = read_die_dump(compact / "dumps" / "final.dump")
    if len(plug["id"]) != len(inserted["id"]):
        raise RuntimeError(f"{label}: {len(inserted['id']) - len(plug['id'])} particles lost")
    x, r, t = plug["x"], plug["radius"], np.asarray(plug["type"])
    rb = die.r_barrel
    state = solid_fraction(
        x,
        r,
        t,
        lambda q: np.hypot(q[:, 0], q[:, 1]) <= die.radius_at(q[:, 2]),
        [-rb, -rb, 0.0],
        [rb, rb, z_end],
        protocol.monte_carlo_points,
        rng_seed(21, seed),
    )
    return {
        "preset": settings["preset"],
        "dump": str(compact / "dumps" / "final.dump"),
        "z_piston": z_end,
        "insertion_height": h_ins,
        "inserted": {"AM": int((t == AM_TYPE).sum()), "BC": int((t == BC_TYPE).sum())},
        "insert_volume_fraction_achieved": solid
        / (die.cone_volume + die.barrel_area * (z_plug_top - die.cone_height)),
        "packing_fraction_target": protocol.packing_fraction,
        "solid_fraction_barrel_cone": state["solid_fraction"],
        "overlap": overlaps(x, r, t),
        "max_speed_at_end": float(np.linalg.norm(plug["v"], axis=1).max()),
        "plug_height": z_end - die.cone_height,
        "steps": {name: n for name, n, _ in phases},
        "compaction_speed": fast,
        "wall_time_s": inserted_run["wall_time_s"] + compact_run["wall_time_s"],
        "cpu_time_s": inserted_run["cpu_time_s"] + compact_run["cpu_time_s"],
        "mesh_quality": stats,
    }
