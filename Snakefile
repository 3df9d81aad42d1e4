# DEM study of conical twin-screw extrusion of dry Li-ion cathode paste.
#
# Stages: geometry -> case matrix -> deck -> simulate (LIGGGHTS) -> section ->
# properties and structure -> figures. Run `snakemake --cores 2` for the default
# study (rule all), then `snakemake --cores 2 speed` for the cases of
# study.speed_cases (the default's case E) and the figures comparing them;
# presets: `--configfile config/smoke.yaml` or `config/paper.yaml`.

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
include: "rules/invariance.smk"


# Quick bookkeeping rules run beside snakemake, not as cluster jobs.
localrules:
    all,
    speed,
    case_matrix,
    deck,
    properties_table,
    properties_summary,
    run_summary,
    invariance,
    invariance_quick,
    invariance_speed,
    invariance_check,


rule all:
    default_target: True
    input:
        f"{RESULTS}/cases.tsv",
        f"{RESULTS}/properties.tsv",
        expand(f"{RESULTS}/sim/{{case}}/run.json", case=ALL_CASE_NAMES),
        expand(f"{RESULTS}/structure/{{case}}.json", case=ALL_CASE_NAMES),
        FIGURE_TARGETS,


rule speed:
    """The cases of study.speed_cases and the figures comparing them, beside rule all's."""
    input:
        expand(f"{RESULTS}/sim/{{case}}/run.json", case=TARGETS["speed"]["cases"]),
        expand(f"{RESULTS}/structure/{{case}}.json", case=TARGETS["speed"]["cases"]),
        expand(f"{RESULTS}/properties/{{case}}.json", case=TARGETS["speed"]["cases"]),
        SPEED_FIGURE_TARGETS,
