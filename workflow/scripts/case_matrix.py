"""Rule case_matrix: write the validated case matrix (config cases plus sweeps)."""

from cathode_dem import stage
from cathode_dem.io import write_text

COLUMNS = ("case", "feeding", "cohesion", "rpm", "description")


def main(smk):
    lines = ["\t".join(COLUMNS)]
    lines += ["\t".join(str(case[c]) for c in COLUMNS) for case in smk.params.cases]
    write_text(smk.output.cases, "\n".join(lines) + "\n")


stage.run(snakemake, main)  # noqa: F821
