"""Rule structure: fill level, mixing index and partial RDFs of the extruder contents."""

import logging

from cathode_dem import stage
from cathode_dem.io import read_json, write_json
from cathode_dem.properties import structure
from cathode_dem.simulate import snapshots


def main(smk):
    # the fill level as the run control measures it: the plan's region and free volume
    plan = read_json(smk.input.plan)
    fill_region, free_volume = plan["fill_region"], plan["free_volume"]
    am_d, cell = smk.params.am_diameter, smk.params.mixing_cell
    series = []
    count = snapshots.snapshot_count(smk.input.snapshots)
    for index in range(count):
        snap = snapshots.read_snapshot(smk.input.snapshots, index)
        snap["index"] = index
        series.append(structure.snapshot_metrics(snap, fill_region, free_volume, cell))
    final = snapshots.read_snapshot(smk.input.snapshots, -1)
    record = {
        "case": smk.wildcards.case,
        "snapshots": series,
        "rdf": structure.final_rdfs(final, am_d, smk.params.rdf_bins, smk.params.seed),
        "mixing_cell_size": cell,
        "units": {"time": "s", "r": "m", "fill_fraction": "-", "mixing_index": "-"},
    }
    write_json(smk.output.structure, record)
    logging.info("%d snapshots; final fill fraction %.3f", count, series[-1]["fill_fraction"])


stage.run(snakemake, main)  # noqa: F821
