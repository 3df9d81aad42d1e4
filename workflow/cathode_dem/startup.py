"""The checks of everything the workflow reads, at start-up, before any job runs.

:func:`validate` checks the configuration (``config``: schema, then the rules a schema
cannot express), the lab geometry file (``geometry.lab.check_lab_parameters``), the
case table (``cases.table.read_cases``), the cases the figures name and the comparison
check's recorded verdicts (``verdicts.load``); rules/common.smk
then checks each case's predicted cost (``budget.check``). Every mistake is one
``ConfigError`` line naming the key, the value and what is allowed. This module stands
above the stages whose inputs it checks; ``config`` below them all.
"""

from __future__ import annotations

from pathlib import Path

from cathode_dem import verdicts
from cathode_dem.cases.table import read_cases
from cathode_dem.config import (
    ROOT,
    check_figures,
    check_semantics,
    outlasting_window,
    validate_schema,
)
from cathode_dem.geometry.lab import check_lab_parameters
from cathode_dem.simulate.steady_state import window_segments


def validate(config: dict, root: Path = ROOT) -> list[dict]:
    """Validate everything; return the case list. Raises ConfigError.

    The run plans of the cases are checked after this (``budget.check``): they need
    the extruder's dimensions, and this needs nothing but the files.
    """
    validate_schema(config)
    check_semantics(config, root)
    check_lab_parameters(config, root)
    cases = read_cases(Path(root) / config["cases"], config)
    check_figures(config, [c["case"] for c in cases])
    verdicts.load()  # the comparison check's record, read into run.json and the figures
    return cases


def stop_window_warnings(config: dict, cases: list[dict]) -> list[str]:
    """A line for each case whose stop window (``steady_state.window_segments``, whole
    feeding cycles per half for a sequential feed) is longer than its run: it can only
    end at ``simulation.max_revolutions``. Not refused: a short run of a few segments
    (a test, a benchmark) is a choice, and ``run.json`` says how it ended."""
    sim = config["simulation"]
    cycle = config["feed"]["sequential_cycle_segments"]
    lines = []
    for case in cases:
        window = window_segments(config["steady_state"], case["feeding"], cycle)
        revolutions = outlasting_window(window, sim)
        if revolutions is not None:
            lines.append(
                f"case {case['case']} ({case['feeding']} feed) cannot stop on a steady "
                f"state: its window of {window} segments ({revolutions:g} revolutions; "
                f"steady_state.window_segments = {config['steady_state']['window_segments']}"
                f", feed.sequential_cycle_segments = {cycle}) is longer than the run "
                f"(simulation.max_revolutions = {sim['max_revolutions']:g}); it will end "
                "at max_revolutions"
            )
    return lines
