# Local runs (laptop, workstation, CI). Snakemake applies this file to every
# run of the workflow as its default workflow profile, so plain `snakemake`
# uses it; `--workflow-profile profiles/slurm` replaces it on a cluster, and
# `--workflow-profile none` switches it off. Anything here can be overridden on
# the command line, e.g. `--cores 8`.

# Two cores by default. The MPI rule `simulate` asks for `threads` equal to its
# MPI ranks, so `--cores N` never starts more ranks than N.
cores: 2
# Show every shell command (MPI launch lines included) as it runs.
printshellcmds: true
# Print the log of a failed job, so a LIGGGHTS abort is visible in the terminal.
show-failed-logs: true
# After Ctrl-C or a crash, redo what was left half-written instead of stopping
# with "incomplete files"; simulations resume from their own restart files.
rerun-incomplete: true
# Stop at the first failure: locally a failure is a bug or a bad config, not a
# cluster hiccup, and nothing is gained by carrying on.
keep-going: false
retries: 0

set-resources:
  simulate:
    # Local MPI launcher for `{resources.mpi} -n {resources.tasks} liggghts ...`.
    # --allow-run-as-root: containers and CI run as root; harmless otherwise.
    # --oversubscribe: machines that report fewer slots than `tasks`.
    # --bind-to none: Open MPI binds the rank of every `mpirun -n 1` to core 0, so
    # two cases run side by side would share one core while the other idles
    # (measured: both ranks' affinity list was "0"); unbound, the kernel spreads them.
    mpi: "'mpirun --allow-run-as-root --oversubscribe --bind-to none'"
