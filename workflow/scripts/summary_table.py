"""Rules properties_summary and run_summary: the study's tables (Markdown, LaTeX, HTML)."""

from cathode_dem import stage
from cathode_dem.figures import tables


def main(smk):
    if smk.rule == "run_summary":
        tables.write_run_summary(
            list(smk.input.runs),
            smk.params.cases,
            smk.params.study,
            smk.output.tsv,
            smk.output.markdown,
            smk.output.html,
        )
    else:
        tables.write_properties_tables(
            smk.input.table,
            smk.params.cases,
            smk.output.markdown,
            smk.output.latex,
            smk.output.html,
        )


stage.run(snakemake, main)  # noqa: F821
