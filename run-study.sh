#!/usr/bin/env bash
# Set up if needed, then run the study: the default preset unless told otherwise.
# Extra arguments go to snakemake, e.g. ./run-study.sh --configfile config/smoke.yaml
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
bash envs/setup.sh
exec .venv/bin/snakemake --cores 2 "$@"
