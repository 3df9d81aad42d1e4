"""Rule sweep_trend: every electrode property against the swept parameter."""

from cathode_dem import stage
from cathode_dem.figures.sweep import render_sweep_figure


def main(smk):
    render_sweep_figure(
        smk.params.cases,
        list(smk.input.properties),
        smk.wildcards.parameter,
        smk.output.pdf,
        smk.output.png,
        base=smk.wildcards.base,
        footnote=smk.params.footnote,
    )


stage.run(snakemake, main)  # noqa: F821
