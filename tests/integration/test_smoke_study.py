"""The whole smoke DAG runs end to end on real LIGGGHTS; every output exists and is sane."""

import json
import math

import h5py
import pandas as pd
import pytest
from cathode_dem import verdicts
from cathode_dem.simulate import snapshots
from cathode_dem.vocabulary import FIGURE_NAMES

from tests.integration.conftest import snakemake

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]
CASES = ["A", "B", "C", "D", "E"]


def _finite_numbers(obj):
    if isinstance(obj, dict):
        for v in obj.values():
            yield from _finite_numbers(v)
    elif isinstance(obj, list):
        for v in obj:
            yield from _finite_numbers(v)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield obj


def test_every_stage_wrote_its_outputs(smoke_study):
    res = smoke_study / "results" / "smoke"
    geometry = json.loads((res / "geometry" / "geometry.json").read_text())
    for mesh in geometry["meshes"].values():
        assert (res / "geometry" / mesh).stat().st_size > 0
    assert pd.read_csv(res / "cases.tsv", sep="\t")["case"].tolist() == CASES
    for case in CASES:
        for path in (
            f"sim/{case}/run.json",
            f"sim/{case}/snapshots.h5",
            f"sim/{case}/vtk/particles.pvd",
            f"section/{case}.h5",
            f"section/{case}.vtp",
            f"properties/{case}.json",
            f"structure/{case}.json",
        ):
            assert (res / path).stat().st_size > 0, path
    for fig in FIGURE_NAMES:
        for ext in ("pdf", "png"):
            assert (res / "figures" / f"{fig}.{ext}").stat().st_size > 1000, fig


@pytest.mark.parametrize("case", CASES)
def test_run_record_is_complete_and_physical(smoke_study, case):
    run = json.loads((smoke_study / f"results/smoke/sim/{case}/run.json").read_text())
    assert run["stop_reason"] in ("steady_state", "max_revolutions")
    p = run["particles"]
    assert p["fed"]["AM"] > 0 and p["fed"]["BC"] > 0
    assert p["inside"] > 0 and p["lost"] >= 0
    total_in = sum(p["fed"].values()) + sum(p["prefilled"].values())
    assert total_in == p["inside"] + sum(p["out"].values()) + p["lost"]
    assert 0 < run["fed_am_volume_fraction"] < 1
    assert run["time_step_over_rayleigh_time"] == pytest.approx(0.2)
    # LIGGGHTS's own check/timestep/gran agrees with the plan's Rayleigh time
    assert run["liggghts_timestep_check"]["dt_over_rayleigh_max"] == pytest.approx(0.2, rel=0.02)
    assert run["particle_steps_per_second"] > 0
    # predicted against measured, for the revolutions the run made
    cost = run["cost"]
    assert cost["measured"]["wall_time"] == pytest.approx(run["wall_time"])
    assert cost["measured"]["particles"] == max(s["atoms"] for s in run["series"])
    assert cost["revolutions"] == pytest.approx(run["screw_revolutions"])
    # the die's axial load per segment, and its stress over the die's projection
    area = run["die_projected_area"]
    assert 0 < area < 1e-6
    for s in run["series"]:
        assert math.isfinite(s["die_axial_force"])
        assert s["die_axial_stress"] == pytest.approx(s["die_axial_force"] / area)
    ratio = cost["measured_over_predicted"]["wall_time"]
    assert ratio == pytest.approx(cost["measured"]["wall_time"] / cost["predicted"]["wall_time"])
    assert run["reductions"]["stiffness_divisor"] == 1e6
    # the comparison check's verdict at this divisor, as recorded in the repository
    assert run["reductions"]["comparison_check"] == verdicts.for_divisor(verdicts.load(), 1e6)
    assert "LIGGGHTS" in run["software"]["liggghts"]
    for value in _finite_numbers(run):
        assert math.isfinite(value)


@pytest.mark.parametrize("case", CASES)
def test_snapshots_hold_the_particles(smoke_study, case):
    path = smoke_study / f"results/smoke/sim/{case}/snapshots.h5"
    assert snapshots.snapshot_count(path) >= 2
    final = snapshots.read_snapshot(path, -1)
    assert set(final["type"].tolist()) <= {1, 2}
    assert final["x"].shape == (len(final["id"]), 3)
    with h5py.File(path) as f:
        assert f.attrs["units"] == "SI"


@pytest.mark.parametrize("case", CASES)
def test_properties_are_bounded(smoke_study, case):
    props = json.loads((smoke_study / f"results/smoke/properties/{case}.json").read_text())
    assert 0 < props["porosity"] < 1
    assert 0 <= props["porosity_percolating"] <= props["porosity"]
    assert props["bc_coordination_number"] >= 0
    assert props["electrical_conductivity"] >= 0
    d = props["effective_diffusivity"]
    assert 0 <= d <= props["porosity"] + 1e-9  # D_eff/D0 cannot exceed the porosity
    if d > 0:
        assert props["tortuosity_factor"] >= 1 - 1e-6


def test_the_die_reports_the_paste_that_reaches_it(smoke_study):
    # the smoke preset's thin prefill plug hardly touches the die, but where paste reaches
    # it, LIGGGHTS's mesh/surface/stress on the die reports the push down
    forces = [
        s["die_axial_force"]
        for case in CASES
        for s in json.loads((smoke_study / f"results/smoke/sim/{case}/run.json").read_text())[
            "series"
        ]
    ]
    assert max(forces) > 0


def test_properties_table_lists_every_case(smoke_study):
    table = pd.read_csv(smoke_study / "results/smoke/properties.tsv", sep="\t")
    assert table["case"].tolist() == CASES


def test_rerun_is_a_no_op(smoke_study):
    proc = snakemake(smoke_study, "-n", "--cores", "2", "--configfile", "config/smoke.yaml")
    assert "Nothing to be done" in proc.stdout + proc.stderr
