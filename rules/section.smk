rule section:
    """Particles inside the cylindrical filament section at the final state."""
    input:
        snapshots=rules.simulate.output.snapshots,
        geometry=rules.geometry.output.geometry,
    output:
        section=f"{RESULTS}/section/{{case}}.h5",
        vtk=f"{RESULTS}/section/{{case}}.vtp",
    log:
        f"{LOGS}/section/{{case}}.log",
    benchmark:
        f"{BENCH}/section/{{case}}.tsv"
    conda:
        ENV
    params:
        end_margin=section_end_margin(config),
    script:
        "../workflow/scripts/section.py"
