"""Rules fig5_cohesion and fig6_speed: filament microstructures and their properties."""

from cathode_dem import stage
from cathode_dem.figures.microstructure import render_microstructure_figure


def main(smk):
    render_microstructure_figure(
        smk.params.cases,
        list(smk.input.sections),
        list(smk.input.properties),
        smk.output.pdf,
        smk.output.png,
        all_names=smk.params.all_names,
        title=smk.params.title,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
