"""Stages deck and simulate (rules/simulate.smk): the run plan of a case, its LIGGGHTS
deck, and the segmented, restartable, supervised LIGGGHTS run."""
