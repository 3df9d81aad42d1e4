"""Rule fig2_geometry: the particles and the extruder (Fig. 2)."""

from pathlib import Path

from cathode_dem import stage


def main(smk):
    from cathode_dem.figures.fig2_geometry import render_fig2_geometry

    render_fig2_geometry(
        Path(smk.input.geometry).parent,
        Path(smk.output.pdf),
        Path(smk.output.png),
        am_diameter=smk.params.am_diameter,
        bc_diameter=smk.params.bc_diameter,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
