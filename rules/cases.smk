rule case_matrix:
    """The validated case matrix (config cases plus sweeps) as the study ran it."""
    input:
        cases=config["cases"],
    output:
        cases=f"{RESULTS}/cases.tsv",
    params:
        cases=CASES,
    log:
        f"{LOGS}/case_matrix.log",
    script:
        "../workflow/scripts/case_matrix.py"
