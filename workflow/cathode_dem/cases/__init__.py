"""Stage case_matrix (rules/cases.smk): the case table and its sweeps."""
