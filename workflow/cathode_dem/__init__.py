"""DEM study of conical twin-screw extrusion of dry Li-ion cathode paste.

Modules, one per concept: ``geometry`` (parametric extruder, scaling, STL),
``meshcheck`` (mesh validity for LIGGGHTS), ``materials`` (formulation and
contact parameters), ``deck`` (LIGGGHTS input), ``runcontrol`` (segmented,
restartable runs), ``section`` (filament particles), ``voxels``, ``transport``,
``structure`` (coordination, RDF, mixing), ``properties``, ``plotting``.
All quantities are SI.
"""
