"""Rule properties_table: all cases' properties in one TSV."""

from cathode_dem import stage
from cathode_dem.properties import electrode


def main(smk):
    electrode.write_properties_table(
        list(smk.input.properties), list(smk.params.cases), smk.output.table
    )


stage.run(snakemake, main)  # noqa: F821
