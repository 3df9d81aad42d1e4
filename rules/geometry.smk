rule geometry:
    """Scale the lab-scale conical twin-screw extruder and write its LIGGGHTS meshes."""
    input:
        lab=config["geometry"]["lab_parameters"],
    output:
        geometry=f"{RESULTS}/geometry/geometry.json",
    params:
        geometry=config["geometry"],
    log:
        f"{LOGS}/geometry.log",
    benchmark:
        f"{BENCH}/geometry.tsv"
    script:
        "../workflow/scripts/geometry.py"
