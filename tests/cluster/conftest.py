"""Fixture: a real single-node SLURM on localhost for the whole test session."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from slurm_cluster import SlurmCluster, SlurmUnavailableError  # noqa: E402


@pytest.fixture(scope="session")
def slurm_cluster():
    """Install (if needed) and start munge, slurmctld and slurmd; stop them afterwards.

    Skips with the reason when SLURM cannot be installed or started here; on CI
    (``CI=true``) that is a failure instead, so the cluster test never silently
    disappears from CI.
    """
    cluster = SlurmCluster()
    try:
        cluster.start()
    except SlurmUnavailableError as err:
        msg = f"single-node SLURM unavailable: {err}"
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(msg + f"\n{cluster.logs()}")
        pytest.skip(msg)
    try:
        yield cluster
    finally:
        cluster.stop()
