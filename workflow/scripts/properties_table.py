"""Rule properties_table: all cases' properties in one TSV."""

from cathode_dem import properties, stage


def main(smk):
    properties.write_properties_table(
        list(smk.input.properties), list(smk.params.cases), smk.output.table
    )


stage.run(snakemake, main)  # noqa: F821
