#!/usr/bin/env bash
# Set up if needed, then run the test suite (unit, real LIGGGHTS, smoke DAG, real SLURM)
# and the static checks. Extra arguments go to pytest, e.g. ./run-tests.sh -m "not cluster".
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
bash envs/setup.sh
.venv/bin/ruff check .
.venv/bin/snakefmt --check Snakefile rules
.venv/bin/snakemake --lint --cores 1
exec .venv/bin/python -m pytest "$@"
