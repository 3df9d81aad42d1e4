rule properties:
    """Electrode properties and coordination numbers of the filament microstructure."""
    input:
        section=rules.section.output.section,
        geometry=rules.geometry.output.geometry,
    output:
        properties=f"{RESULTS}/properties/{{case}}.json",
    log:
        f"{LOGS}/properties/{{case}}.log",
    benchmark:
        f"{BENCH}/properties/{{case}}.tsv"
    conda:
        ENV
    # the voxel solver (scipy sparse + pyamg) runs on one core
    threads: 1
    resources:
        # the voxel grid's predicted memory (budget.property_grid), with a margin and a floor
        mem_mb=properties_request,
    params:
        properties=config["properties"],
        bc_diameter=config["materials"]["BC"]["diameter"],
        seed=config["study"]["seed"],
    script:
        "../workflow/scripts/properties.py"


rule properties_table:
    """The properties of rule all's cases in one table."""
    input:
        properties=expand(f"{RESULTS}/properties/{{case}}.json", case=ALL_CASE_NAMES),
    output:
        table=f"{RESULTS}/properties.tsv",
    log:
        f"{LOGS}/properties_table.log",
    conda:
        ENV
    params:
        cases=ALL_CASE_NAMES,
    script:
        "../workflow/scripts/properties_table.py"


rule structure:
    """Partial RDFs, mixing index and fill level of the extruder contents per snapshot."""
    input:
        snapshots=rules.simulate.output.snapshots,
        plan=rules.deck.output.plan,
    output:
        structure=f"{RESULTS}/structure/{{case}}.json",
    log:
        f"{LOGS}/structure/{{case}}.log",
    benchmark:
        f"{BENCH}/structure/{{case}}.tsv"
    conda:
        ENV
    params:
        am_diameter=config["materials"]["AM"]["diameter"],
        mixing_cell=mixing_cell_size(config),
        rdf_bins=config["structure"]["rdf_bins"],
        seed=config["study"]["seed"],
    script:
        "../workflow/scripts/structure.py"
