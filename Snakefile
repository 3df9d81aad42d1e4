# DEM study of conical twin-screw extrusion of dry Li-ion cathode paste.
#
# Stages: geometry -> case matrix -> deck -> simulate (LIGGGHTS) -> section ->
# properties and structure -> figures. Run `snakemake --cores 2` for the default
# study; presets: `--configfile config/smoke.yaml` or `config/paper.yaml`.

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


include: "rules/common.smk"
include: "rules/geometry.smk"
include: "rules/cases.smk"
include: "rules/simulate.smk"
include: "rules/section.smk"
include: "rules/properties.smk"
include: "rules/figures.smk"


# Quick bookkeeping rules run beside snakemake, not as cluster jobs.
localrules:
    all,
    case_matrix,
    deck,
    properties_table,
    properties_summary,
    run_summary,


def study_outputs():
    """Everything the study produces: per-case results, tables, figures and movies."""
    outputs = [f"{RESULTS}/cases.tsv", f"{RESULTS}/properties.tsv"]
    outputs += expand(f"{RESULTS}/sim/{{case}}/run.json", case=CASE_NAMES)
    outputs += expand(f"{RESULTS}/structure/{{case}}.json", case=CASE_NAMES)
    return outputs + figure_outputs()


rule all:
    default_target: True
    input:
        study_outputs(),
