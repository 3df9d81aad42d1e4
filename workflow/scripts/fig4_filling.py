"""Rule fig4_filling: evolution of the extruder filling (Fig. 4)."""

from cathode_dem import stage
from cathode_dem.figures.fig4_filling import render_filling_figure


def main(smk):
    render_filling_figure(
        smk.params.cases,
        list(smk.input.snapshots),
        list(smk.input.structures),
        smk.input.geometry,
        smk.output.pdf,
        smk.output.png,
        all_names=smk.params.all_names,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
