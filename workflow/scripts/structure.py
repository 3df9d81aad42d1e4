"""Rule structure: fill level, mixing index and partial RDFs of the extruder contents."""

import logging

from cathode_dem import mixing, snapshots, stage
from cathode_dem.io import read_json, write_json


def main(smk):
    geometry = read_json(smk.input.geometry)
    scaled = geometry["scaled"]
    fill_region = {"zlo": scaled["z_outlet"], "zhi": scaled["z_throat_bottom"]}
    free_volume = geometry["volumes"]["free_volume"]
    am_d = smk.params.am_diameter
    series = []
    count = snapshots.snapshot_count(smk.input.snapshots)
    for index in range(count):
        snap = snapshots.read_snapshot(smk.input.snapshots, index)
        snap["index"] = index
        series.append(mixing.snapshot_metrics(snap, fill_region, free_volume, 2.0 * am_d))
    final = snapshots.read_snapshot(smk.input.snapshots, -1)
    record = {
        "case": smk.wildcards.case,
        "snapshots": series,
        "rdf": mixing.final_rdfs(final, am_d, smk.params.rdf_bins, smk.params.seed),
        "mixing_cell_size": 2.0 * am_d,
        "units": {"time": "s", "r": "m", "fill_fraction": "-", "mixing_index": "-"},
    }
    write_json(smk.output.structure, record)
    logging.info("%d snapshots; final fill fraction %.3f", count, series[-1]["fill_fraction"])


stage.run(snakemake, main)  # noqa: F821
