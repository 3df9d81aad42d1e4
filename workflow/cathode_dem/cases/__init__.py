"""Stage cases (rules/cases.smk): the case table and its sweeps."""
