# The study's screw length at the default's reduction (issue: does the study's screw
# length pass the feed?). On top of config/config.yaml: the paper preset's screws
# (keep_length_fraction 0.3, 2.2e5 particles packed), everything else the default's
# (D = 1e6, flood feed, packed side-by-side start), to 2 revolutions: enough for the
# die's stress, the intake and the outflow's AM share to be read off.
# docs/notes/2026-12-24-study-screws-first-segments.md.
study:
  name: screws30
geometry:
  keep_length_fraction: 0.3
simulation:
  max_revolutions: 2.0
  mpi_ranks: 1  # one core; the other runs the reduction check
