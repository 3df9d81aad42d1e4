"""What every rule script shares: logging to the rule's log and a clean failure.

Expected failures (a LIGGGHTS error, a rejected mesh, a bad config) end the
job with their message and no traceback; anything else is a bug and keeps its
traceback. A damaged input (a truncated HDF5 file, JSON that does not parse)
is an expected failure too: before ``main`` runs every input is checked
(``io.check_file``), and the job ends with one line, on stderr and in its log,
naming the file, what is wrong and the command that rebuilds it
(``PRODUCERS`` says which rule makes which results file).
"""

from __future__ import annotations

import logging
import os
import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from cathode_dem.io import DamagedFileError, check_file
from cathode_dem.vocabulary import INVARIANCE_RESULTS

EXPECTED_ERRORS: tuple[type[BaseException], ...] = (ValueError, RuntimeError, FileNotFoundError)


@dataclass(frozen=True)
class Producer:
    """The rule that writes the results files matching ``pattern``.

    Patterns are relative to ``root`` (None: the study's ``results/{study}/``).
    In a pattern ``{name}`` is one path part (reused in ``target`` and
    ``discard``), ``*`` part of one, ``**`` any depth. ``target`` is the declared
    output to force (default: the file itself), ``discard`` a folder to delete
    first because the rule cannot rebuild the file from it, ``beside`` a glob of
    files the rule writes beside this one, read through it (checked with it).
    """

    pattern: str
    rule: str
    target: str | None = None
    discard: str | None = None
    beside: str | None = None
    root: str | None = None

    def match(self, rel: str) -> dict[str, str] | None:
        """The pattern's named parts if ``rel`` matches it, else None."""
        regex = ""
        for token in re.split(r"(\{\w+\}|\*\*|\*)", self.pattern):
            if token == "**":
                regex += ".+"
            elif token == "*":
                regex += "[^/]*"
            elif token.startswith("{"):
                regex += f"(?P<{token[1:-1]}>[^/]+)"
            else:
                regex += re.escape(token)
        found = re.fullmatch(regex, rel)
        return found.groupdict() if found else None


#: Which rule writes each results file that another job reads (tested against
#: the workflow's DAG in tests/unit/test_stage_inputs.py).
PRODUCERS: tuple[Producer, ...] = (
    Producer("geometry/geometry.json", "geometry", beside="*.stl"),
    Producer("geometry/*.stl", "geometry", target="geometry/geometry.json"),
    Producer("cases.tsv", "case_matrix"),
    Producer("sim/{case}/plan.json", "deck"),
    Producer("sim/{case}/deck.liggghts", "deck"),
    Producer("sim/{case}/run.json", "simulate"),
    Producer("sim/{case}/snapshots.h5", "simulate"),
    Producer("sim/{case}/vtk/**", "simulate", target="sim/{case}/vtk"),
    # restart files, dumps and progress of a case's segments: a damaged one means
    # the run starts over (old segments cannot be redone one by one)
    Producer(
        "sim/{case}/work/**", "simulate", target="sim/{case}/run.json", discard="sim/{case}/work"
    ),
    Producer("section/{case}.h5", "section"),
    Producer("section/{case}.vtp", "section"),
    Producer("properties/{case}.json", "properties"),
    Producer("properties.tsv", "properties_table"),
    Producer("structure/{case}.json", "structure"),
    # the reduction check's files, whatever the study
    Producer(
        "{protocol}/plugs/{cohesion}/seed{seed}/plug.json",
        "invariance_plug",
        beside="plug.dump",
        root=INVARIANCE_RESULTS,
    ),
    Producer(
        "{protocol}/plugs/{cohesion}/seed{seed}/plug.dump",
        "invariance_plug",
        target="{protocol}/plugs/{cohesion}/seed{seed}/plug.json",
        root=INVARIANCE_RESULTS,
    ),
    Producer(
        "{protocol}/runs/{cohesion}/{reduction}/{drive}/seed{seed}/result.json",
        "invariance_run",
        root=INVARIANCE_RESULTS,
    ),
)


def producer_of(path: str | os.PathLike[str], config: dict) -> tuple[Producer, dict] | None:
    """The producer of a results file and the pattern's named parts (None: no rule makes it)."""
    relative = PurePosixPath(os.path.relpath(os.path.abspath(path)))
    for producer in PRODUCERS:
        rel = _relative_to(relative, _producer_root(producer, config))
        parts = None if rel is None else producer.match(rel)
        if parts is not None:
            return producer, parts
    return None


def _producer_root(producer: Producer, config: dict) -> PurePosixPath:
    """The folder ``producer``'s pattern is relative to."""
    if producer.root is not None:
        return PurePosixPath(producer.root)
    return PurePosixPath("results", str(config.get("study", {}).get("name", "")))


def _relative_to(relative: PurePosixPath, root: PurePosixPath) -> str | None:
    """``relative`` (to the working directory) as a path under ``root``, None if outside it."""
    try:
        return str(relative.relative_to(root))
    except ValueError:
        return None


def describe_damage(err: DamagedFileError, config: dict) -> str:
    """One line: the damaged file, what is wrong, the rule that makes it and how to rebuild."""
    head = f"damaged input {_shown(err.path)}: {err.problem}"
    found = producer_of(err.path, config)
    if found is None:
        return f"{head}; no rule makes it: restore it (e.g. `git checkout -- {_shown(err.path)}`)"
    producer, parts = found
    root = _producer_root(producer, config)
    target = root / producer.target.format(**parts) if producer.target else _shown(err.path)
    options = _config_options(config)
    command = f"snakemake --cores 2{options or ''} --forcerun {target}"
    if producer.discard:
        command = f"rm -rf {root / producer.discard.format(**parts)} && {command}"
    tail = "" if options is not None else " and this run's --configfile options"
    return f"{head}; rule {producer.rule} makes it: rebuild it with `{command}`{tail}"


def _shown(path: Path) -> str:
    return os.path.relpath(path) if path.is_absolute() else str(path)


def _config_options(config: dict) -> str | None:
    """The --configfile options that give ``config`` if it is a preset as it stands, else None."""
    from cathode_dem.config import preset_configs

    preset = config.get("study", {}).get("preset")
    try:
        same = preset_configs(Path.cwd()).get(preset) == config
    except (OSError, ValueError):
        same = False
    if not same:
        return None
    return "" if preset == "default" else f" --configfile config/{preset}.yaml"


def job_inputs(paths: Iterable[str | os.PathLike[str]], config: dict) -> list[Path]:
    """The input files of a job, with the files their producers write beside them."""
    out: list[Path] = []
    for path in map(Path, paths):
        if not path.is_file():
            continue
        out.append(path)
        found = producer_of(path, config)
        if found is not None and found[0].beside:
            out += sorted(path.parent.glob(found[0].beside))
    return out


def check_inputs(paths: Iterable[str | os.PathLike[str]], deep: bool = False) -> None:
    """Raise DamagedFileError for the first input that does not read as its kind."""
    for path in paths:
        check_file(path, deep=deep)


def run(snakemake: Any, main: Callable[[Any], None]) -> None:
    """Run ``main(snakemake)`` with logging to ``snakemake.log[0]`` and to stderr."""
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if len(snakemake.log):
        handlers.append(logging.FileHandler(snakemake.log[0], mode="w"))
    logging.basicConfig(
        level=logging.INFO,
        format=f"%(asctime)s [{snakemake.rule}] %(message)s",
        datefmt="%H:%M:%S",
        handlers=handlers,
        force=True,
    )
    if not os.environ.get("DISPLAY"):  # headless: render through EGL, skip the X attempt
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    for noisy in ("fontTools", "matplotlib", "PIL"):  # their INFO lines are not progress
        logging.getLogger(noisy).setLevel(logging.WARNING)
    log = logging.getLogger(snakemake.rule)
    config = dict(snakemake.config)
    inputs = job_inputs(snakemake.input, config)
    try:
        check_inputs(inputs)
        main(snakemake)
    except DamagedFileError as err:
        log.error("%s", describe_damage(err, config))
        sys.exit(1)
    except Exception as err:
        if isinstance(err, EXPECTED_ERRORS) and type(err).__module__.startswith("cathode_dem"):
            log.error("%s", err)
            sys.exit(1)
        try:  # a read error the quick check cannot see (a corrupt HDF5 chunk)?
            check_inputs(inputs, deep=True)
        except DamagedFileError as damaged:
            log.error("%s", describe_damage(damaged, config))
            sys.exit(1)
        raise
