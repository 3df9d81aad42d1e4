rule geometry:
    """Scale the lab-scale conical twin-screw extruder and write its LIGGGHTS meshes."""
    input:
        lab=config["geometry"]["lab_parameters"],
    output:
        geometry=f"{RESULTS}/geometry/geometry.json",
    log:
        f"{LOGS}/geometry.log",
    benchmark:
        f"{BENCH}/geometry.tsv"
    conda:
        ENV
    params:
        geometry=config["geometry"],
    script:
        "../workflow/scripts/geometry.py"
