"""Rule invariance_plug: the compacted plug of one cohesion set and packing seed."""

import logging
from pathlib import Path

from cathode_dem import stage
from cathode_dem.invariance import jobs


def main(smk):
    w = smk.wildcards
    plug = jobs.plug_job(
        root=Path.cwd(),
        protocol=w.protocol,
        cohesion=w.cohesion,
        seed=int(w.seed),
        out=Path(smk.output.plug),
        dump=Path(smk.output.dump),
        workdir=Path(smk.params.workdir),
        progress=logging.info,
    )
    logging.info(
        "plug of %d particles, solid fraction %.3f in barrel and cone",
        sum(plug["inserted"].values()),
        plug["solid_fraction_barrel_cone"],
    )


stage.run(snakemake, main)  # noqa: F821
