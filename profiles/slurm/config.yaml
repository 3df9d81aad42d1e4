# SLURM clusters, with snakemake-executor-plugin-slurm (pinned in envs/):
#   snakemake --workflow-profile profiles/slurm [--configfile config/paper.yaml]
# Pass it as --workflow-profile, not --profile: Snakemake applies
# profiles/default as the workflow profile of every run unless told otherwise,
# and its keys would override these. See docs/cluster.md.
#
# What differs between clusters comes from the environment, so nothing here has
# to be edited for a new cluster. Partition and account use the names sbatch
# itself reads:
#   export SBATCH_PARTITION=compute SBATCH_ACCOUNT=myproject
#   export CATHODE_DEM_MPI_LAUNCHER="srun --mpi=pmi2"   # default: srun --mpi=pmix
# Unset, the plugin uses the cluster's default partition and guesses the account.
__use_yte__: true
__definitions__:
  - import os

executor: slurm
# At most this many SLURM jobs queued or running at once.
jobs: 50
# Shared file systems on clusters are slow to show new files on the login node.
latency-wait: 60
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
# One failed case must not stop the other cases from running.
keep-going: true
# A simulation killed at its walltime is retried (with a longer `runtime`,
# scaled by `attempt` in the rule) and resumes from its restart files.
retries: 2

default-resources:
  # Minutes and MB for the small rules; `simulate` sets its own from the preset.
  runtime: 30
  mem_mb: 2000
  ?if os.environ.get("SBATCH_PARTITION"):
    slurm_partition: ?repr(os.environ["SBATCH_PARTITION"])
  ?if os.environ.get("SBATCH_ACCOUNT"):
    slurm_account: ?repr(os.environ["SBATCH_ACCOUNT"])

set-resources:
  simulate:
    # One CPU per MPI rank: the rule's `threads` (= ranks, for local runs) would
    # otherwise become --cpus-per-task and ask for ranks x ranks CPUs.
    cpus_per_task: 1
    # Launch the ranks inside the allocation with srun; the job step sees no
    # SLURM_* variables, so a plain mpirun would not find the allocation.
    # `srun --mpi=list` shows what a cluster offers.
    mpi: ?repr(os.environ.get("CATHODE_DEM_MPI_LAUNCHER") or "srun --mpi=pmix")
