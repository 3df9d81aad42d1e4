"""The lab-scale extruder parameters (YAML, SI units): read them and check every value.

One GeometryError line names the first mistake, so a bad lab file stops the workflow
at start-up (:func:`check_lab_parameters`, a ConfigError naming the config key) as
rule geometry would stop on it.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

from cathode_dem.config import ROOT, ConfigError, yaml_text_hint
from cathode_dem.geometry import GeometryError

#: Lab parameters that are lengths (m); all are multiplied by the scale factor.
LENGTH_KEYS = (
    "screw_length",
    "screw_tip_diameter_feed",
    "screw_tip_diameter_tip",
    "screw_root_diameter_feed",
    "screw_root_diameter_tip",
    "pitch_feed",
    "pitch_tip",
    "flight_width_feed",
    "flight_width_tip",
    "intermesh_clearance",
    "barrel_clearance",
    "tip_gap",
    "die_length",
    "outlet_diameter",
    "throat_height",
)
OTHER_KEYS = ("flight_starts", "flank_angle_deg", "rotation", "left_sense")


def validate_lab_parameters(lab: dict) -> dict:
    """The lab parameters, lengths as floats; GeometryError on an unknown, missing or bad one."""
    allowed = (*LENGTH_KEYS, *OTHER_KEYS)
    unknown = [k for k in lab if k not in allowed]
    if unknown:
        raise GeometryError(
            f"unknown lab parameter {', '.join(map(repr, unknown))}; allowed: {', '.join(allowed)}"
        )
    missing = [k for k in allowed if k not in lab]
    if missing:
        raise GeometryError(f"missing lab parameter {', '.join(map(repr, missing))}")
    out = {}
    for k in LENGTH_KEYS:
        v = lab[k]
        if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
            raise GeometryError(
                f"lab parameter {k} = {v!r}: must be a positive length in m{yaml_text_hint(v)}"
            )
        out[k] = float(v)
    starts = lab["flight_starts"]
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise GeometryError(f"lab parameter flight_starts = {starts!r}: must be an integer >= 1")
    angle = lab["flank_angle_deg"]
    if isinstance(angle, bool) or not isinstance(angle, int | float) or not 0 <= angle < 45:
        raise GeometryError(f"lab parameter flank_angle_deg = {angle!r}: must be in [0, 45)")
    if lab["rotation"] not in ("co", "counter"):
        raise GeometryError(f"lab parameter rotation = {lab['rotation']!r}: 'co' or 'counter'")
    if lab["left_sense"] not in (1, -1):
        raise GeometryError(f"lab parameter left_sense = {lab['left_sense']!r}: +1 or -1")
    out.update(
        flight_starts=starts,
        flank_angle_deg=float(angle),
        rotation=lab["rotation"],
        left_sense=int(lab["left_sense"]),
    )
    for end in ("feed", "tip"):
        tip, root = out[f"screw_tip_diameter_{end}"], out[f"screw_root_diameter_{end}"]
        if root + out["intermesh_clearance"] * 2 >= tip:
            raise GeometryError(
                f"lab parameters: screw_root_diameter_{end} = {root!r} plus twice "
                f"intermesh_clearance must stay below screw_tip_diameter_{end} = {tip!r} "
                "(the screws would not intermesh)"
            )
        depth = 0.5 * (tip - root)
        land = out[f"flight_width_{end}"] + 2 * depth * math.tan(math.radians(angle))
        if land >= 0.8 * out[f"pitch_{end}"]:
            raise GeometryError(
                f"lab parameters: flight_width_{end} plus both flanks ({land!r} m) leaves no "
                f"channel in pitch_{end} = {out[f'pitch_{end}']!r}"
            )
    return out


def load_lab_parameters(path: Path) -> dict:
    """Read and validate the lab-scale extruder parameters (YAML, SI units).

    Every mistake, the file's syntax included, is one GeometryError line.
    """
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or type(err).__name__
        raise GeometryError(f"not valid YAML{where}: {problem}") from None
    if not isinstance(data, dict):
        raise GeometryError(
            f"expected a mapping of lab parameters (name: value), found {type(data).__name__}"
        )
    return validate_lab_parameters(data)


def check_lab_parameters(config: dict, root: Path = ROOT) -> dict:
    """The lab-scale extruder file (``geometry.lab_parameters``), checked as rule geometry
    will check it, so a mistake in it stops the workflow at start-up; returns its values.

    Raises ConfigError (one line, naming the config key and the file's mistake).
    """
    name = config["geometry"]["lab_parameters"]
    where = f"geometry.lab_parameters = {name!r}"
    path = Path(root) / name
    if not path.is_file():
        raise ConfigError(f"{where}: file not found")
    try:
        return load_lab_parameters(path)
    except GeometryError as err:
        raise ConfigError(f"{where}: {err}") from None
