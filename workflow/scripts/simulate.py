"""Rule simulate: run one case in restartable segments, then write its outputs."""

import logging
import os
import shlex
from pathlib import Path

from cathode_dem import stage
from cathode_dem.io import read_json
from cathode_dem.simulate import runcontrol


def main(smk):
    plan = read_json(smk.input.plan)
    launcher = [*shlex.split(smk.resources.mpi), "-n", str(smk.resources.tasks)]
    if os.geteuid() == 0:  # Open MPI refuses root unless told
        os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    run = runcontrol.CaseRun(
        plan=plan,
        deck_text=Path(smk.input.deck).read_text(),
        geometry_dir=Path(smk.input.geometry).parent,
        workdir=Path(smk.params.workdir),
        launcher=launcher,
    )
    logging.info(
        "case %s: %s, work folder %s", plan["case"], " ".join(launcher), smk.params.workdir
    )
    progress = run.run()
    record = run.finalize(
        progress,
        Path(smk.output.run),
        Path(smk.output.snapshots),
        Path(smk.output.vtk),
        smk.params.preset,
    )
    logging.info(
        "case %s stopped (%s) at t = %.4g s: %d particles inside, %d out, %d lost",
        plan["case"],
        record["stop_reason"],
        record["simulated_time"],
        record["particles"]["inside"],
        sum(record["particles"]["out"].values()),
        record["particles"]["lost"],
    )


stage.run(snakemake, main)  # noqa: F821
