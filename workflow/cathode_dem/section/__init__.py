"""Stage section (rules/section.smk): the filament section cut from the final snapshot."""
