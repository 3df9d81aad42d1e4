"""Rule movies: the extruder filling and one AM and one BC particle path of one case (GIF)."""

import logging

from cathode_dem import stage
from cathode_dem.figures import movies


def main(smk):
    case = smk.params.case
    movies.render_filling_movie(smk.input.snapshots, smk.input.geometry, case, smk.output.filling)
    tracked = movies.render_trajectory_movie(
        smk.input.snapshots, smk.input.geometry, case, smk.output.trajectory
    )
    logging.info("tracked particles: %s", tracked)


stage.run(snakemake, main)  # noqa: F821
