"""A motion run (the piston's phases on a plug) in segments, so that a killed check run
resumes where it stopped.

Every segment is one LIGGGHTS launch: the first reads ``plug.data``, each later one the
restart file of the one before, and runs ``run N upto`` to its last step. A segment
never spans two phases, and its boundaries fall on the same steps whether or not the
run was interrupted, so a resumed run computes what an unbroken one does. LIGGGHTS
writes every restart and dump under a temporary name; after it exits, the restart is
checked complete (``restarts.restart_defect``), both are renamed onto their final names
and the segment's record (its thermo rows, times, the restart's size and SHA-256) goes
into ``segments.json``, rewritten atomically. A new call with the same decks, meshes and
plug (``fingerprint``) continues after the newest segment whose restart is intact; with
others, it starts over.
"""

from __future__ import annotations

import hashlib
import math
import shutil
from dataclasses import dataclass
from pathlib import Path

from cathode_dem.io import DamagedFileError, read_json, write_json
from cathode_dem.simulate import restarts

#: The record of the finished segments, in the run folder.
PROGRESS_FILE = "segments.json"
#: What a new run (other decks, meshes or plug) clears in the run folder.
OUTPUT_DIRS = ("dumps", "restart", "logs")


@dataclass(frozen=True)
class Segment:
    """One launch: steps ``start`` to ``end`` (absolute) of ``phase``."""

    index: int
    count: int
    phase: str
    velocity: float
    start: int
    end: int
    #: The phase's last segment: it writes ``dumps/<phase>.dump``.
    ends_phase: bool

    @property
    def restart_in(self) -> str | None:
        """The restart this segment reads (None: the first reads ``plug.data``)."""
        return None if self.index == 0 else restart_name(self.index - 1)

    @property
    def restart_out(self) -> str:
        return restart_name(self.index)

    @property
    def dumps(self) -> list[str]:
        """The dumps written at its end: the phase's, and the final state's for the last."""
        names = [f"dumps/{self.phase}.dump"] if self.ends_phase else []
        return names + (["dumps/final.dump"] if self.index == self.count - 1 else [])


def restart_name(index: int) -> str:
    return f"restart/segment_{index:03d}.restart"


def plan_segments(phases: list[tuple[str, int, float]], segment_steps: int | None) -> list[Segment]:
    """The segments of ``phases`` (``(name, steps, piston velocity)`` in turn): each phase cut
    at the multiples of ``segment_steps`` counted from the run's start (None: one segment
    per phase)."""
    if segment_steps is not None and segment_steps < 1:
        raise ValueError(f"segment_steps {segment_steps}: must be >= 1")
    pieces: list[tuple[str, float, int, int, bool]] = []
    start = 0
    for name, steps, velocity in phases:
        end = start + steps
        cuts = (
            []
            if segment_steps is None
            else range(segment_steps * (start // segment_steps + 1), end, segment_steps)
        )
        bounds = [start, *cuts, end]
        for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=True)):
            pieces.append((name, velocity, a, b, k == len(bounds) - 2))
        start = end
    return [
        Segment(k, len(pieces), name, velocity, a, b, last)
        for k, (name, velocity, a, b, last) in enumerate(pieces)
    ]


def fingerprint(decks: list[str], workdir: Path) -> str:
    """Hash of every segment's deck, the meshes and the plug: restarts are only valid for
    the same three."""
    h = hashlib.sha256(restarts.fingerprint("\n".join(decks), Path(workdir) / "meshes").encode())
    h.update((Path(workdir) / "plug.data").read_bytes())
    return h.hexdigest()


def resume_point(workdir: Path, fp: str) -> list[dict]:
    """The records of the finished segments a run with fingerprint ``fp`` continues after.

    Records whose restart is missing or damaged are dropped (newest first); with another
    fingerprint, no record, or a damaged ``segments.json``, the run folder's outputs are
    cleared and the run starts over.
    """
    path = Path(workdir) / PROGRESS_FILE
    done: list[dict] = []
    try:
        progress = read_json(path) if path.exists() else None
    except DamagedFileError:
        progress = None
    if progress is not None and progress.get("fingerprint") == fp:
        done = progress["segments"]
        while done and restarts.recorded_restart_defect(workdir, done[-1]) is not None:
            done.pop()
    if not done:
        path.unlink(missing_ok=True)
        for sub in OUTPUT_DIRS:
            shutil.rmtree(Path(workdir) / sub, ignore_errors=True)
    restarts.clear_parts(workdir, OUTPUT_DIRS)
    return done


def record_segment(workdir: Path, fp: str, done: list[dict], segment: Segment, run: dict) -> None:
    """Check the segment's restart, publish its restart and dumps, append its record to
    ``segments.json`` and delete all but the newest restarts (``restarts.prune``)."""
    workdir = Path(workdir)
    part = restarts.part_name(segment.restart_out)
    defect = restarts.restart_defect(workdir / part)
    if defect is not None:
        raise RuntimeError(
            f"segment {segment.index + 1}/{segment.count}: the restart file LIGGGHTS wrote is "
            f"{defect} (is the disk full?); run folder: {workdir}"
        )
    size, digest = restarts.publish(workdir, part, segment.restart_out)
    for name in segment.dumps:
        restarts.publish(workdir, restarts.part_name(name), name)
    done.append(
        {
            "index": segment.index,
            "phase": segment.phase,
            "steps": [segment.start, segment.end],
            "restart": segment.restart_out,
            "restart_bytes": size,
            "restart_sha256": digest,
            **{k: run[k] for k in ("wall_time_s", "cpu_time_s", "thermo", "warnings")},
        }
    )
    write_json(workdir / PROGRESS_FILE, {"fingerprint": fp, "segments": done})
    restarts.prune(workdir, done)


def particle_steps(thermo: list[dict]) -> float:
    """Particles times steps between thermo rows (trapezoidal in the particle count)."""
    return float(
        sum(
            0.5 * (a["Atoms"] + b["Atoms"]) * (b["Step"] - a["Step"])
            for a, b in zip(thermo[:-1], thermo[1:], strict=True)
            if b["Step"] > a["Step"]
        )
    )


def combined(done: list[dict], launched: int) -> dict:
    """One run's record from its segments': summed times, the thermo rows in step order (a
    segment's first row repeats the step the one before ended on and is left out), the
    particle-steps between rows, the first 20 warnings."""
    thermo: list[dict] = []
    for record in done:
        rows = record["thermo"]
        if thermo and rows and rows[0]["Step"] <= thermo[-1]["Step"]:
            rows = rows[1:]
        thermo += rows
    return {
        "wall_time_s": math.fsum(r["wall_time_s"] for r in done),
        "cpu_time_s": math.fsum(r["cpu_time_s"] for r in done),
        "thermo": thermo,
        "particle_steps": particle_steps(thermo),
        "warnings": [w for r in done for w in r["warnings"]][:20],
        "segments": {"count": len(done), "launched_by_this_call": launched},
    }
