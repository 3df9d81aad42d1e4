"""Stages properties and structure (rules/properties.smk): the electrode properties of the
filament section, and the mixing and filling of the extruder contents over time."""
