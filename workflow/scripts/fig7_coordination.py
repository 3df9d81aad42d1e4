"""Rule fig7_coordination: BC-BC coordination number distributions (Fig. 7)."""

from cathode_dem import stage
from cathode_dem.figures.fig7_coordination import render_coordination_figure


def main(smk):
    render_coordination_figure(
        smk.params.cases,
        list(smk.input.properties),
        smk.output.pdf,
        smk.output.png,
        all_names=smk.params.all_names,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
