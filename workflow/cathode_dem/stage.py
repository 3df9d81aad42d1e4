"""What every rule script shares: logging to the rule's log and a clean failure.

Expected failures (a LIGGGHTS error, a rejected mesh, a bad config) end the
job with their message and no traceback; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable
from typing import Any

EXPECTED_ERRORS: tuple[type[BaseException], ...] = (ValueError, RuntimeError, FileNotFoundError)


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
    try:
        main(snakemake)
    except EXPECTED_ERRORS as err:
        if type(err).__module__.startswith("cathode_dem"):
            logging.getLogger(snakemake.rule).error("%s", err)
            sys.exit(1)
        raise
