"""bench/die_curve.py: the extruder's die as an equivalent cone, and the curve on real LIGGGHTS."""

from __future__ import annotations

import importlib.util
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cathode_dem.config import load_overlays, preset_configs
from cathode_dem.geometry.build import build_geometry
from cathode_dem.geometry.lab import load_lab_parameters
from cathode_dem.simulate.materials import config_formulation

from tests.conftest import load_config, read_stl

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))  # die_curve imports the benchmarks' common module
SPEC = importlib.util.spec_from_file_location("die_curve", ROOT / "bench" / "die_curve.py")
die_curve = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(die_curve)


@pytest.mark.parametrize(
    ("overlay", "am_volume_fraction"), [("am_rich", 0.937), ("bc_rich", 0.015)]
)
def test_plug_overlays_make_the_measured_compositions(
    overlay: str, am_volume_fraction: float
) -> None:
    """bench/overlays: the plugs of docs/model.md, with nothing else of the presets changed."""
    merged = load_overlays([ROOT / "bench" / "overlays" / f"{overlay}_plug.yaml"])
    plain, changed = preset_configs(ROOT), preset_configs(ROOT, merged)
    for preset, config in changed.items():
        formulation = config_formulation(config)
        assert formulation.am_volume_fraction == pytest.approx(am_volume_fraction, abs=5e-4)
        fractions = [c["mass_fraction"] for c in config["formulation"]["components"].values()]
        assert sum(fractions) == pytest.approx(1.0)
        assert {k: v for k, v in config.items() if k != "formulation"} == {
            k: v for k, v in plain[preset].items() if k != "formulation"
        }


def test_extruder_die_has_the_die_meshs_entry_area_length_and_outlet(tmp_path: Path) -> None:
    config = load_config()
    geo = config["geometry"]
    build_geometry(
        load_lab_parameters(ROOT / geo["lab_parameters"]),
        geo["outlet_diameter"],
        geo["keep_length_fraction"],
        geo["filament_length_diameters"],
        geo["resolution"],
        geo["min_clearance"],
        tmp_path,
        clearance_angle_step_deg=30.0,
    )
    vertices = read_stl(tmp_path / "die.stl").vertices
    top = vertices[np.isclose(vertices[:, 2], vertices[:, 2].max())]
    ring = top[np.argsort(np.arctan2(top[:, 1], top[:, 0]))]
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    die = die_curve.extruder_die(config, ROOT)
    # the mesh's outlet is a polygon inscribed in the outlet circle: a little less area
    assert math.pi * die.r_barrel**2 == pytest.approx(area, rel=2e-3)
    assert die.cone_height == pytest.approx(vertices[:, 2].max(), rel=1e-9)
    assert die.outlet_diameter == geo["outlet_diameter"]
    # two lobes of the barrel where the screws end: the section is wider than one
    scaled = json.loads((tmp_path / "geometry.json").read_text())["scaled"]
    assert scaled["barrel_diameter_tip"] < die.barrel_diameter < 2 * scaled["barrel_diameter_tip"]


def test_die_flow_tells_what_left_from_what_is_above() -> None:
    """Two AM and six BC spheres above the exit; per frame one BC and then one AM drop
    below it: the volume that left is the spheres that crossed, whatever their density."""
    r_am, r_bc, dt = 2e-6, 1e-6, 1e-7
    radius = np.array([r_am, r_am, *[r_bc] * 6])
    types = np.array([1, 1, *[2] * 6])
    frames = []
    for k in range(5):
        z = np.full(8, 1e-5)
        z[2 : 2 + k] = -1e-5  # k BC below the exit by frame k
        z[: k // 4] = -1e-5  # and one AM from frame 4
        x = np.zeros((8, 3))
        x[:, 2] = z
        frames.append({"x": x, "radius": radius, "type": types, "step": 100 * k})
    flow = die_curve.die_mass_flow(frames, {"AM": 4000.0, "BC": 1000.0}, dt)
    v_am, v_bc = r_am**3, r_bc**3
    assert flow["am_volume_fraction_above"] == pytest.approx(2 * v_am / (2 * v_am + 6 * v_bc))
    # least squares over the frames: AM volume falls by v_am over 4 frames, BC by 4 v_bc
    assert flow["am_volume_fraction"] == pytest.approx(
        np.polyfit(range(5), [0, 0, 0, 0, v_am], 1)[0]
        / np.polyfit(range(5), [k * v_bc + (k == 4) * v_am for k in range(5)], 1)[0]
    )
    assert flow["value"] > 0


@pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs LIGGGHTS")
def test_the_die_passes_less_when_pushed_slower(tmp_path: Path) -> None:
    out = tmp_path / "curve.json"
    cmd = [
        sys.executable,
        str(ROOT / "bench" / "die_curve.py"),
        "--protocol",
        "test",
        "--speed",
        "1",
        "--speed",
        "0.5",
        "--speed",
        "1e-3",
        "--max-steps",
        "2e4",
        "--out",
        str(out),
        "--workdir",
        str(tmp_path / "work"),
    ]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "| stiffness divisor |" in proc.stdout
    result = json.loads(out.read_text())
    assert result["complete"] is True
    fast, slow, skipped = result["points"]
    assert "--max-steps" in skipped["skipped"]
    for point in (fast, slow):
        assert point["die_mass_flow"]["frames"] >= 5
        assert point["die_mass_flow"]["value"] > 0
        assert point["piston_pressure"] > 0
        assert point["cone_stress"] > 0
        assert 0.0 <= point["die_mass_flow"]["am_volume_fraction_above"] <= 1.0
    # the piston displaces half the volume per second: the die cannot pass as much
    assert slow["die_mass_flow"]["value"] < 0.8 * fast["die_mass_flow"]["value"]
