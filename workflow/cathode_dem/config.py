"""Validation of the study configuration and the case matrix, before any job runs.

Every mistake is reported as one line naming the key, the bad value and what
is allowed (``ConfigError``); the Snakefile turns it into a clean exit with no
traceback. The JSON Schema (``config/schema/config.schema.yaml``) checks types,
ranges and unknown keys; ``check_semantics`` checks what a schema cannot
(fractions summing to 1, cross-references between sections).
"""

from __future__ import annotations

import copy
import csv
import math
import re
from pathlib import Path

import jsonschema
import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_PATH = ROOT / "config" / "schema" / "config.schema.yaml"
CASE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
CASE_COLUMNS = ("case", "feeding", "cohesion", "rpm", "description")
FEEDING = ("premix", "sequential", "side_by_side")
MAX_RPM = 2000.0


class ConfigError(ValueError):
    """A configuration mistake, with a message fit to show a user as it is."""


def _key_path(path) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(error: jsonschema.ValidationError) -> str:
    """One line: key, value, what is allowed."""
    key = _key_path(error.absolute_path)
    v = error.validator
    s = error.validator_value
    if v == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        where = key if error.absolute_path else "the top level"
        return f"unknown key {', '.join(map(repr, extra))} in {where}" + (
            f"; allowed: {', '.join(allowed)}" if allowed else ""
        )
    if v == "required":
        missing = [k for k in s if k not in error.instance]
        return f"{key}: missing key {', '.join(map(repr, missing))}"
    if v == "type":
        hint = ""
        if isinstance(error.instance, str) and re.fullmatch(r"[-+]?[\d.]+[eE]\d+", error.instance):
            hint = " (YAML reads 1.0e5 as text: write 1.0e+5)"
        return f"{key} = {_short(error.instance)}: must be of type {s}{hint}"
    if v == "enum":
        return f"{key} = {_short(error.instance)}: must be one of {', '.join(map(str, s))}"
    if v == "minimum":
        return f"{key} = {_short(error.instance)}: must be >= {s}"
    if v == "exclusiveMinimum":
        return f"{key} = {_short(error.instance)}: must be > {s}"
    if v == "maximum":
        return f"{key} = {_short(error.instance)}: must be <= {s}"
    if v == "exclusiveMaximum":
        return f"{key} = {_short(error.instance)}: must be < {s}"
    if v == "pattern":
        return f"{key} = {_short(error.instance)}: must match {s}"
    if v in ("minItems", "maxItems", "minProperties"):
        return f"{key} = {_short(error.instance)}: violates {v} {s}"
    return f"{key} = {_short(error.instance)}: {error.message}"


def _best_error(errors: list[jsonschema.ValidationError]) -> jsonschema.ValidationError:
    """The deepest, most specific error (oneOf/allOf wrappers hide the real one)."""
    return jsonschema.exceptions.best_match(errors)


def validate_schema(config: dict) -> None:
    """Raise ConfigError for the first schema violation."""
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    errors = list(validator.iter_errors(config))
    if errors:
        raise ConfigError(_describe(_best_error(errors)))


def check_semantics(config: dict) -> None:
    """Cross-field rules a schema cannot express."""
    comps = config["formulation"]["components"]
    total = sum(c["mass_fraction"] for c in comps.values())
    if not math.isclose(total, 1.0, abs_tol=1e-6):
        raise ConfigError(
            f"formulation.components: mass fractions sum to {total:.6g}; they must sum to 1"
        )
    for name in config["formulation"]["am_components"]:
        if name not in comps:
            raise ConfigError(
                f"formulation.am_components = {name!r}: not a component; "
                f"components are {', '.join(comps)}"
            )
    if len(config["formulation"]["am_components"]) >= len(comps):
        raise ConfigError("formulation.am_components: at least one component must form BC")
    feed = config["feed"]
    needed = {"flood": "flood_factor", "metered": "fill_time"}[feed["mode"]]
    if needed not in feed:
        raise ConfigError(f"feed.mode = {feed['mode']!r}: needs feed.{needed}")
    if config["materials"]["BC"]["diameter"] > config["materials"]["AM"]["diameter"]:
        raise ConfigError(
            f"materials.BC.diameter = {config['materials']['BC']['diameter']!r}: "
            "must not exceed materials.AM.diameter"
        )
    margin = config["section"]["end_margin_diameters"] * config["materials"]["AM"]["diameter"]
    length = config["geometry"]["filament_length_diameters"] * config["geometry"]["outlet_diameter"]
    if 2.0 * margin >= length:
        raise ConfigError(
            f"section.end_margin_diameters = {config['section']['end_margin_diameters']!r}: "
            f"the two end margins ({2 * margin:.3g} m) leave nothing of the "
            f"{length:.3g} m filament (geometry.filament_length_diameters)"
        )
    if config["geometry"]["outlet_diameter"] < 2.0 * config["materials"]["AM"]["diameter"]:
        raise ConfigError(
            f"geometry.outlet_diameter = {config['geometry']['outlet_diameter']!r}: "
            "must be at least two AM diameters for particles to leave"
        )


def read_cases(path: Path, config: dict) -> list[dict]:
    """The case matrix (config/cases.tsv) plus sweeps, validated."""
    if not Path(path).is_file():
        raise ConfigError(f"cases = {str(path)!r}: file not found")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    if not rows:
        raise ConfigError(f"cases = {str(path)!r}: no cases")
    header = tuple(rows[0].keys())
    if header != CASE_COLUMNS:
        raise ConfigError(
            f"{path}: columns are {', '.join(header)}; expected {', '.join(CASE_COLUMNS)}"
        )
    cases = [_case(row, path, i + 2, config) for i, row in enumerate(rows)]
    by_name = {c["case"]: c for c in cases}
    if len(by_name) != len(cases):
        names = [c["case"] for c in cases]
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(f"{path}: duplicate case name {', '.join(map(repr, dup))}")
    for k, sweep in enumerate(config.get("sweeps", [])):
        key = f"sweeps.{k}"
        if sweep["base"] not in by_name:
            raise ConfigError(
                f"{key}.base = {sweep['base']!r}: not a case; cases are {', '.join(by_name)}"
            )
        for value in sweep["values"]:
            row = dict(by_name[sweep["base"]])
            row[sweep["parameter"]] = value
            row["case"] = f"{sweep['base']}_{sweep['parameter']}{value}".replace(".", "p")
            row["description"] = f"{sweep['base']} with {sweep['parameter']} = {value}"
            row["sweep"] = {"base": sweep["base"], "parameter": sweep["parameter"]}
            case = _case(row, key, None, config)
            case["sweep"] = row["sweep"]
            if case["case"] in by_name:
                raise ConfigError(f"{key}: case {case['case']!r} exists already")
            by_name[case["case"]] = case
            cases.append(case)
    return cases


def _case(row: dict, source, line: int | None, config: dict) -> dict:
    where = f"{source}" + (f" line {line}" if line else "")
    name = str(row.get("case", "")).strip()
    if not CASE_NAME.match(name):
        raise ConfigError(
            f"{where}: case = {name!r}: case names are a letter then letters, digits or _ "
            "(at most 32; no spaces, path separators or shell characters)"
        )
    feeding = str(row["feeding"]).strip()
    if feeding not in FEEDING:
        raise ConfigError(f"{where}: feeding = {feeding!r}: must be one of {', '.join(FEEDING)}")
    cohesion = str(row["cohesion"]).strip()
    if cohesion not in config["cohesion"]:
        raise ConfigError(
            f"{where}: cohesion = {cohesion!r}: must be one of {', '.join(config['cohesion'])}"
            " (the sets under cohesion: in the config)"
        )
    try:
        rpm = float(row["rpm"])
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: rpm = {row['rpm']!r}: must be a number") from None
    if not (0 < rpm <= MAX_RPM) or math.isnan(rpm):
        raise ConfigError(f"{where}: rpm = {row['rpm']!r}: must be > 0 and <= {MAX_RPM:g}")
    return {
        "case": name,
        "feeding": feeding,
        "cohesion": cohesion,
        "rpm": rpm,
        "description": str(row.get("description") or "").strip(),
    }


def check_figures(config: dict, case_names: list[str]) -> None:
    """Every case a figure names must exist in the case matrix."""
    for fig, names in config["figures"].items():
        if not isinstance(names, list):
            continue
        for name in names:
            if name not in case_names:
                raise ConfigError(
                    f"figures.{fig} = {names!r}: case {name!r} is not in the case matrix "
                    f"({', '.join(case_names)})"
                )


def validate(config: dict, root: Path = ROOT) -> list[dict]:
    """Validate everything; return the case list. Raises ConfigError."""
    validate_schema(config)
    check_semantics(config)
    cases = read_cases(root / config["cases"], config)
    check_figures(config, [c["case"] for c in cases])
    return cases


def deep_merge(base: dict, overlay: dict) -> dict:
    """Recursive dict update, as Snakemake applies --configfile overlays (returns a copy)."""
    out = copy.deepcopy(base)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def preset_configs(root: Path, overlay: dict | None = None) -> dict[str, dict]:
    """The presets as Snakemake sees them: config.yaml, and it with each overlay preset.

    ``overlay`` (optional) is deep-merged into every preset, last, so a proposed value
    can be tried at every preset's reductions without editing config files.
    """
    root = Path(root)
    default = yaml.safe_load((root / "config" / "config.yaml").read_text())
    presets = {"default": default}
    for name in ("paper", "smoke"):
        presets[name] = deep_merge(
            default, yaml.safe_load((root / "config" / f"{name}.yaml").read_text())
        )
    if overlay:
        presets = {name: deep_merge(cfg, overlay) for name, cfg in presets.items()}
    return presets
