"""The invariance check (bench/invariance.py) in its quick mode, with the real LIGGGHTS.

Asserts the physics that must hold at any reduction (the paste reaches the filament
section, stays coherent at the study's reduction, finite metrics, small overlaps) and
that the comparison is computed from the two runs. Whether the default agrees with
the paper preset is what the check measures, so it is not asserted here.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from cathode_dem.config import load_overlays, preset_configs
from cathode_dem.invariance import (
    analysis,
    check,
    configuration,
    decks,
    meshes,
    report,
    segments,
)
from cathode_dem.io import read_json
from cathode_dem.simulate.materials import pair_map

from tests.conftest import ROOT

pytestmark = pytest.mark.liggghts
PRESETS = ("paper", "default")


@pytest.fixture(scope="module")
def quick(tmp_path_factory) -> tuple[dict, Path]:
    """One quick check (both reductions, ~1000 particles), run through the CLI."""
    if shutil.which("liggghts") is None:
        pytest.skip("LIGGGHTS not installed")
    tmp = tmp_path_factory.mktemp("invariance")
    out = tmp / "invariance.json"
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "invariance.py"),
            "--quick",
            "--out",
            str(out),
            "--workdir",
            str(tmp / "work"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-5000:]
    assert "| porosity, filament section |" in proc.stdout  # the Markdown table
    assert "[invariance] paper" in proc.stderr and "[invariance] default" in proc.stderr
    return read_json(out), tmp


def test_overlay_is_merged_into_both_presets(tmp_path) -> None:
    """``--overlay``: the YAML files, merged in order, reach both presets' simulated CED."""
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text(yaml.safe_dump({"cohesion": {"low": {"BC-BC": 1.0e4, "AM-BC": 2.0e4}}}))
    second.write_text(yaml.safe_dump({"cohesion": {"low": {"AM-BC": 9.0e3}}}))
    overlay = load_overlays([first, second])
    assert overlay == {"cohesion": {"low": {"BC-BC": 1.0e4, "AM-BC": 9.0e3}}}
    plain, merged = preset_configs(ROOT), preset_configs(ROOT, overlay)
    for preset in PRESETS:
        low = merged[preset]["cohesion"]["low"]
        assert low["BC-BC"] == 1.0e4 and low["AM-BC"] == 9.0e3
        assert low["BC-wall"] == plain[preset]["cohesion"]["low"]["BC-wall"]  # untouched keys
        assert merged[preset]["cohesion"]["high"] == plain[preset]["cohesion"]["high"]
        assert merged[preset]["reductions"] == plain[preset]["reductions"]  # presets kept apart
        settings = configuration.run_settings(merged[preset], "low", preset)
        ced = pair_map(settings["materials"]["cohesion_energy_density"])
        assert ced[("BC", "BC")] == pytest.approx(1.0e4 * settings["cohesion_scale"])
    assert merged["paper"]["reductions"]["stiffness_divisor"] == 1000
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="list.yaml: not a YAML mapping"):
        load_overlays([first, listed])


def test_meshes_pass_the_project_checks_and_the_deck_is_the_projects(tmp_path) -> None:
    config = preset_configs(ROOT)["default"]
    settings = configuration.run_settings(config, "low", "default")
    layout = {"box": [-1e-4, 1e-4, -1e-4, 1e-4, 8e-4, 1.2e-3], "meshes": ["barrel", "piston"]}
    (stroke,) = segments.plan_segments([("stroke", 10, -1e-3)], None)
    deck = decks.render_motion_deck(settings, layout, stroke, 5)
    assert (
        "pair_style gran model hertz tangential history cohesion sjkr rolling_friction cdt" in deck
    )
    # walls carry the configured cohesion only (BC-wall), scaled like every CED
    ced = pair_map(settings["materials"]["cohesion_energy_density"])
    scale = settings["cohesion_scale"]
    assert ced[("BC", "wall")] == pytest.approx(config["cohesion"]["low"]["BC-wall"] * scale)
    assert ced[("AM", "wall")] == ced[("wall", "wall")] == 0.0
    stats = meshes.write_meshes(
        meshes.die_meshes(configuration.QUICK.die, 60e-6, 58e-6, 0.5e-6, closed=False), tmp_path
    )
    assert set(stats) == {"barrel", "cone", "filament", "piston"}
    assert all((tmp_path / f"{name}.stl").read_text().startswith("solid") for name in stats)


def test_paste_reaches_the_filament_section(quick) -> None:
    result, _ = quick
    for preset in PRESETS:
        m = result["runs"][preset]["metrics"]
        lo, _ = m["section"]["axial_range"]
        assert m["extrusion_front_depth"] > lo, preset
        assert m["section_particles"] >= 30, preset
        assert m["counts"]["in_section"]["AM"] > 0 and m["counts"]["in_section"]["BC"] > 0


def test_plug_is_coherent_at_the_study_reduction(quick) -> None:
    result, _ = quick
    plug = result["plug"]
    assert plug["preset"] == "paper"
    assert plug["solid_fraction_barrel_cone"] > 0.5  # compacted towards 0.55
    # measured in the quick mode: 0.2 % (paper), 1 % (default); the study wants < 5 %
    crit = result["runs"]["paper"]["criteria"]
    assert crit["coherent"], crit
    assert crit["bc_without_contact"] < analysis.MAX_BC_WITHOUT_CONTACT


def test_metrics_are_finite_and_overlaps_small(quick) -> None:
    result, _ = quick
    for preset in PRESETS:
        run = result["runs"][preset]
        m = run["metrics"]
        assert 0.0 < m["porosity"] < 1.0, preset
        assert abs(m["porosity"] - m["porosity_centre_based"]) < 0.15, preset
        for key in ("bc_bc_coordination", "am_am_rdf_peak"):
            assert m[key] is not None and math.isfinite(m[key]) and m[key] > 0, (preset, key)
        for region in ("barrel_cone", "filament_section"):
            assert 0.0 < m["solid_fraction"][region] < 0.74, (preset, region)
        assert m["overlap"]["mean"] < 0.2, (preset, m["overlap"])
        assert m["overlap"]["contacts"] > m["counts"]["total"]["BC"], preset
        assert run["particles"]["start_total"] == sum(result["plug"]["inserted"].values())
        assert run["steps"] == run["schedule"]["relax_steps"] + run["schedule"]["drive_steps"]


def test_same_physical_protocol_at_both_reductions(quick) -> None:
    result, _ = quick
    runs = result["runs"]
    ratio = runs["default"]["dt"] / runs["paper"]["dt"]
    assert ratio > 10  # the default's reduction lengthens the step
    for key in ("drive_time", "travel"):
        a, b = runs["default"]["schedule"][key], runs["paper"]["schedule"][key]
        assert a == pytest.approx(b, rel=0.02), key
    assert runs["default"]["z_piston"]["start"] == runs["paper"]["z_piston"]["start"]
    assert result["piston_speed"]["rpm"] == 500
    assert result["reductions"]["paper"]["stiffness_divisor"] == 1000


def test_comparison_is_computed_from_the_two_runs(quick) -> None:
    result, tmp = quick
    comp = result["comparison"]
    assert set(comp["deciding"]) == set(check.DECIDING_METRICS)
    for key, entry in comp["deciding"].items():
        p = result["runs"]["paper"]["metrics"][key]
        d = result["runs"]["default"]["metrics"][key]
        assert entry["paper"] == p and entry["default"] == d
        assert entry["relative_difference"] == pytest.approx((d - p) / p)
        assert entry["agree"] == (abs(entry["relative_difference"]) <= check.TOLERANCE)
    assert comp["agree"] == all(e["agree"] for e in comp["deciding"].values())
    for preset in PRESETS:
        assert Path(comp["computed_from"][preset]).is_relative_to(tmp)
        assert (Path(comp["computed_from"][preset]) / "dumps" / "final.dump").exists()
    table = report.markdown_table(result)
    assert table.count("\n|") >= 3 + len(comp["informational"]) - 2
    assert np.isfinite(result["wall_time_s"])


def test_with_divisor_keeps_every_static_group_and_moves_inertia() -> None:
    """The sweep's candidate: only inertia against the static forces changes."""
    from cathode_dem.simulate import groups
    from cathode_dem.simulate import materials as mat

    default = preset_configs(ROOT)["default"]

    def bc_groups(config):
        sim = mat.config_materials(config, "low")
        return groups.pair_groups(sim, "BC", "BC", tip_speed=4e-3, feed_speed=0.02, shear_rate=1e2)

    base, swept = bc_groups(default), bc_groups(check.with_divisor(default, 1e4))
    for key in (
        "cohesion_number_ced_over_estar",
        "cohesive_overlap_over_radius",
        "bond_number_pull_off_over_weight",
        "gravity_overlap_rho_g_d_over_estar",
    ):
        assert swept[key] == pytest.approx(base[key], rel=1e-9), key
    ratio = default["reductions"]["stiffness_divisor"] / 1e4
    assert swept["inertial_stress_over_estar"] == pytest.approx(
        base["inertial_stress_over_estar"] / ratio, rel=1e-9
    )


def test_sweep_reuses_the_reference_and_refuses_a_stale_one(quick, tmp_path) -> None:
    """One divisor against the quick check: the paper run is reused, not re-run."""
    result, _ = quick
    sweep = check.run_sweep(ROOT, [3e5], result, tmp_path / "sweep", progress=lambda _: None)
    (point,) = sweep["points"]
    run = point["run"]
    assert run["settings"]["reductions"]["stiffness_divisor"] == 3e5
    assert sweep["paper"]["workdir"] == result["runs"]["paper"]["workdir"]
    assert point["comparison"]["computed_from"]["default"] == run["workdir"]
    assert run["metrics"]["section_particles"] > 0
    assert "| paper: D = 1000" in report.sweep_table(sweep)
    stale = json.loads(json.dumps(result))
    stale["runs"]["paper"]["settings"]["dt"] *= 2
    with pytest.raises(ValueError, match="other paper settings"):
        check.run_sweep(ROOT, [3e5], stale, tmp_path / "stale", progress=lambda _: None)
