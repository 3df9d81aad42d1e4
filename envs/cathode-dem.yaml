# Conda environment of every rule, for clusters that deploy software with
# `--sdm conda` (see docs/cluster.md). Local runs and CI use the Debian
# packages plus the pinned pip lock instead (envs/setup.sh); conda channels are
# not reachable there, so this file is not exercised by the test suite.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - openmpi=4.1
  # LIGGGHTS-PUBLIC 3.8: use conda-forge's `liggghts` where your platform has
  # it, or remove this line and load the cluster's LIGGGHTS module instead.
  - liggghts=3.8
  - pip
  - pip:
      - -r requirements.lock
      - -e ..
