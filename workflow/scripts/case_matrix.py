"""Rule case_matrix: write the validated case matrix (config cases plus sweeps)."""

from cathode_dem import stage
from cathode_dem.cases.table import cases_tsv
from cathode_dem.io import atomic_path


def main(smk):
    # UTF-8 whatever the locale, so the descriptions read back exactly (cases.table.read_cases)
    with atomic_path(smk.output.cases) as tmp:
        tmp.write_text(cases_tsv(smk.params.cases), encoding="utf-8")


stage.run(snakemake, main)  # noqa: F821
