"""Rule deck: resolve one case into its run plan and render its LIGGGHTS deck."""

import logging

from cathode_dem import stage
from cathode_dem.io import read_json, write_json, write_text
from cathode_dem.simulate.deck import render_deck
from cathode_dem.simulate.runplan import build_plan


def main(smk):
    plan = build_plan(smk.params.config, smk.params.case, read_json(smk.input.geometry))
    write_json(smk.output.plan, plan)
    write_text(smk.output.deck, render_deck(plan))
    logging.info(
        "case %s: dt %.3g s (%.0f %% of the %s Rayleigh time), %d steps per segment, "
        "at most %d segments",
        plan["case"],
        plan["dt"],
        100 * plan["rayleigh_fraction"],
        plan["rayleigh_limiting_type"],
        plan["segment_steps"],
        plan["max_segments"],
    )


stage.run(snakemake, main)  # noqa: F821
