"""Rule invariance_run: one plug pushed at one reduction and drive, and its metrics."""

import logging
from pathlib import Path

from cathode_dem import stage
from cathode_dem.invariance import jobs


def main(smk):
    w = smk.wildcards
    result = jobs.run_job(
        root=Path.cwd(),
        protocol=w.protocol,
        cohesion=w.cohesion,
        reduction=w.reduction,
        drive=w.drive,
        seed=int(w.seed),
        plug_path=Path(smk.input.plug),
        out=Path(smk.output.result),
        workdir=Path(smk.params.workdir),
        progress=logging.info,
    )
    m = result["run"]["metrics"]
    logging.info(
        "porosity %s, BC-BC coordination %s, %d particles in the section",
        m["porosity"],
        m["bc_bc_coordination"],
        m["section_particles"],
    )


stage.run(snakemake, main)  # noqa: F821
