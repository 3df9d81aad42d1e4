"""A case that starts from the packed extruder runs in real LIGGGHTS and keeps its particles."""

import json

import pytest

from tests.integration.conftest import TARGET, copy_workflow, snakemake

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]

#: The smoke preset, started packed, for two short segments.
OVERLAY = """\
feed:
  prefill: {region: extruder, volume_fraction: 0.5}
simulation: {segment_revolutions: 0.005, max_revolutions: 0.01}
steady_state: {window_segments: 2}
"""


def test_packed_start_is_read_by_liggghts_and_counted(tmp_path):
    repo = copy_workflow(tmp_path)
    (repo / "packed.yaml").write_text(OVERLAY)
    snakemake(
        repo, "--cores", "1", "--configfile", "config/smoke.yaml", "packed.yaml", "--", TARGET
    )
    run = json.loads((repo / TARGET).read_text())
    start = run["reductions"]["initial_state"]
    assert start["region"] == "extruder" and start["layout"] == "side_by_side"
    packed = start["particles"]
    # every packed particle is counted as prefilled, and none is lost through a wall
    assert run["particles"]["prefilled"] == packed
    assert packed["AM"] > 500 and packed["BC"] > 10 * packed["AM"]
    assert run["particles"]["lost"] == 0
    # the first segment starts filled as packed: the fill is the packing's solid fraction
    assert run["series"][0]["fill_fraction"] == pytest.approx(start["solid_fraction"], abs=0.02)
    log = (repo / "results/smoke/logs/simulate/C.log").read_text()
    assert "initial state:" in log and "side_by_side layout" in log
