"""Segmented, restartable LIGGGHTS runs that stop once the extruder is filled and steady.

A case runs as a sequence of segments, one LIGGGHTS process each: segment k
reads the restart file of segment k-1, runs a fixed number of steps, writes
its own restart and a particle dump. After every segment ``progress.json`` is
rewritten atomically, so a killed run (LIGGGHTS, this driver or snakemake)
resumes from the last complete segment. The work folder lives beside, not
inside, the rule's declared outputs, because Snakemake deletes those before
re-running a job. Restart files of a different deck or mesh set are never
reused (a fingerprint in ``progress.json`` guards this).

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

import fcntl
import hashlib
import json
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import numpy as np

from cathode_dem.io import read_json, write_json
from cathode_dem.properties import structure
from cathode_dem.properties.contacts import contact_pairs
from cathode_dem.simulate import restarts, supervise
from cathode_dem.simulate import snapshots as snap_io
from cathode_dem.simulate.deck import THERMO_COLUMNS
from cathode_dem.simulate.runplan import feed_schedule

log = logging.getLogger(__name__)
DECK_NAME = "in.liggghts"
SET_ASIDE = "restart/set-aside"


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

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def parse_thermo(text: str) -> list[dict[str, float]]:
    """Thermo rows of the last run in a LIGGGHTS log, keyed by THERMO_COLUMNS."""
    rows: list[dict[str, float]] = []
    in_block = False
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == ["Step"]:
            rows, in_block = [], True
            continue
        if in_block:
            if len(parts) == len(THERMO_COLUMNS):
                try:
                    rows.append(dict(zip(THERMO_COLUMNS, map(float, parts), strict=True)))
                    continue
                except ValueError:
                    pass
            if line.startswith("Loop time"):
                in_block = False
    return rows


def liggghts_errors(*texts: str) -> list[str]:
    """The ERROR lines LIGGGHTS printed (it sometimes prints none, only MPI_ABORT)."""
    found = []
    for text in texts:
        for line in text.splitlines():
            if "ERROR" in line and line.strip() not in found:
                found.append(line.strip())
    return found


def steady_state(
    segments: list[dict], densities: dict, cfg: dict, segment_time: float
) -> tuple[bool, dict]:
    """Is the extruder filled, and are its fill level and outlet stationary?

    Over the last ``window_segments`` (split in two halves): every segment's fill
    fraction is at least ``min_fill_fraction``, the mean fill of the halves differs
    by at most ``fill_tolerance`` (absolute), the outlet mass flow by at most
    ``flow_tolerance`` (relative to the mean) and the outlet AM volume fraction by
    at most ``am_fraction_tolerance`` (absolute); at least ``min_particles_out``
    leave in the window. Returns (stationary, metrics of the window).
    """
    window = cfg["window_segments"]
    metrics: dict = {"window_segments": window, "segments_available": len(segments)}
    if len(segments) < window or window < 2:
        return False, metrics
    recent = segments[-window:]
    half = window // 2
    halves = (recent[:half], recent[half:])

    def summary(part):
        m_am = sum(s["mass_out"]["AM"] for s in part)
        m_bc = sum(s["mass_out"]["BC"] for s in part)
        n = sum(s["count_out"]["AM"] + s["count_out"]["BC"] for s in part)
        v_am, v_bc = m_am / densities["AM"], m_bc / densities["BC"]
        frac = v_am / (v_am + v_bc) if v_am + v_bc > 0 else float("nan")
        fill = sum(s["fill_fraction"] for s in part) / len(part)
        return (m_am + m_bc) / (len(part) * segment_time), frac, n, fill

    (f1, a1, n1, c1), (f2, a2, n2, c2) = summary(halves[0]), summary(halves[1])
    mean_flow = 0.5 * (f1 + f2)
    # None: nothing left the outlet in a half, so neither can be judged stationary
    flow_change = abs(f2 - f1) / mean_flow if mean_flow > 0 else None
    am_change = abs(a2 - a1) if not (math.isnan(a1) or math.isnan(a2)) else None
    min_fill = min(s["fill_fraction"] for s in recent)
    filled = min_fill >= cfg["min_fill_fraction"]
    metrics.update(
        outlet_mass_flow=mean_flow,
        outlet_mass_flow_halves=[f1, f2],
        outlet_flow_relative_change=flow_change,
        outlet_am_volume_fraction_halves=[None if math.isnan(a) else a for a in (a1, a2)],
        outlet_am_fraction_change=am_change,
        particles_out_in_window=n1 + n2,
        fill_fraction_halves=[c1, c2],
        fill_fraction_change=abs(c2 - c1),
        fill_fraction_min_in_window=min_fill,
        filled=filled,
        min_fill_fraction=cfg["min_fill_fraction"],
        fill_tolerance=cfg["fill_tolerance"],
        flow_tolerance=cfg["flow_tolerance"],
        am_fraction_tolerance=cfg["am_fraction_tolerance"],
    )
    stationary = (
        filled
        and abs(c2 - c1) <= cfg["fill_tolerance"]
        and flow_change is not None
        and flow_change <= cfg["flow_tolerance"]
        and am_change is not None
        and am_change <= cfg["am_fraction_tolerance"]
        and n1 + n2 >= cfg["min_particles_out"]
    )
    return stationary, metrics


def fingerprint(deck_text: str, mesh_dir: Path) -> str:
    """Hash of the deck and meshes: restart files are only valid for the same pair."""
    h = hashlib.sha256(deck_text.encode())
    for mesh in sorted(mesh_dir.glob("*.stl")):
        h.update(mesh.name.encode())
        h.update(mesh.read_bytes())
    return h.hexdigest()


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
        self._lock_handle = None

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
        for sub in ("restart", "dumps", "logs"):
            (self.workdir / sub).mkdir(exist_ok=True)
            for part in (self.workdir / sub).glob(".*.part"):  # of a segment that never ended
                part.unlink()
        (self.workdir / DECK_NAME).write_text(self.deck_text)
        fp = fingerprint(self.deck_text, mesh_dir)
        if self.progress_path.exists():
            progress = read_json(self.progress_path)
            if progress.get("fingerprint") == fp:
                self.drop_damaged_restarts(progress)
                if progress["segments"]:
                    log.info(
                        "resuming after segment %d of a previous run",
                        len(progress["segments"]) - 1,
                    )
                return progress
            log.info("deck or meshes changed since the previous run: starting over")
        for sub in ("restart", "dumps", "logs"):
            for f in (self.workdir / sub).iterdir():
                if f.is_file():
                    f.unlink()
        progress = {"fingerprint": fp, "segments": []}
        write_json(self.progress_path, progress)
        return progress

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
        feed_am, feed_bc = feed_schedule(
            plan["feeding"],
            index,
            plan["sequential_cycle_segments"],
            plan["formulation"]["am_volume_fraction"],
        )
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
                self._note_session(launched.sid)
                outcome = launched.wait(stop=self._orphaned)
            finally:  # whatever ends the wait (a signal too), no process of the run survives it
                if launched is not None:
                    launched.end()
        if isinstance(outcome, str):
            raise RunStopped(outcome)
        code = outcome
        wall = time.monotonic() - start
        log_text = _read(self.workdir / log_file)
        screen_text = _read(screen_file)
        rows = parse_thermo(log_text)
        done = (self.workdir / dump_part).exists() and (self.workdir / restart_part).exists()
        if code != 0 or not done or len(rows) < 2:
            errors = liggghts_errors(log_text, screen_text) or [
                "LIGGGHTS printed no ERROR line"
                + (" (MPI_ABORT)" if "MPI_ABORT" in screen_text else "")
            ]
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
        first, last = rows[0], rows[-1]
        fill = structure.fill_fraction(
            snap_io.read_dump(self.workdir / dump_part), plan["fill_region"], plan["free_volume"]
        )

        def delta(key):
            return last[key] - first[key]

        steps = int(last["step"] - first["step"])
        result = SegmentResult(
            index=index,
            step_start=int(first["step"]),
            step_end=int(last["step"]),
            atoms=int(last["atoms"]),
            n_am=int(last["v_n_am"]),
            n_bc=int(last["v_n_bc"]),
            mass_in={"AM": delta("v_in_am"), "BC": delta("v_in_bc")},
            count_in={"AM": int(delta("v_n_in_am")), "BC": int(delta("v_n_in_bc"))},
            count_prefill={"AM": int(delta("v_n_pre_am")), "BC": int(delta("v_n_pre_bc"))},
            mass_out={"AM": delta("v_out_am"), "BC": delta("v_out_bc")},
            count_out={"AM": int(delta("v_n_out_am")), "BC": int(delta("v_n_out_bc"))},
            wall_time=wall,
            particle_steps=steps * 0.5 * (first["atoms"] + last["atoms"]),
            feed={"AM": feed_am, "BC": feed_bc},
            timestep_check=_timestep_check(rows[1:]),
            fill_fraction=fill,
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
        # keep the two newest restart files: the one to resume from and its predecessor
        for old in progress["segments"][:-2]:
            (self.workdir / old["restart"]).unlink(missing_ok=True)
        return result

    # -- the whole case ----------------------------------------------------
    def _on_signal(self, signum, frame):  # noqa: ARG002
        # raised wherever the driver is; run_segment's clean-up ends LIGGGHTS on the way out
        raise RunStopped(f"received {signal.Signals(signum).name}")

    def _lock(self):
        """Hold an exclusive lock on the work folder: one driver per case at a time.

        The lock file names the holder's LIGGGHTS session; a holder that died
        without ending it (SIGKILL to the driver itself) left processes that
        may still write here, so the next holder ends them first.
        """
        self.workdir.mkdir(parents=True, exist_ok=True)
        handle = open(self.workdir / ".lock", "a+")  # noqa: SIM115 (held for the run)
        deadline = time.monotonic() + 30.0
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    handle.close()
                    raise SimulationError(
                        f"{self.workdir} is in use by another run of case {self.plan['case']}"
                    ) from None
                time.sleep(0.5)
        handle.seek(0)
        self._end_leftovers(handle.read())
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"driver": os.getpid()}) + "\n")
        handle.flush()
        return handle

    def _end_leftovers(self, holder: str) -> None:
        """End processes still running in this work folder from a driver that died."""
        try:
            sessions = json.loads(holder).get("sessions", []) if holder.strip() else []
        except json.JSONDecodeError:
            sessions = []
        here = self.workdir.resolve()
        for sid in sessions:
            ours = [p for p in supervise.session_members(sid) if supervise.cwd_of(p) == here]
            if ours:
                log.warning(
                    "processes %s of an earlier run still work in %s: ending them", ours, here
                )
                supervise.end_session(sid, keep=lambda p: supervise.cwd_of(p) == here)

    def _note_session(self, sid: int) -> None:
        """Record the running LIGGGHTS session in the lock file (see ``_lock``)."""
        handle = self._lock_handle
        if handle is None:  # a segment run on its own, outside ``run``
            return
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"driver": os.getpid(), "sessions": [sid]}) + "\n")
        handle.flush()

    def run(self) -> dict:
        """Run segments until filled and steady, or the revolution limit; return the progress.

        SIGTERM, SIGINT (Ctrl-C) and SIGHUP, or the loss of the snakemake job that
        started it, end the running LIGGGHTS (every process of it) and then this
        run, with exit code 1; the lock is released only after that.
        """
        previous = {s: signal.signal(s, self._on_signal) for s in supervise.STOP_SIGNALS}
        plan = self.plan
        try:
            self._lock_handle = self._lock()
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

    def release(self) -> None:
        """Unlock the work folder (``run`` keeps it locked for ``finalize``, which calls this)."""
        if self._lock_handle is not None:
            self._lock_handle.close()
            self._lock_handle = None

    def _steady(self, progress: dict) -> tuple[bool, dict]:
        return steady_state(
            progress["segments"],
            self.plan["materials"]["density"],
            self.plan["steady_state"],
            self.plan["segment_time"],
        )

    def _check_losses(self, progress: dict) -> None:
        counts = totals(progress["segments"])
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
        wall = sum(s["wall_time"] for s in segs)
        rate = sum(s["particle_steps"] for s in segs) / wall if wall > 0 else 0.0
        left = (self.plan["max_segments"] - len(segs)) * wall / len(segs)
        flow = metrics.get("outlet_mass_flow")
        flow_text = f"{flow:.3e} kg/s" if flow is not None else "n/a (window not full)"
        seg_time = self.plan["segment_time"]
        log.info(
            "segment %d/%d  t=%.4g s  %.2f rev  step %d  particles inside %d  fill %.3f  "
            "outlet flow %s  %.3g particle-steps/s  at most %.0f s left",
            last["index"] + 1,
            self.plan["max_segments"],
            (last["index"] + 1) * seg_time,
            revolutions(self.plan, last["step_end"]),
            last["step_end"],
            last["atoms"],
            last["fill_fraction"],
            flow_text,
            rate,
            left,
        )


def _timestep_check(rows: list[dict]) -> dict:
    """LIGGGHTS's own check/timestep/gran over a segment (worst row).

    Fractions of the Rayleigh and Hertz times, and the skin over the largest
    relative distance two particles travel per step (> 1 is safe).
    """
    return {
        "dt_over_rayleigh": max(r["f_timestep_check[1]"] for r in rows),
        "dt_over_hertz": max(r["f_timestep_check[2]"] for r in rows),
        "skin_over_travel_min": min(r["f_timestep_check[3]"] for r in rows),
    }


def totals(segments: list[dict]) -> dict:
    """Cumulative particle counts and masses over segments."""
    fed = {t: sum(s["count_in"][t] for s in segments) for t in ("AM", "BC")}
    prefilled = {t: sum(s["count_prefill"][t] for s in segments) for t in ("AM", "BC")}
    out = {t: sum(s["count_out"][t] for s in segments) for t in ("AM", "BC")}
    inside = segments[-1]["atoms"] if segments else 0
    total_in = sum(fed.values()) + sum(prefilled.values())
    return {
        "fed": fed,
        "prefilled": prefilled,
        "out": out,
        "inside": inside,
        "lost": total_in - out["AM"] - out["BC"] - inside,
        "mass_fed": {t: sum(s["mass_in"][t] for s in segments) for t in ("AM", "BC")},
        "mass_out": {t: sum(s["mass_out"][t] for s in segments) for t in ("AM", "BC")},
    }


def revolutions(plan: dict, steps: int) -> float:
    """Screw revolutions in ``steps`` time steps."""
    return float(steps * plan["dt"] * plan["rpm"] / 60.0)


def revolutions_after_filled(segments: list[dict], plan: dict) -> float | None:
    """Screw revolutions simulated since the first segment that ended filled (None: never)."""
    threshold = plan["steady_state"]["min_fill_fraction"]
    first = next((s for s in segments if s["fill_fraction"] >= threshold), None)
    if first is None:
        return None
    return revolutions(plan, segments[-1]["step_end"] - first["step_end"])


def volume_fraction_am(masses: dict, densities: dict) -> float | None:
    """AM volume fraction of a mass pair, None when empty."""
    v_am, v_bc = masses["AM"] / densities["AM"], masses["BC"] / densities["BC"]
    return v_am / (v_am + v_bc) if v_am + v_bc > 0 else None


def mean_overlap(snap: dict) -> dict:
    """Measured particle-particle overlaps over reduced radius in a snapshot."""
    x, r = snap["x"], snap["radius"]
    i, j = contact_pairs(x, r, 0.0)
    overlap = r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)
    touching = overlap > 0
    ratio = overlap[touching] / (r[i] * r[j] / (r[i] + r[j]))[touching]
    return {
        "contacts": int(touching.sum()),
        "mean_overlap_over_reduced_radius": float(ratio.mean()) if ratio.size else None,
        "max_overlap_over_reduced_radius": float(ratio.max()) if ratio.size else None,
    }


def collect_snapshots(workdir: Path, progress: dict, plan: dict) -> list[dict]:
    """The configured subset of segment dumps (always the last) as snapshot dicts."""
    segs = progress["segments"]
    every = plan["snapshot_every_segments"]
    chosen = [s for s in segs if (s["index"] + 1) % every == 0]
    if segs and (not chosen or chosen[-1] is not segs[-1]):
        chosen.append(segs[-1])
    out = []
    for s in chosen:
        snap = snap_io.read_dump(workdir / s["dump"])
        t = snap["step"] * plan["dt"]
        snap.update(
            time=t,
            segment=s["index"],
            screw_angles=json.dumps(snap_io.screw_angles(t, plan["screws"])),
        )
        out.append(snap)
    return out


def _read(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except FileNotFoundError:
        return ""


def software_versions(workdir: Path) -> dict:
    """LIGGGHTS (from a segment log), Open MPI and Python package versions."""
    logs = sorted((workdir / "logs").glob("*.log"))
    first = _read(logs[0]).splitlines()[0] if logs else ""
    try:
        mpi = subprocess.run(
            ["mpirun", "--version"], capture_output=True, text=True, check=False
        ).stdout.splitlines()[0]
    except (OSError, IndexError):
        mpi = "unknown"
    return {
        "liggghts": first.strip(),
        "mpi": mpi,
        **{pkg: version(pkg) for pkg in ("numpy", "scipy", "h5py", "snakemake")},
        "python": sys.version.split()[0],
    }


def finalize(
    run: CaseRun, progress: dict, run_json: Path, snapshots_h5: Path, vtk_dir: Path, preset: str
) -> dict:
    """Write snapshots.h5, the VTK series and run.json of a finished case (all atomic)."""
    plan = run.plan
    segs = progress["segments"]
    snaps = collect_snapshots(run.workdir, progress, plan)
    snap_io.write_snapshots(
        snapshots_h5, snaps, {"case": plan["case"], "units": "SI", "dt": plan["dt"]}
    )
    vtk_dir.mkdir(parents=True, exist_ok=True)
    entries = []
    for k, snap in enumerate(snaps):
        name = f"particles_{k:04d}.vtp"
        snap_io.write_particles_vtk(vtk_dir / name, snap)
        entries.append((snap["time"], name))
    snap_io.write_pvd(vtk_dir / "particles.pvd", entries)
    screw_entries = snap_io.write_walls_vtk(run.geometry_dir, vtk_dir, plan["screws"], snaps)
    snap_io.write_pvd(vtk_dir / "screws.pvd", screw_entries)
    counts = totals(segs)
    dens = plan["materials"]["density"]
    seg_time = plan["segment_time"]
    requested = {
        t: sum(s["feed"][t] for s in segs) * seg_time * plan["feed"][t]["mass_rate"]
        for t in ("AM", "BC")
    }
    wall = sum(s["wall_time"] for s in segs)
    particle_steps = sum(s["particle_steps"] for s in segs)
    final = snaps[-1]
    reductions = dict(plan["reductions"])
    reductions["measured_in_final_state"] = mean_overlap(final)
    record = {
        "case": plan["case"],
        "study": plan["study"],
        "preset": preset,
        "feeding": plan["feeding"],
        "cohesion": plan["cohesion"],
        "rpm": plan["rpm"],
        "stop_reason": progress["stop_reason"],
        "filled_and_stationary": progress["stop_reason"] == "steady_state",
        "steady_state": progress["steady_state_metrics"],
        "fill_fraction_final": segs[-1]["fill_fraction"],
        "screw_revolutions": revolutions(plan, segs[-1]["step_end"]),
        "screw_revolutions_after_filled": revolutions_after_filled(segs, plan),
        "particles": counts,
        "feed_delivered_fraction": {
            t: counts["mass_fed"][t] / requested[t] if requested[t] > 0 else None
            for t in ("AM", "BC")
        },
        "fed_am_volume_fraction": volume_fraction_am(counts["mass_fed"], dens),
        "outlet_am_volume_fraction": volume_fraction_am(counts["mass_out"], dens),
        "target_am_volume_fraction": plan["formulation"]["am_volume_fraction"],
        "segments": len(segs),
        "steps": segs[-1]["step_end"],
        "simulated_time": segs[-1]["step_end"] * plan["dt"],
        "wall_time": wall,
        "particle_steps_per_second": particle_steps / wall if wall > 0 else None,
        "time_step": plan["dt"],
        "rayleigh_time": plan["rayleigh_time"],
        "time_step_over_rayleigh_time": plan["dt"] / plan["rayleigh_time"],
        "rayleigh_limiting_type": plan["rayleigh_limiting_type"],
        "liggghts_timestep_check": {
            "dt_over_rayleigh_max": max(s["timestep_check"]["dt_over_rayleigh"] for s in segs),
            "dt_over_hertz_max": max(s["timestep_check"]["dt_over_hertz"] for s in segs),
            "skin_over_travel_min": min(s["timestep_check"]["skin_over_travel_min"] for s in segs),
        },
        "mpi_ranks": plan["mpi_ranks"],
        "reductions": reductions,
        "software": software_versions(run.workdir),
        "series": [
            {
                k: s[k]
                for k in (
                    "index",
                    "step_end",
                    "atoms",
                    "n_am",
                    "n_bc",
                    "mass_in",
                    "mass_out",
                    "count_out",
                    "wall_time",
                    "feed",
                    "fill_fraction",
                )
            }
            for s in segs
        ],
        "units": {"time": "s", "mass": "kg", "flow": "kg/s", "length": "m"},
    }
    write_json(run_json, record)
    run.release()
    return record
