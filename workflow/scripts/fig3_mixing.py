"""Rule fig3_mixing: mixing state and partial RDFs of the feeding cases (Fig. 3)."""

from cathode_dem import stage
from cathode_dem.figures.fig3_mixing import render_mixing_figure


def main(smk):
    render_mixing_figure(
        smk.params.cases,
        list(smk.input.snapshots),
        list(smk.input.structures),
        smk.input.geometry,
        smk.output.pdf,
        smk.output.png,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
