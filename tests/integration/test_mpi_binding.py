"""The local MPI launcher leaves its ranks free to run on every core.

Open MPI binds the rank of a ``mpirun -n 1`` to core 0, so ``snakemake --cores 2``
would run its two cases on one core while the other idled. The default profile's
launcher must not: a rank it starts may run wherever the test process may.
"""

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.integration


def profile_launcher() -> list[str]:
    """The ``simulate`` rule's MPI launcher in the default workflow profile."""
    profile = yaml.safe_load((ROOT / "profiles/default/config.yaml").read_text())
    # the profile quotes it as a Python string literal (Snakemake evaluates resources)
    return shlex.split(yaml.safe_load(profile["set-resources"]["simulate"]["mpi"]))


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="mpirun is not installed")
def test_launcher_does_not_pin_a_single_rank() -> None:
    cores = sorted(os.sched_getaffinity(0))
    if len(cores) < 2:
        pytest.skip("one core: nothing to pin away")
    probe = "import os; print(sorted(os.sched_getaffinity(0)))"
    env = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    res = subprocess.run(
        [*profile_launcher(), "-n", "1", sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip().splitlines()[-1] == str(cores)
