rule case_matrix:
    """The validated case matrix (config cases plus sweeps) as the study ran it."""
    input:
        cases=config["cases"],
    output:
        cases=f"{RESULTS}/cases.tsv",
    log:
        f"{LOGS}/case_matrix.log",
    conda:
        ENV
    params:
        cases=CASES,
    script:
        "../workflow/scripts/case_matrix.py"
