"""Rule invariance_check: one comparison (cohesion or speed) judged from its runs."""

import logging
from pathlib import Path

from cathode_dem import stage
from cathode_dem.invariance import jobs


def main(smk):
    check = jobs.check_job(
        [Path(p) for p in smk.input.runs],
        smk.wildcards.comparison,
        Path(smk.output.json),
        Path(smk.output.md),
        command=smk.params.command,
    )
    for key, entry in check["metrics"].items():
        if "judgement" in entry:
            j = entry["judgement"]
            verdicts = {d: c["verdict"] for d, c in j["candidates"].items()}
            logging.info(
                "%s: %s, largest kept divisor %s", key, verdicts, j["largest_kept_divisor"]
            )


stage.run(snakemake, main)  # noqa: F821
