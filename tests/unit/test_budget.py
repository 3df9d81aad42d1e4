"""Each case's predicted cost and overlaps are checked against stated ceilings before any job."""

from __future__ import annotations

import copy
import re
import shutil
import subprocess

import pytest
from cathode_dem import config as config_mod
from cathode_dem.config import ConfigError, deep_merge
from cathode_dem.simulate import runplan
from cathode_dem.startup import validate

from tests.conftest import ROOT, load_config

SNAKEMAKE = shutil.which("snakemake", path=str(ROOT / ".venv" / "bin")) or "snakemake"


def _check(cfg: dict) -> list[dict]:
    from cathode_dem import budget

    return budget.check(cfg, validate(cfg))


def _dry_run(*configfiles: str, timeout: int = 120) -> subprocess.CompletedProcess:
    """``snakemake -n`` in the repository, with these config files after the default."""
    extra = ["--configfile", *configfiles] if configfiles else []
    return subprocess.run(
        [SNAKEMAKE, "-n", "--cores", "1", *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def test_presets_pass_their_ceilings():
    for name, cfg in config_mod.preset_configs(ROOT).items():
        predictions = _check(cfg)
        assert [p["case"] for p in predictions] == ["A", "B", "C", "D", "E"], name


def test_paper_preset_needs_the_cluster_ceilings():
    paper = config_mod.preset_configs(ROOT)["paper"]
    assert paper["limits"]["machine"] == "cluster"
    with pytest.raises(ConfigError) as info:
        _check(deep_merge(paper, {"limits": {"machine": "laptop"}}))
    message = str(info.value)
    assert "limits.laptop." in message and "limits.machine" in message, message


def test_dimension_model_matches_the_geometry_job(tmp_path, default_config):
    """The start-up model of the extruder is what rule geometry writes, less the mesh checks."""
    from cathode_dem import budget
    from cathode_dem.geometry import build, lab

    g = default_config["geometry"]
    built = build.build_geometry(
        lab=lab.load_lab_parameters(ROOT / g["lab_parameters"]),
        outlet_diameter=g["outlet_diameter"],
        keep_length_fraction=g["keep_length_fraction"],
        filament_length_diameters=g["filament_length_diameters"],
        resolution=g.get("resolution", {}),
        min_clearance=g["min_clearance"],
        outdir=tmp_path,
    )
    model = budget.dimension_model(default_config)
    checks = ("mesh_quality", "min_clearance_found", "checks")
    assert model == {k: v for k, v in built.items() if k not in checks}
    case = validate(default_config)[2]
    plan_model = runplan.build_plan(default_config, case, model)
    assert plan_model == runplan.build_plan(default_config, case, built)


def _sweep_rpm(value):
    return {"sweeps": [{"base": "C", "parameter": "rpm", "values": [value]}]}


REFUSED = {
    "rpm so low the run never ends": (_sweep_rpm(0.01), ["case C_rpm0p01", "rpm = 0.01", "steps"]),
    "far too many revolutions": (
        {"simulation": {"max_revolutions": 1000.0}},
        ["simulation.max_revolutions = 1000.0", "particle-steps", "limits.laptop.particle_steps"],
    ),
    "stiffness divisor makes overlaps absurd": (
        {"reductions": {"stiffness_divisor": 1.0e10}},
        [
            "reductions.stiffness_divisor = 10000000000.0",
            "overlap",
            "limits.max_overlap_over_radius",
        ],
    ),
    "a crammer that presses contacts deep into each other": (
        {"feed": {"crammer_pressure_over_strength": 1000.0}},
        [
            "feed.crammer_pressure_over_strength = 1000.0",
            "crammer overlap",
            "limits.max_overlap_over_radius",
        ],
    ),
    "a crammer at the high set's own strength": (
        {"feed": {"crammer_pressure_over_strength": 100.0, "crammer_strength_of": None}},
        [
            "feed.crammer_strength_of = null",
            "case D",
            "crammer overlap",
            "limits.max_overlap_over_radius",
        ],
    ),
    "density factor makes the time step absurd": (
        {"reductions": {"density_factor": 1.0e6}},
        ["reductions.density_factor = 1000000.0", "limits."],
    ),
    "monte carlo points": (
        {"properties": {"monte_carlo_points": 1.0e12}},
        ["properties.monte_carlo_points = 1000000000000.0", "limits.laptop.monte_carlo_points"],
    ),
    "voxels per BC diameter": (
        {"properties": {"voxels_per_bc_diameter": 64}},
        ["properties.voxels_per_bc_diameter = 64", "voxels", "limits.laptop."],
    ),
    "too many particles": (
        {"materials": {"AM": {"diameter": 1.0e-6}, "BC": {"diameter": 0.5e-6}}},
        ["materials.AM.diameter = 1e-06", "particles", "limits.laptop."],
    ),
}


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_unaffordable_or_absurd_case_is_refused(name, default_config):
    overlay, expected = REFUSED[name]
    with pytest.raises(ConfigError) as info:
        _check(deep_merge(default_config, overlay))
    message = str(info.value)
    assert "\n" not in message
    assert "predicted" in message, message
    for text in expected:
        assert text in message, message


def test_cluster_ceilings_still_refuse_the_absurd(default_config):
    cfg = deep_merge(
        default_config,
        {"limits": {"machine": "cluster"}, "properties": {"monte_carlo_points": 1.0e12}},
    )
    with pytest.raises(ConfigError, match="limits.cluster.monte_carlo_points"):
        _check(cfg)


def test_override_key_lifts_the_laptop_ceilings(default_config):
    cfg = deep_merge(default_config, {"simulation": {"max_revolutions": 40.0}})
    with pytest.raises(ConfigError):
        _check(cfg)
    cfg["limits"]["machine"] = "cluster"
    assert len(_check(cfg)) == 5


def test_prediction_lines_name_every_quantity(default_config):
    from cathode_dem import budget

    predictions = _check(copy.deepcopy(default_config))
    lines = [budget.describe(p) for p in predictions]
    for case, line in zip("ABCDE", lines, strict=True):
        assert line.startswith(f"case {case} ")
        for word in ("steps", "particles at fill", "particle-steps", "MB", "voxels", "overlap"):
            assert word in line, line
    # the default's case E: 50 rpm, ten times the steps of C for the same revolutions
    assert predictions[4]["steps"] == pytest.approx(10 * predictions[2]["steps"], rel=1e-3)
    # the flood feed's layer in the throat is counted: with the cut-plane feed, 1.0-1.3e4
    # particles measured above the cut plane in case C (docs/model.md), beside ~4.4e4 in
    # the modelled free volume
    parts = predictions[2]["particles_by_part"]
    assert 0.5e4 < parts["feed_layer"] < 2.0e4
    assert predictions[2]["particles"] == pytest.approx(sum(parts.values()))
    assert "feed layer" in lines[2]


def test_a_target_takes_its_longest_cases_first_onto_the_cores():
    from cathode_dem import budget

    hours = dict(zip("ABCDE", (1, 1, 1, 1, 10), strict=True))
    preds = [{"case": c, "hours": h, "mpi_ranks": 1} for c, h in hours.items()]
    assert budget.target_hours(preds, list("ABCD"), cores=2) == pytest.approx(2.0)
    assert budget.target_hours(preds, list("ABCDE"), cores=2) == pytest.approx(10.0)
    assert budget.target_hours(preds, list("AB"), cores=1) == pytest.approx(2.0)
    # a cluster run without --cores: every case at once
    assert budget.target_hours(preds, list("ABCDE"), cores=None) == pytest.approx(10.0)
    # a two-rank case takes both cores of a two-core machine for its hours
    preds[0]["mpi_ranks"] = 2
    assert budget.target_hours(preds, ["A", "B", "C"], cores=2) == pytest.approx(2.0)
    preds[0]["hours"] = 3.0
    assert budget.target_hours(preds, ["A", "B"], cores=2) == pytest.approx(4.0)


def test_a_target_wider_than_the_cores_is_reported_as_an_allocation():
    """The paper preset's 32-rank cases do not run on a 2-core machine: a target's time is
    every case at once on its own ranks, not their hours packed onto 2 cores."""
    from cathode_dem import budget
    from cathode_dem.cases.table import read_cases

    paper = load_config("paper.yaml")
    preds = budget.predict(paper, read_cases(ROOT / paper["cases"], paper))
    ranks = sum(p["mpi_ranks"] for p in preds)
    longest = max(p["hours"] for p in preds)
    text = budget.report(paper, preds, {"all": {"cases": [p["case"] for p in preds]}}, cores=2)
    line = text.splitlines()[-1]
    assert line.startswith("target all (A, B, C, D, E): ~"), line
    assert f"with every case at once on its own ranks ({ranks} ranks in all" in line
    assert f"~{budget._duration(longest)} of simulation" in line


def test_dry_run_prints_the_predicted_cost_of_every_case():
    proc = _dry_run()
    assert proc.returncode == 0, proc.stderr[-3000:]
    output = proc.stdout + proc.stderr
    for case in "ABCDE":
        assert any(
            line.startswith(f"case {case} ") and "particle-steps" in line
            for line in output.splitlines()
        ), output[-3000:]
    # each target's predicted total: rule all runs A-D, the target speed E
    assert "target all (A, B, C, D): ~" in output and "target speed (E): ~" in output


def test_properties_request_is_the_predicted_memory_with_a_margin_and_a_floor():
    from cathode_dem import budget

    assert budget.properties_request_mb(0.0) == budget.PROPERTIES_MIN_MB
    assert budget.properties_request_mb(4000.0) == 5000
    assert budget.properties_request_mb(4000.0, attempt=2) == 10000
    assert budget.properties_request_mb(4000.2) == 5001  # rounded up, never down


def test_dry_run_asks_each_properties_job_for_its_predicted_memory(default_config, tmp_path):
    """The dry run's properties jobs request what the budget predicts, not a fixed figure,
    and the start-up report names the inputs the contrast cap overrides."""
    from cathode_dem import budget

    # a finer voxel grid than the default's, so every request lies above the floor
    finer = {"properties": {"voxels_per_bc_diameter": 16}}
    overlay = tmp_path / "finer.yaml"
    overlay.write_text("properties:\n  voxels_per_bc_diameter: 16\n")
    predictions = {p["case"]: p for p in _check(deep_merge(default_config, finer))}
    proc = _dry_run("config/config.yaml", str(overlay))
    assert proc.returncode == 0, proc.stderr[-3000:]
    output = proc.stdout + proc.stderr
    requested = {}
    for block in output.split("rule properties:")[1:]:
        case = re.search(r"wildcards: case=(\w+)", block).group(1)
        requested[case] = int(re.search(r"resources: .*\bmem_mb=(\d+)", block).group(1))
    assert requested == {  # rule all's cases (E is the target speed's)
        case: budget.properties_request_mb(p["properties_memory_mb"])
        for case, p in predictions.items()
        if case != "E"
    }
    assert all(mb > budget.PROPERTIES_MIN_MB for mb in requested.values())  # above the floor
    for name in ("AM", "wall"):
        assert any(
            line.startswith("reductions.stiffness_contrast_cap replaces ")
            and f"materials.{name}.youngs_modulus" in line
            for line in output.splitlines()
        ), output[-3000:]


def test_snakemake_refuses_an_absurd_value_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("properties:\n  monte_carlo_points: 1.0e+12\n")
    proc = _dry_run(str(bad))
    output = proc.stdout + proc.stderr
    assert proc.returncode == 1, output
    assert "Traceback" not in output
    errors = [line for line in output.splitlines() if "error" in line.lower()]
    assert len(errors) == 1, output
    assert errors[0].startswith("Configuration error: case A (500 rpm): predicted"), errors
    assert "properties.monte_carlo_points" in errors[0]


def test_too_many_ranks_for_the_particles_are_warned_of_with_a_better_count():
    from cathode_dem import budget

    paper = config_mod.preset_configs(ROOT)["paper"]
    assert budget.rank_warnings(_check(paper)) == []  # 32 ranks for ~2.3e5 particles
    crowded = _check(deep_merge(paper, {"simulation": {"mpi_ranks": 512}}))
    lines = budget.rank_warnings(crowded)
    assert len(lines) == len(crowded)
    particles = crowded[0]["particles"]
    assert f"{int(particles // 1000)} ranks or fewer" in lines[0]
    assert "simulation.mpi_ranks = 512" in lines[0] and "fewer than 1000" in lines[0]


def test_dry_run_prints_the_rank_warning(tmp_path):
    overlay = tmp_path / "ranks.yaml"
    overlay.write_text("simulation:\n  mpi_ranks: 512\n")
    proc = _dry_run("config/paper.yaml", str(overlay), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Warning: case C: simulation.mpi_ranks = 512 leaves" in proc.stderr, proc.stderr[-3000:]


def test_the_rank_warning_names_the_key_that_set_the_ranks(default_config):
    from cathode_dem import budget

    overlay = {"simulation": {"speed_mpi_ranks": 512}, "limits": {"machine": "cluster"}}
    crowded = _check(deep_merge(default_config, overlay))
    lines = budget.rank_warnings(crowded)
    assert len(lines) == 1 and lines[0].startswith("case E: simulation.speed_mpi_ranks = 512")


def test_a_memory_refusal_names_the_key_that_set_the_cases_ranks(default_config):
    overlay = {"simulation": {"speed_mpi_ranks": 512}}
    with pytest.raises(ConfigError) as err:
        _check(deep_merge(default_config, overlay))
    message = str(err.value)
    assert message.startswith("case E (50 rpm): predicted") and "memory" in message, message
    assert "simulation.speed_mpi_ranks = 512" in message, message
    assert "simulation.mpi_ranks" not in message, message
