"""What a LIGGGHTS log and screen output say: thermo rows, counters, errors, warnings.

A case's deck prints its thermo columns (``deck.THERMO_COLUMNS``) every
``thermo_every`` steps; the first and last row of a segment's run give its
counters. The invariance check's decks print their own columns (``thermo_by_header``).
"""

from __future__ import annotations

from pathlib import Path

from cathode_dem.simulate.deck import THERMO_COLUMNS


def read_log(path: Path) -> str:
    """Text of a log or screen file; empty if LIGGGHTS never wrote it."""
    try:
        return path.read_text(errors="replace")
    except FileNotFoundError:
        return ""


def segment_thermo(text: str) -> list[dict[str, float]]:
    """Thermo rows of a segment (the last run in its log), keyed by THERMO_COLUMNS."""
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


def thermo_by_header(text: str) -> list[dict[str, float]]:
    """Thermo rows of every run in a LIGGGHTS log, keyed by the header's column names."""
    rows, header = [], None
    for line in text.splitlines():
        parts = line.split()
        if parts[:1] == ["Step"]:
            header = parts
            continue
        if header and len(parts) == len(header):
            try:
                rows.append(dict(zip(header, map(float, parts), strict=True)))
            except ValueError:
                header = None
        elif header and line.startswith("Loop time"):
            header = None
    return rows


def liggghts_warnings(text: str) -> list[str]:
    """WARNING messages of a log (LIGGGHTS prints some on the next line)."""
    lines = text.splitlines()
    out = []
    for k, line in enumerate(lines):
        if "WARNING" in line:
            msg = line.strip()
            if msg.rstrip(":") == "WARNING" and k + 1 < len(lines):
                msg += " " + lines[k + 1].strip()
            out.append(msg)
    return list(dict.fromkeys(out))


def liggghts_errors(*texts: str) -> list[str]:
    """The ERROR lines LIGGGHTS printed (it sometimes prints none, only MPI_ABORT)."""
    found = []
    for text in texts:
        for line in text.splitlines():
            if "ERROR" in line and line.strip() not in found:
                found.append(line.strip())
    return found


def failure_reasons(log_text: str, screen_text: str) -> list[str]:
    """Why a run failed: its ERROR lines, or a line saying it printed none."""
    return liggghts_errors(log_text, screen_text) or [
        "LIGGGHTS printed no ERROR line" + (" (MPI_ABORT)" if "MPI_ABORT" in screen_text else "")
    ]


def segment_counters(rows: list[dict[str, float]]) -> dict:
    """A segment's counters from its thermo rows (at least two).

    Steps, particles inside at the end, and what was fed, prefilled and left
    through the outlet during the segment (the differences of the cumulative
    columns between the first and last row), particle-steps (trapezoid over the
    two rows), the mean axial force the particles push the die down with (N) and
    LIGGGHTS's time-step check, both over the rows after the first.
    """
    first, last = rows[0], rows[-1]

    def delta(key):
        return last[key] - first[key]

    steps = int(last["step"] - first["step"])
    return {
        "step_start": int(first["step"]),
        "step_end": int(last["step"]),
        "atoms": int(last["atoms"]),
        "n_am": int(last["v_n_am"]),
        "n_bc": int(last["v_n_bc"]),
        "mass_in": {"AM": delta("v_in_am"), "BC": delta("v_in_bc")},
        "count_in": {"AM": int(delta("v_n_in_am")), "BC": int(delta("v_n_in_bc"))},
        "count_prefill": {"AM": int(delta("v_n_pre_am")), "BC": int(delta("v_n_pre_bc"))},
        "mass_out": {"AM": delta("v_out_am"), "BC": delta("v_out_bc")},
        "count_out": {"AM": int(delta("v_n_out_am")), "BC": int(delta("v_n_out_bc"))},
        "particle_steps": steps * 0.5 * (first["atoms"] + last["atoms"]),
        "die_axial_force": -sum(r["v_die_fz"] for r in rows[1:]) / (len(rows) - 1),
        "timestep_check": _timestep_check(rows[1:]),
    }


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
