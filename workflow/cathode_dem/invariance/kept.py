"""Finished check runs kept in the repository, under ``resources/checks/``, each with the
hash of the inputs that made it: a check can then be completed over several machines,
and the recorded verdicts (config/comparison_verdicts.yaml) rest on files anyone can read.

    python -m cathode_dem.invariance.kept full      # keep every finished full-protocol run

A run's *input hash* (``input_hash``) covers its names (protocol, cohesion set, reduction,
drive, seed), its config key and its plug's (``job_key``: materials, numerics,
protocol, piston speed, stroke, property parameters) and the source of the code that makes
and measures a run (``CODE_MODULES``, ``CODE_DEFINITIONS``). The check takes a kept run
whose stored hash equals the hash this checkout computes instead of running it
(``jobs.check_runs``); ``record`` refuses a check with a run whose hash does not. The
hash leaves out the check's arithmetic, its report and the LIGGGHTS build (recorded
beside it, ``provenance.liggghts``): they do not change what a run computes.
"""

from __future__ import annotations

import argparse
import ast
import functools
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterable, Mapping
from dataclasses import asdict
from pathlib import Path

from cathode_dem.config import preset_configs
from cathode_dem.invariance.check import with_divisor
from cathode_dem.invariance.configuration import (
    parse_drive,
    piston_speed,
    reduction_divisor,
    resolved_protocol,
    run_settings,
)
from cathode_dem.io import DamagedFileError, read_json
from cathode_dem.vocabulary import INVARIANCE_RESULTS

#: Where the kept runs live, relative to the repository.
KEPT_DIR = Path("resources") / "checks"
#: Modules whose whole source makes or measures a run: the plug and piston decks, the die
#: meshes, how LIGGGHTS runs (in segments), and the analysis of the last state (section,
#: contacts, RDF, voxels and the transport solvers).
CODE_MODULES = (
    "cathode_dem.invariance.analysis",
    "cathode_dem.invariance.check",
    "cathode_dem.invariance.configuration",
    "cathode_dem.invariance.decks",
    "cathode_dem.invariance.meshes",
    "cathode_dem.invariance.running",
    "cathode_dem.invariance.segments",
    "cathode_dem.packing",
    "cathode_dem.properties.contacts",
    "cathode_dem.properties.electrode",
    "cathode_dem.properties.multigrid",
    "cathode_dem.properties.transport",
    "cathode_dem.properties.voxels",
    "cathode_dem.section.filament",
)
#: Definitions a run uses from modules shared with the study (the contact model's deck
#: lines, mesh and dump helpers, the LIGGGHTS log reader) and the two job functions; each
#: is hashed with the definitions of its module it uses (``definitions_used``), so an
#: edit elsewhere in those modules, the study's deck for one, keeps the kept runs.
CODE_DEFINITIONS = (
    "cathode_dem.geometry.meshes:fan",
    "cathode_dem.geometry.meshes:grid_faces",
    "cathode_dem.geometry.meshes:oriented",
    "cathode_dem.geometry.stl:stl_text",
    "cathode_dem.invariance.jobs:plug_job",
    "cathode_dem.invariance.jobs:run_job",
    "cathode_dem.simulate.deck:PAIR_STYLE",
    "cathode_dem.simulate.deck:deck_number",
    "cathode_dem.simulate.deck:physics_lines",
    "cathode_dem.simulate.liggghts_log:liggghts_errors",
    "cathode_dem.simulate.liggghts_log:liggghts_warnings",
    "cathode_dem.simulate.liggghts_log:read_log",
    "cathode_dem.simulate.liggghts_log:thermo_by_header",
    "cathode_dem.simulate.snapshots:read_dump",
)
#: Modules the run modules import whose effect enters the hash as data (the settings and
#: keys) or not at all (files, names, mesh checks, restart files' checks, VTK export).
DATA_MODULES = (
    "cathode_dem.budget",
    "cathode_dem.cases.table",
    "cathode_dem.config",
    "cathode_dem.geometry",
    "cathode_dem.geometry.meshcheck",
    "cathode_dem.io",
    "cathode_dem.simulate.materials",
    "cathode_dem.simulate.restarts",
    "cathode_dem.simulate.runplan",
    "cathode_dem.vocabulary",
    "cathode_dem.vtk_export",
)


def _source(module: str) -> str:
    """A module's source, found without importing it."""
    return Path(importlib.util.find_spec(module).origin).read_text()


def _top_level(tree: ast.Module) -> dict[str, ast.stmt]:
    """A module's top-level functions, classes and assignments by name."""
    found: dict[str, ast.stmt] = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            found[node.name] = node
        elif isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                if isinstance(target, ast.Name):
                    found[target.id] = node
    return found


def definitions_used(module: str, names: Iterable[str]) -> list[str]:
    """``names`` and every top-level definition of ``module`` they use, directly or not,
    sorted."""
    table = _top_level(ast.parse(_source(module)))
    todo, seen = list(names), set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo += [n.id for n in ast.walk(table[name]) if isinstance(n, ast.Name) and n.id in table]
    return sorted(seen)


@functools.cache
def code_hash() -> str:
    """SHA-256 of the source of ``CODE_MODULES`` and of ``CODE_DEFINITIONS`` with what they
    use of their modules."""
    digest = hashlib.sha256()
    for name in CODE_MODULES:
        digest.update(name.encode())
        digest.update(_source(name).encode())
    by_module: dict[str, list[str]] = {}
    for item in CODE_DEFINITIONS:
        module, name = item.split(":")
        by_module.setdefault(module, []).append(name)
    for module, names in sorted(by_module.items()):
        text = _source(module)
        table = _top_level(ast.parse(text))
        for name in definitions_used(module, names):
            digest.update(f"{module}:{name}".encode())
            digest.update(ast.get_source_segment(text, table[name]).encode())
    return digest.hexdigest()


def reduction_settings(configs: dict, cohesion: str, reduction: str) -> dict:
    """A reduction's simulated materials and numerics (``configuration.run_settings``)."""
    divisor = reduction_divisor(reduction)
    if divisor is None:
        return run_settings(configs["paper"], cohesion, "paper")
    default = configs["default"]
    if divisor != float(default["reductions"]["stiffness_divisor"]):
        default = with_divisor(default, divisor)
    return run_settings(default, cohesion, "default")


def job_key(root: Path, protocol: str, cohesion: str, reduction: str | None, drive: str | None):
    """What a job's result depends on in config (its materials, protocol, piston speed), as
    plain data: the rule's params, so that a change of any of them reruns the job."""
    configs = preset_configs(Path(root))
    prot = resolved_protocol(protocol, configs["default"])
    key: dict = {"protocol": asdict(prot)}
    if reduction is None:  # the plug: the study's materials, compacted at 10x C's tip speed
        key["settings"] = run_settings(configs[prot.prepare_preset], cohesion, prot.prepare_preset)
        key["speed"] = piston_speed(Path(root), configs["default"], "C")["value"]
    else:
        key["settings"] = reduction_settings(configs, cohesion, reduction)
        case, travel = parse_drive(drive)
        key["speed"] = piston_speed(Path(root), configs["default"], case)["value"]
        key["travel"] = travel
        key["properties"] = configs["default"]["properties"]
    return key


def input_hash(
    root: Path, protocol: str, cohesion: str, reduction: str, drive: str, seed: int
) -> str:
    """The input hash of one run (see the module's docstring)."""
    inputs = {
        "names": [protocol, cohesion, reduction, drive, int(seed)],
        "run": job_key(root, protocol, cohesion, reduction, drive),
        "plug": job_key(root, protocol, cohesion, None, None),
        "code": code_hash(),
    }
    text = json.dumps(inputs, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@functools.cache
def liggghts_build() -> str | None:
    """The installed LIGGGHTS package's version (Debian), for the record; None if unknown."""
    try:
        found = subprocess.run(
            ["dpkg-query", "-W", "-f", "${Version}", "liggghts"],
            capture_output=True,
            text=True,
            check=False,
        )
    except OSError:
        return None
    return found.stdout.strip() or None


def provenance(
    root: Path, protocol: str, cohesion: str, reduction: str, drive: str, seed: int
) -> dict:
    """What a run result carries of its origin: input hash, code hash, LIGGGHTS build."""
    return {
        "input_hash": input_hash(root, protocol, cohesion, reduction, drive, seed),
        "code_hash": code_hash(),
        "liggghts": liggghts_build(),
    }


def kept_path(protocol: str, cohesion: str, reduction: str, drive: str, seed: int) -> Path:
    """Where the kept copy of a run lives, relative to the repository."""
    return KEPT_DIR / protocol / cohesion / reduction / drive / f"seed{seed}.json"


def stored_hash(path: Path) -> str | None:
    """The input hash a run file carries (None: no file, no hash, or a damaged file)."""
    try:
        return read_json(path).get("provenance", {}).get("input_hash")
    except (FileNotFoundError, DamagedFileError):
        return None


def reusable(
    root: Path, protocol: str, cohesion: str, reduction: str, drive: str, seed: int
) -> Path | None:
    """The kept run of these names (relative to ``root``) when its hash is this checkout's,
    else None."""
    path = kept_path(protocol, cohesion, reduction, drive, seed)
    if not (Path(root) / path).exists():
        return None
    expected = input_hash(root, protocol, cohesion, reduction, drive, seed)
    return path if stored_hash(Path(root) / path) == expected else None


def _names(result: Mapping) -> tuple[str, str, str, str, int]:
    drive = result["drive"]["name"] if isinstance(result["drive"], Mapping) else result["drive"]
    return result["protocol"], result["cohesion"], result["reduction"], drive, int(result["seed"])


def mismatches(root: Path, results: Iterable[Mapping]) -> list[str]:
    """One line per run whose stored input hash is not this checkout's (or is missing)."""
    lines = []
    for result in results:
        names = _names(result)
        stored = result.get("provenance", {}).get("input_hash") or result.get("input_hash")
        expected = input_hash(root, *names)
        if stored != expected:
            label = "/".join(map(str, names[1:4])) + f"/seed{names[4]}"
            lines.append(
                f"{label}: input hash {(stored or 'missing')[:12]}, this checkout's "
                f"{expected[:12]} (made by other code or config: run it again)"
            )
    return lines


def keep(root: Path, run_files: Iterable[Path]) -> tuple[list[Path], list[str]]:
    """Copy each finished run whose hash is this checkout's to ``resources/checks/``; the
    paths kept and one line per run refused."""
    root = Path(root)
    kept, refused = [], []
    for path in run_files:
        result = read_json(path)
        problems = mismatches(root, [result])
        if problems:
            refused.append(f"{path}: {problems[0]}")
            continue
        dest = root / kept_path(*_names(result))
        if not (dest.exists() and dest.read_bytes() == Path(path).read_bytes()):
            dest.parent.mkdir(parents=True, exist_ok=True)
            tmp = dest.with_name(f".{dest.name}.tmp{os.getpid()}")
            shutil.copyfile(path, tmp)
            os.replace(tmp, dest)  # a kept file is never seen half-written
        kept.append(dest)
    return kept, refused


def finished_runs(root: Path, protocol: str) -> list[Path]:
    """The run results of ``protocol`` under results/ (rule invariance_run's outputs)."""
    return sorted(
        (Path(root) / INVARIANCE_RESULTS / protocol / "runs").glob("*/*/*/seed*/result.json")
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Keep finished check runs in resources/checks/.")
    parser.add_argument("protocol", help="full, quick or test")
    parser.add_argument("--root", type=Path, default=Path.cwd(), help="the repository")
    args = parser.parse_args(argv)
    runs = finished_runs(args.root, args.protocol)
    kept, refused = keep(args.root, runs)
    for path in kept:
        print(f"kept {path.relative_to(args.root)}")
    for line in refused:
        print(f"refused {line}", file=sys.stderr)
    print(f"{len(kept)} of {len(runs)} finished {args.protocol} runs kept under {KEPT_DIR}/")
    return 2 if refused else 0


if __name__ == "__main__":
    sys.exit(main())
