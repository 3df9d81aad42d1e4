rule properties:
    """Electrode properties and coordination numbers of the filament microstructure."""
    input:
        section=rules.section.output.section,
        geometry=rules.geometry.output.geometry,
    output:
        properties=f"{RESULTS}/properties/{{case}}.json",
    params:
        properties=config["properties"],
        bc_diameter=config["materials"]["BC"]["diameter"],
        seed=config["study"]["seed"],
    threads: 2
    resources:
        mem_mb=4000,
    log:
        f"{LOGS}/properties/{{case}}.log",
    benchmark:
        f"{BENCH}/properties/{{case}}.tsv"
    script:
        "../workflow/scripts/properties.py"


rule properties_table:
    """All cases' properties in one table."""
    input:
        properties=expand(f"{RESULTS}/properties/{{case}}.json", case=CASE_NAMES),
    output:
        table=f"{RESULTS}/properties.tsv",
    params:
        cases=CASE_NAMES,
    log:
        f"{LOGS}/properties_table.log",
    script:
        "../workflow/scripts/properties_table.py"


rule structure:
    """Partial RDFs, mixing index and fill level of the extruder contents per snapshot."""
    input:
        snapshots=rules.simulate.output.snapshots,
        geometry=rules.geometry.output.geometry,
    output:
        structure=f"{RESULTS}/structure/{{case}}.json",
    params:
        am_diameter=config["materials"]["AM"]["diameter"],
        rdf_bins=60,
        seed=config["study"]["seed"],
    log:
        f"{LOGS}/structure/{{case}}.log",
    benchmark:
        f"{BENCH}/structure/{{case}}.tsv"
    script:
        "../workflow/scripts/structure.py"
