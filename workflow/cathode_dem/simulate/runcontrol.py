"""Segmented, restartable LIGGGHTS runs that stop once the extruder is filled and steady.

A case runs as a sequence of segments, one LIGGGHTS process each: segment k
reads the restart file of segment k-1, runs a fixed number of steps, writes
its own restart and a particle dump. After every segment ``progress.json`` is
rewritten atomically, so a killed run (LIGGGHTS, this driver or snakemake)
resumes from the last complete segment. The work folder lives beside, not
inside, the rule's declared outputs, because Snakemake deletes those before
re-running a job. Restart files of a different deck or mesh set are never
reused (a fingerprint in ``progress.json`` guards this). A segment's counters
come from its log (``liggghts_log``), the decision to stop from
``steady_state``; ``outputs`` writes the finished case.

LIGGGHTS writes a segment's restart and dump under temporary names; they are
renamed only after LIGGGHTS has exited and the restart has been checked
complete, and its size and SHA-256 go into the segment's record. Before a
restart is read it is checked against that record: a damaged one is set aside
(``restart/set-aside/``) and the run resumes from the segment before. The
launcher runs in a session of its own (``supervise``): when the driver stops
(a signal, or its snakemake is gone) it ends every process of the run before
it lets go of the work folder's lock.
"""

from __future__ import annotations

import logging
import math
import os
import shutil
import signal
import time
from dataclasses import dataclass
from pathlib import Path

from cathode_dem.io import read_json, write_json
from cathode_dem.packing import fill_fraction
from cathode_dem.simulate import (
    deck,
    feed_layer,
    feed_schedule,
    initial_state,
    liggghts_log,
    outputs,
    restarts,
    runplan,
    snapshots,
    steady_state,
    supervise,
)

log = logging.getLogger(__name__)
DECK_NAME = "in.liggghts"
SET_ASIDE = "restart/set-aside"
#: The folders a segment writes into.
OUTPUT_DIRS = ("restart", "dumps", "logs")
#: What LIGGGHTS writes when a signal stops it (~a restart's size): a run resumes from its
#: segments' checked restarts instead.
FORCED_RESTARTS = "restart_forced_liggghts_*.data"


class SimulationError(RuntimeError):
    """A LIGGGHTS run failed; the message carries its error text and the log path."""


class RunStopped(BaseException):
    """The run was told to stop (a signal, or its workflow is gone); the message says why.

    A BaseException, so that no ``except Exception`` on the way out swallows it.
    """


@dataclass
class SegmentResult:
    """Counters of one segment, from the first and last thermo rows of its log."""

    index: int
    step_start: int
    step_end: int
    atoms: int
    n_am: int
    n_bc: int
    mass_in: dict
    count_in: dict
    count_prefill: dict
    mass_out: dict
    count_out: dict
    wall_time: float
    particle_steps: float
    feed: dict
    timestep_check: dict
    fill_fraction: float
    die_axial_force: float
    #: what the crammer's push on the layer at the segment's end presses on its base (Pa)
    crammer_pressure: float | None

    def as_dict(self) -> dict:
        return dict(self.__dict__)


class CaseRun:
    """Drives the segments of one case in its work folder."""

    def __init__(
        self, plan: dict, deck_text: str, geometry_dir: Path, workdir: Path, launcher: list[str]
    ):
        self.plan = plan
        self.deck_text = deck_text
        self.geometry_dir = Path(geometry_dir)
        self.workdir = Path(workdir)
        self.launcher = launcher
        self.progress_path = self.workdir / "progress.json"
        # our parent is the snakemake job that started us: if it goes, we stop
        self._orphaned = supervise.parent_watch()
        self._lock = supervise.WorkFolderLock(self.workdir)

    # -- set-up and resume -------------------------------------------------
    def prepare(self) -> dict:
        """Lay out the work folder; return progress (fresh, or resumed if compatible)."""
        mesh_dir = self.workdir / "meshes"
        mesh_dir.mkdir(parents=True, exist_ok=True)
        for name in [*self.plan["wall_meshes"], "outlet"]:
            src = self.geometry_dir / f"{name}.stl"
            dst = mesh_dir / f"{name}.stl"
            if not dst.exists() or dst.read_bytes() != src.read_bytes():
                shutil.copyfile(src, dst)
        restarts.clear_parts(self.workdir, OUTPUT_DIRS)
        for forced in self.workdir.glob(FORCED_RESTARTS):
            log.info("deleting %s: LIGGGHTS wrote it when stopped; never read", forced.name)
            forced.unlink()
        (self.workdir / DECK_NAME).write_text(self.deck_text)
        fp = restarts.fingerprint(self.deck_text, mesh_dir)
        if self.progress_path.exists():
            progress = read_json(self.progress_path)
            if progress.get("fingerprint") == fp:
                self.drop_damaged_restarts(progress)
                if progress["segments"]:
                    log.info(
                        "resuming after segment %d of a previous run",
                        len(progress["segments"]) - 1,
                    )
                    before = progress.get("mpi_ranks", self.plan["mpi_ranks"])
                    if before != self.plan["mpi_ranks"]:
                        log.info(
                            "on %d MPI ranks where its earlier segments ran on %d (a restart "
                            "is read on any rank count)",
                            self.plan["mpi_ranks"],
                            before,
                        )
                        progress["mpi_ranks"] = self.plan["mpi_ranks"]
                        write_json(self.progress_path, progress)
                    return progress
                progress["initial_state"] = self._write_initial_state(mesh_dir)
                write_json(self.progress_path, progress)
                return progress
            log.info("deck or meshes changed since the previous run: starting over")
        for sub in OUTPUT_DIRS:
            for f in (self.workdir / sub).iterdir():
                if f.is_file():
                    f.unlink()
        progress = {"fingerprint": fp, "mpi_ranks": self.plan["mpi_ranks"], "segments": []}
        progress["initial_state"] = self._write_initial_state(mesh_dir)
        write_json(self.progress_path, progress)
        return progress

    def _write_initial_state(self, mesh_dir: Path) -> dict | None:
        """Write the packed extruder a fresh start reads, if the plan asks for one (seeded).

        Returns what it packed (counts, solid fraction and AM volume fraction of the
        modelled free volume), for run.json.
        """
        packed = initial_state.write_for_plan(
            self.plan, mesh_dir, self.workdir / deck.INITIAL_STATE_FILE
        )
        if packed is not None:
            log.info(
                "initial state: %d AM and %d BC particles packed in barrel and die (%s "
                "layout), solid fraction %.3f, AM volume fraction %.3f",
                packed["particles"]["AM"],
                packed["particles"]["BC"],
                self.plan["prefill"]["layout"]["feeding"],
                packed["solid_fraction"],
                packed["am_volume_fraction"],
            )
        return packed

    def drop_damaged_restarts(self, progress: dict) -> None:
        """Forget the newest segments whose restart file is missing or damaged.

        Called before a restart is read. A damaged file is moved to
        ``restart/set-aside/`` (kept for inspection, never read again); the run
        resumes from the newest segment whose restart is intact, or from the
        start if none is. Rewrites progress.json if it drops anything.
        """
        segments = progress["segments"]
        dropped: list[int] = []
        while segments:
            record = segments[-1]
            defect = restarts.recorded_restart_defect(self.workdir, record)
            if defect is None:
                break
            path = self.workdir / record["restart"]
            if path.exists():
                aside = self.workdir / SET_ASIDE
                aside.mkdir(exist_ok=True)
                target = aside / f"{path.name}.{time.strftime('%Y%m%dT%H%M%S')}"
                os.replace(path, target)
                log.warning(
                    "restart file %s of segment %d is %s: set aside as %s",
                    path,
                    record["index"],
                    defect,
                    target,
                )
            elif not dropped:  # older ones are missing by design (only two are kept)
                log.warning("restart file %s of segment %d is missing", path, record["index"])
            dropped.append(record["index"])
            segments.pop()
        if not dropped:
            return
        if segments:
            log.warning(
                "resuming from segment %d, the newest with an intact restart file "
                "(segment(s) %s run again)",
                segments[-1]["index"],
                ", ".join(map(str, sorted(dropped))),
            )
        else:
            log.warning(
                "no intact restart file left: case %s starts again from the beginning",
                self.plan["case"],
            )
        write_json(self.progress_path, progress)

    # -- one segment -------------------------------------------------------
    def run_segment(self, index: int, progress: dict) -> SegmentResult:
        """Run segment ``index`` (resuming from ``index - 1``) and record it."""
        plan = self.plan
        feed_am, feed_bc = feed_schedule.segment_feed(plan, index, progress["segments"])
        upto = (index + 1) * plan["segment_steps"]
        restart_out = f"restart/segment_{index:05d}.restart"
        dump_out = f"dumps/segment_{index:05d}.dump"
        # LIGGGHTS writes under these names; renamed once complete and checked
        restart_part, dump_part = (restarts.part_name(name) for name in (restart_out, dump_out))
        log_file = f"logs/segment_{index:05d}.log"
        screen_file = self.workdir / f"logs/segment_{index:05d}.screen"
        restart_in = progress["segments"][-1]["restart"] if index > 0 else "none"
        variables = {
            "resume": int(index > 0),
            "restart_in": restart_in,
            "upto": upto,
            "restart_out": restart_part,
            "snapshot_out": dump_part,
            "feed_am": feed_am,
            "feed_bc": feed_bc,
        }
        cmd = [*self.launcher, "liggghts", "-in", DECK_NAME, "-log", log_file, "-echo", "none"]
        for key, value in variables.items():
            cmd += ["-var", key, str(value)]
        for stale in (restart_out, dump_out, restart_part, dump_part):
            (self.workdir / stale).unlink(missing_ok=True)
        reason = self._orphaned()
        if reason:
            raise RunStopped(reason)
        start = time.monotonic()
        with open(screen_file, "w") as screen:
            launched = None
            try:
                with supervise.signals_deferred():  # a signal now lands inside this try
                    launched = supervise.Launched(cmd, self.workdir, screen)
                self._lock.note_session(launched.sid)
                outcome = launched.wait(stop=self._orphaned)
            finally:  # whatever ends the wait (a signal too), no process of the run survives it
                if launched is not None:
                    launched.end()
        if isinstance(outcome, str):
            raise RunStopped(outcome)
        code = outcome
        wall = time.monotonic() - start
        log_text = liggghts_log.read_log(self.workdir / log_file)
        screen_text = liggghts_log.read_log(screen_file)
        rows = liggghts_log.segment_thermo(log_text)
        done = (self.workdir / dump_part).exists() and (self.workdir / restart_part).exists()
        if code != 0 or not done or len(rows) < 2:
            errors = liggghts_log.failure_reasons(log_text, screen_text)
            raise SimulationError(
                f"LIGGGHTS failed in segment {index} of case {plan['case']} (exit code {code}):\n  "
                + "\n  ".join(errors[:5])
                + f"\n  log: {self.workdir / log_file}\n  screen output: {screen_file}"
            )
        defect = restarts.restart_defect(self.workdir / restart_part)
        if defect is not None:
            raise SimulationError(
                f"segment {index} of case {plan['case']}: the restart file LIGGGHTS wrote is "
                f"{defect} (is the disk full?); log: {self.workdir / log_file}"
            )
        snap = snapshots.read_dump(self.workdir / dump_part)
        crammer = plan["feed_crammer"]
        result = SegmentResult(
            index=index,
            **liggghts_log.segment_counters(rows),
            wall_time=wall,
            feed={"AM": feed_am, "BC": feed_bc},
            fill_fraction=fill_fraction(snap, plan["fill_region"], plan["free_volume"]),
            crammer_pressure=None
            if crammer is None
            else feed_layer.pressure_on_base(crammer, snap, plan["materials"]["density"]),
        )
        size, digest = restarts.publish(self.workdir, restart_part, restart_out)
        restarts.publish(self.workdir, dump_part, dump_out)
        record = result.as_dict() | {
            "restart": restart_out,
            "restart_bytes": size,
            "restart_sha256": digest,
            "dump": dump_out,
            "log": log_file,
        }
        progress["segments"].append(record)
        write_json(self.progress_path, progress)
        restarts.prune(self.workdir, progress["segments"])
        return result

    # -- the whole case ----------------------------------------------------
    def _on_signal(self, signum, frame):  # noqa: ARG002
        # raised wherever the driver is; run_segment's clean-up ends LIGGGHTS on the way out
        raise RunStopped(f"received {signal.Signals(signum).name}")

    def run(self) -> dict:
        """Run segments until filled and steady, or the revolution limit; return the progress.

        SIGTERM, SIGINT (Ctrl-C) and SIGHUP, or the loss of the snakemake job that
        started it, end the running LIGGGHTS (every process of it) and then this
        run, with exit code 1; the lock is released only after that.
        """
        previous = {s: signal.signal(s, self._on_signal) for s in supervise.STOP_SIGNALS}
        plan = self.plan
        try:
            self._take_lock()
            progress = self.prepare()
            # a resumed run may already be stationary (killed between its last segment and the end)
            stationary, metrics = self._steady(progress)
            while not stationary and len(progress["segments"]) < plan["max_segments"]:
                self.drop_damaged_restarts(progress)
                index = len(progress["segments"])
                self.run_segment(index, progress)
                self._check_losses(progress)
                stationary, metrics = self._steady(progress)
                self._report(progress, metrics)
        except RunStopped as stop:
            self.release()  # safe: run_segment ended every process of the run on its way out
            log.warning("%s: stopped case %s; re-run the workflow to resume", stop, plan["case"])
            raise SystemExit(1) from None
        except BaseException:
            self.release()
            raise
        finally:
            for s, handler in previous.items():
                signal.signal(s, handler)
        progress["stop_reason"] = "steady_state" if stationary else "max_revolutions"
        progress["steady_state_metrics"] = metrics
        if not stationary:
            log.warning(
                "case %s reached its limit of %g screw revolutions WITHOUT a filled, stationary "
                "extruder (filled: %s; last fill fraction %.3f, required %.3f): its results do "
                "not describe a steady extrusion",
                plan["case"],
                plan["max_revolutions"],
                metrics.get("filled", False),
                progress["segments"][-1]["fill_fraction"] if progress["segments"] else 0.0,
                plan["steady_state"]["min_fill_fraction"],
            )
        return progress

    def finalize(
        self, progress: dict, run_json: Path, snapshots_h5: Path, vtk_dir: Path, preset: str
    ) -> dict:
        """Write the outputs of the finished case (``outputs``), then unlock the work folder."""
        record = outputs.write_case_outputs(
            self.plan,
            progress,
            self.workdir,
            self.geometry_dir,
            run_json,
            snapshots_h5,
            vtk_dir,
            preset,
        )
        self.release()
        return record

    def release(self) -> None:
        """Unlock the work folder (``run`` keeps it locked for ``finalize``, which calls this)."""
        self._lock.release()

    def _take_lock(self) -> None:
        try:
            self._lock.acquire()
        except supervise.WorkFolderInUseError:
            raise SimulationError(
                f"{self.workdir} is in use by another run of case {self.plan['case']}"
            ) from None

    def _steady(self, progress: dict) -> tuple[bool, dict]:
        return steady_state.filled_and_stationary(progress["segments"], self.plan)

    def _check_losses(self, progress: dict) -> None:
        counts = outputs.totals(progress["segments"])
        fed = sum(counts["fed"].values()) + sum(counts["prefilled"].values())
        lost = counts["lost"]
        limit = self.plan["lost_fraction_limit"]
        if fed > 0 and lost > limit * fed:
            raise SimulationError(
                f"case {self.plan['case']}: {lost} of {fed} particles ({lost / fed:.1%}) left "
                f"through the walls, more than the limit {limit:.1%} "
                "(simulation.lost_fraction_limit); check the mesh and the time step"
            )

    def _report(self, progress: dict, metrics: dict) -> None:
        segs = progress["segments"]
        last = segs[-1]
        left = seconds_left(segs, self.plan)
        flow = metrics.get("outlet_mass_flow")
        flow_text = f"{flow:.3e} kg/s" if flow is not None else "n/a (window not full)"
        die = outputs.die_load(last, self.plan["die_projected_area"])["die_axial_stress"]
        crammer = last.get("crammer_pressure")
        log.info(
            "segment %d/%d  t=%.4g s  %.2f rev  step %d  particles inside %d  fill %.3f  "
            "outlet flow %s  die stress %s%s  %.3g particle-steps/s  ~%s more to the "
            "%g-revolution limit at this particle count and rate",
            last["index"] + 1,
            self.plan["max_segments"],
            runplan.simulated_time(self.plan, last["step_end"]),
            runplan.revolutions(self.plan, last["step_end"]),
            last["step_end"],
            last["atoms"],
            last["fill_fraction"],
            flow_text,
            "n/a" if die is None else f"{die:.3g} Pa",
            "" if crammer is None else f"  crammer on the layer's base {crammer:.3g} Pa",
            left["rate"],
            _duration(left["seconds"]),
            self.plan["max_revolutions"],
        )


def seconds_left(segments: list[dict], plan: dict, recent: int = 3) -> dict:
    """Wall time the run still needs to its revolution limit, estimated from where it is now.

    The remaining segments' steps times the particles inside now, at the throughput
    (particle-steps per wall second) of the last ``recent`` segments. Not a bound: the
    steady-state stop may end the run sooner, and a filling extruder gains particles.
    """
    last = segments[-recent:]
    wall = sum(s["wall_time"] for s in last)
    rate = sum(s["particle_steps"] for s in last) / wall if wall > 0 else 0.0
    steps = (plan["max_segments"] - len(segments)) * plan["segment_steps"]
    seconds = steps * segments[-1]["atoms"] / rate if rate > 0 else float("nan")
    return {"seconds": seconds, "rate": rate}


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "unknown time"
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"
