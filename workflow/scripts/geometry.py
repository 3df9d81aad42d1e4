"""Rule geometry: scale the lab extruder and write its meshes and geometry.json."""

from pathlib import Path

from cathode_dem import stage
from cathode_dem.geometry import build, lab


def main(smk):
    cfg = smk.params.geometry
    build.build_geometry(
        lab=lab.load_lab_parameters(Path(smk.input.lab)),
        outlet_diameter=cfg["outlet_diameter"],
        keep_length_fraction=cfg["keep_length_fraction"],
        filament_length_diameters=cfg["filament_length_diameters"],
        resolution=cfg.get("resolution", {}),
        min_clearance=cfg["min_clearance"],
        outdir=Path(smk.output.geometry).parent,
    )


stage.run(snakemake, main)  # noqa: F821
