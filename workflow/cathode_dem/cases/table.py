"""The case table: read exactly, validated, expanded by the sweeps, written back.

``read_cases`` reads ``config/cases.tsv`` so that what rule case_matrix writes
(``cases_tsv``) reads back as the same cases; every mistake is one
``ConfigError`` line naming the file, the line, the column and what is allowed.
"""

from __future__ import annotations

import csv
import io
import math
import re
import unicodedata
from pathlib import Path

from cathode_dem.config import ConfigError
from cathode_dem.vocabulary import CASE_COLUMNS, FEEDING_STRATEGIES

CASE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
MAX_RPM = 2000.0


def _read_table(path: Path) -> list[tuple[int, list[str]]]:
    """The rows of a TSV file with their line numbers: UTF-8 (a byte-order mark is
    dropped), fields split at every tab, quotes and backslashes kept as written;
    blank lines are skipped."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as err:
        raise ConfigError(
            f"cases = {str(path)!r}: not UTF-8 text ({err.reason} at byte {err.start}); "
            "save the table as UTF-8"
        ) from None
    reader = csv.reader(io.StringIO(text, newline=""), delimiter="\t", quoting=csv.QUOTE_NONE)
    return [(reader.line_num, row) for row in reader if any(f.strip() for f in row)]


def _control_character(text: str) -> str | None:
    """The first character of ``text`` that is a control or line/paragraph separator."""
    for ch in text:
        if unicodedata.category(ch) in ("Cc", "Zl", "Zp"):
            return ch
    return None


def read_cases(path: Path, config: dict) -> list[dict]:
    """The case matrix (config/cases.tsv) plus sweeps, validated.

    The table is read exactly (nothing cut, nothing unquoted) so that what rule
    case_matrix writes back (``cases_tsv``) reads as the same cases; what a TSV
    cannot hold (a tab or control character in a field) is refused.
    """
    if not Path(path).is_file():
        raise ConfigError(f"cases = {str(path)!r}: file not found")
    table = _read_table(path)
    if len(table) < 2:
        raise ConfigError(f"cases = {str(path)!r}: no cases")
    header = tuple(table[0][1])
    if header != CASE_COLUMNS:
        raise ConfigError(
            f"{path}: columns are {', '.join(map(repr, header))}; "
            f"expected {', '.join(map(repr, CASE_COLUMNS))} (tab-separated)"
        )
    rows = []
    for line, fields in table[1:]:
        if len(fields) > len(CASE_COLUMNS):
            raise ConfigError(
                f"{path} line {line}: {len(fields)} tab-separated fields, expected "
                f"{len(CASE_COLUMNS)} ({', '.join(CASE_COLUMNS)}): a tab inside the "
                "description? A TSV field cannot hold a tab; write spaces"
            )
        if len(fields) < len(CASE_COLUMNS) - 1:
            raise ConfigError(
                f"{path} line {line}: {len(fields)} fields, expected {len(CASE_COLUMNS)} "
                f"({', '.join(CASE_COLUMNS)}) separated by tabs"
            )
        row = dict(zip(CASE_COLUMNS, fields, strict=False))
        for column, value in row.items():
            bad = _control_character(value)
            if bad is not None:
                raise ConfigError(
                    f"{path} line {line}: {column} = {value!r} holds the control character "
                    f"U+{ord(bad):04X}; a case table holds printable text only"
                )
        rows.append((line, row))
    cases = [_case(row, path, line, config) for line, row in rows]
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
    _check_letter_case([c["case"] for c in cases], path)
    return cases


def _check_letter_case(names: list[str], path) -> None:
    """Refuse names that differ only in letter case: their result folders would collide
    on case-insensitive file systems (macOS, Windows)."""
    seen: dict[str, str] = {}
    for name in names:
        other = seen.setdefault(name.casefold(), name)
        if other != name:
            raise ConfigError(
                f"{path}: case names {other!r} and {name!r} differ only in letter case; "
                "they collide on case-insensitive file systems (macOS, Windows): rename one"
            )


def cases_tsv(cases: list[dict]) -> str:
    """The case matrix as TSV text, as rule case_matrix writes it: ``read_cases`` of it
    gives the same cases (rpm as its exact float repr, descriptions as read)."""

    def field(case: dict, column: str) -> str:
        text = repr(float(case[column])) if column == "rpm" else str(case[column])
        if _control_character(text) is not None:  # a tab or newline would cut the row
            raise ValueError(f"case {case['case']!r}: {column} = {text!r} cannot be written to TSV")
        return text

    lines = ["\t".join(CASE_COLUMNS)]
    lines += ["\t".join(field(case, c) for c in CASE_COLUMNS) for case in cases]
    return "\n".join(lines) + "\n"


def _case(row: dict, source, line: int | None, config: dict) -> dict:
    where = f"{source}" + (f" line {line}" if line else "")
    name = str(row.get("case", "")).strip()
    if not CASE_NAME.match(name):
        raise ConfigError(
            f"{where}: case = {name!r}: case names are a letter then letters, digits or _ "
            "(at most 32; no spaces, path separators or shell characters)"
        )
    feeding = str(row["feeding"]).strip()
    if feeding not in FEEDING_STRATEGIES:
        raise ConfigError(
            f"{where}: feeding = {feeding!r}: must be one of {', '.join(FEEDING_STRATEGIES)}"
        )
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
        # as written: stripping or unquoting would change the text that round-trips
        "description": str(row.get("description") or ""),
    }
