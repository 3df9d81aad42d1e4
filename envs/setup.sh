#!/usr/bin/env bash
# Idempotent set-up of everything the pipeline needs on Debian 12:
# LIGGGHTS and Open MPI (Debian packages), the libraries offscreen rendering
# needs, and the project virtual environment .venv built from envs/requirements.lock.
# Re-running it does nothing when all is in place.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

DEBIAN_PACKAGES=(liggghts openmpi-bin libegl1 libegl-mesa0 libgl1 libglx-mesa0)
PYTHON=${PYTHON:-python3}

missing=()
for pkg in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

lock_hash=$(sha256sum envs/requirements.lock pyproject.toml | sha256sum | cut -d' ' -f1)
stamp=.venv/.setup-complete
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$lock_hash" ]; then
  echo "setup: building the Python environment .venv from envs/requirements.lock"
  [ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -r envs/requirements.lock
  .venv/bin/python -m pip install -q --no-deps -e .
  echo "$lock_hash" > "$stamp"
fi
