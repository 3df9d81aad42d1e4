"""bench/paper_throughput.py: the paper's physics on a run's plan, and the log figures."""

from __future__ import annotations

import sys

import pytest
from cathode_dem.budget import dimension_model
from cathode_dem.simulate import runplan
from cathode_dem.simulate.deck import deck_number
from cathode_dem.startup import validate

from tests.conftest import ROOT, load_config

sys.path.insert(0, str(ROOT / "bench"))

import paper_throughput  # noqa: E402

LOG = """  219813 atoms
Memory usage per processor = 117.3 Mbytes
Loop time of 120.5 on 2 procs for 2508 steps with 219790 atoms
Neighbor list builds = 3
Ave neighs/atom = 9.25
"""


@pytest.fixture(scope="module")
def screws30_plan() -> dict:
    overlay = ROOT / "bench/overlays/screws30.yaml"
    config = load_config(overlay)
    case = next(c for c in validate(config) if c["case"] == "C")
    return runplan.build_plan(config, case, dimension_model(config, ROOT))


def test_the_paper_physics_keep_the_run_but_its_moduli_step_and_feed_cadence(screws30_plan):
    plan = screws30_plan
    paper = paper_throughput.paper_physics(plan)
    assert paper["dt"] < plan["dt"] / 50  # moduli / 1000 without the contrast cap
    assert (
        paper["materials"]["youngs_modulus"]["BC"]
        == 1000 * plan["materials"]["youngs_modulus"]["BC"]
    )
    for ptype, feed in paper["feed"].items():
        simulated = feed["insert_every"] * paper["dt"]
        assert simulated == pytest.approx(plan["feed"][ptype]["insert_every"] * plan["dt"], 1e-3)
    deck = paper_throughput.variant_deck(plan, paper, 2)
    assert "processors 1 1 2" in deck and f"timestep {deck_number(paper['dt'])}\n" in deck
    assert "write_restart" not in deck and "write_dump" not in deck
    assert deck.count("\n") > 50  # every fix of the run's deck is still there


def test_log_figures():
    figures = paper_throughput.log_figures(LOG)
    assert figures == {
        "loop": 120.5,
        "steps": 2508,
        "atoms_end": 219790,
        "atoms_start": 219813,
        "builds": 3,
        "neighbours_per_atom": 9.25,
        "memory_mb": 117.3,
    }
