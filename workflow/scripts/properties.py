"""Rule properties: electrode properties of one filament section."""

import logging

from cathode_dem import stage
from cathode_dem.io import read_json, write_json
from cathode_dem.properties import electrode
from cathode_dem.section import filament


def main(smk):
    sec = filament.read_section_h5(smk.input.section)
    cylinder = read_json(smk.input.geometry)["filament"]
    params = dict(smk.params.properties, bc_diameter=smk.params.bc_diameter, seed=smk.params.seed)
    result = electrode.compute_properties(sec, cylinder, params)
    write_json(smk.output.properties, result)
    logging.info(
        "porosity %s, tortuosity factor %s", result["porosity"], result["tortuosity_factor"]
    )


stage.run(snakemake, main)  # noqa: F821
