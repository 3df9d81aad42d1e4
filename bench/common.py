"""Shared helpers of the benchmarks: machine facts, timing, result rows.

Every benchmark writes a JSON file ``{"name", "title", "setup", "rows"}``; a row is
one measured figure with the baseline it is compared against, measured in the
same run: ``{"case", "figure", "value", "unit", "baseline", "baseline_value",
"ratio", "target", "met", "note"}``. ``run_all.py`` turns them into BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))


def machine() -> dict:
    """The machine and its load at the time of the run (``cathode_dem.machine``)."""
    from cathode_dem.machine import describe

    return describe()


def versions(packages: list[str]) -> dict:
    """Installed versions of ``packages`` (``None`` when missing)."""
    out: dict[str, str | None] = {}
    for pkg in packages:
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def liggghts_version() -> str:
    """The LIGGGHTS version line, from the Debian package."""
    try:
        res = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True
        )
        return f"LIGGGHTS (Debian liggghts {res.stdout.strip()})" if res.returncode == 0 else "?"
    except OSError:
        return "not installed"


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    """Wall time of one call and its result."""
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def median(values: list[float]) -> float:
    return float(statistics.median(values))


def row(
    case: str,
    figure: str,
    value: float | None,
    unit: str,
    baseline: str = "",
    baseline_value: float | None = None,
    target: str = "",
    met: bool | None = None,
    note: str = "",
    ratio: float | None = None,
) -> dict:
    """One line of a benchmark table; ``ratio`` defaults to value / baseline_value."""
    if ratio is None and value is not None and baseline_value:
        ratio = value / baseline_value
    return {
        "case": case,
        "figure": figure,
        "value": value,
        "unit": unit,
        "baseline": baseline,
        "baseline_value": baseline_value,
        "ratio": ratio,
        "target": target,
        "met": met,
        "note": note,
    }


def write_result(path: Path, name: str, title: str, setup: dict, rows: list[dict]) -> None:
    """Write one benchmark's result file (atomically), stamped with the time it ends."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    measured = f"{dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC, load average " + ", ".join(
        f"{x:.1f}" for x in os.getloadavg()
    )
    result = {"name": name, "title": title, "measured": measured, "setup": setup, "rows": rows}
    tmp.write_text(json.dumps(result, indent=1))
    tmp.replace(path)


def add_preset_options(parser: argparse.ArgumentParser, overlay_help: str) -> None:
    """The options that choose the presets' config: ``--root`` (the repository with
    ``config/``), ``--cohesion`` (its set) and ``--overlay FILE`` (repeatable: YAML
    deep-merged into the presets' configs)."""
    parser.add_argument(
        "--root", type=Path, default=ROOT, help="repository with config/ (default: this one)"
    )
    parser.add_argument("--cohesion", default="low", help="cohesion set of config (low, high)")
    parser.add_argument(
        "--overlay", type=Path, action="append", default=[], metavar="FILE", help=overlay_help
    )


def read_overlays(paths: list[Path]) -> tuple[dict, str]:
    """The ``--overlay`` files merged in order (``cathode_dem.config.load_overlays``) and
    the tag their stems give result names (``_overlay-<stem>`` each); a file that is not
    a YAML mapping ends the run with that one line."""
    from cathode_dem.config import load_overlays

    try:
        overlay = load_overlays(paths)
    except ValueError as err:
        raise SystemExit(str(err)) from None
    return overlay, "".join(f"_overlay-{p.stem}" for p in paths)


def case_records(case_dir: Path) -> tuple[dict, Path, list[dict], dict]:
    """A case's plan, work folder, segment records (``progress.json``) and its study's
    geometry, for the scripts that read a finished or running case."""
    plan = json.loads((case_dir / "plan.json").read_text())
    work = case_dir / "work"
    segments = json.loads((work / "progress.json").read_text())["segments"]
    geometry = json.loads((case_dir.parents[1] / "geometry" / "geometry.json").read_text())
    return plan, work, segments, geometry
