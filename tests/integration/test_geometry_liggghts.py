"""LIGGGHTS itself loads every extruder mesh and turns both screws through one revolution."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from cathode_dem.geometry.build import build_geometry
from cathode_dem.geometry.lab import load_lab_parameters
from cathode_dem.geometry.meshcheck import rotate

from tests.conftest import load_config, read_stl

ROOT = Path(__file__).resolve().parents[2]
PAIR = "model hertz tangential history cohesion sjkr rolling_friction cdt"
STEPS_PER_REV = 360


def _deck(geo: dict, period: float) -> str:
    box = " ".join(f"{v:.10e}" for v in geo["box"])
    meshes = sorted(geo["meshes"])
    lines = [
        "atom_style granular",
        "atom_modify map array sort 0 0.0",
        "boundary f f f",
        "newton off",
        "communicate single vel yes",
        "units si",
        f"region domain block {box} units box",
        "create_box 2 domain",
        "neighbor 2e-6 bin",
        "neigh_modify delay 0",
        # type 1 particles (none inserted), type 2 walls
        "fix m1 all property/global youngsModulus peratomtype 1e8 1e8",
        "fix m2 all property/global poissonsRatio peratomtype 0.3 0.3",
        "fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5",
        "fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5",
        "fix m5 all property/global coefficientRollingFriction peratomtypepair 2 0.1 0.1 0.1 0.1",
        "fix m6 all property/global cohesionEnergyDensity peratomtypepair 2 1e3 1e3 1e3 1e3",
        f"pair_style gran {PAIR}",
        "pair_coeff * *",
        f"timestep {period / STEPS_PER_REV:.10e}",
        "fix gravity all gravity 9.81 vector 0.0 0.0 -1.0",
    ]
    lines += [f"fix {n} all mesh/surface file {geo['meshes'][n]} type 2" for n in meshes]
    lines.append(
        f"fix walls all wall/gran {PAIR} mesh n_meshes {len(meshes)} meshes {' '.join(meshes)}"
    )
    lines.append(f"fix outlet all mesh/surface/planar file {geo['outlet_face']} type 2")
    for name, s in geo["screws"].items():
        origin = " ".join(f"{v:.10e}" for v in s["origin"])
        axis = " ".join(f"{v * s['sense']:.10e}" for v in s["axis"])
        lines.append(
            f"fix rot_{name} all move/mesh mesh {name} rotate origin {origin} axis {axis} "
            f"period {period:.10e}"
        )
    lines += [
        "fix integrate all nve/sphere",
        "thermo 90",
        f"dump quarter all mesh/stl {STEPS_PER_REV // 4} quarter_*.stl screw_left screw_right",
        f"run {STEPS_PER_REV}",
    ]
    return "\n".join(lines) + "\n"


@pytest.mark.liggghts
@pytest.mark.parametrize("keep_length_fraction", [0.25, "default preset"])
def test_liggghts_loads_meshes_and_turns_screws(tmp_path: Path, keep_length_fraction) -> None:
    """Also on the default preset's short screws, whose top cones stand in the throat."""
    if shutil.which("liggghts") is None:
        pytest.skip("LIGGGHTS not installed")
    if keep_length_fraction == "default preset":
        keep_length_fraction = load_config()["geometry"]["keep_length_fraction"]
    geo = build_geometry(
        load_lab_parameters(ROOT / "resources" / "extruder_lab.yaml"),
        60e-6,
        keep_length_fraction,
        3.0,
        {},
        2e-6,
        tmp_path,
        clearance_angle_step_deg=30.0,
    )
    assert geo["scaled"]["z_screw_top"] > geo["scaled"]["z_throat_bottom"]
    period = 60.0 / 500.0  # one revolution at 500 rpm
    (tmp_path / "in.test").write_text(_deck(geo, period))
    env = os.environ | {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    proc = subprocess.run(
        ["liggghts", "-in", "in.test", "-log", "log.liggghts"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = (tmp_path / "log.liggghts").read_text() if (tmp_path / "log.liggghts").exists() else ""
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "ERROR" not in proc.stdout + log
    assert "Loop time of" in log
    # after a quarter revolution LIGGGHTS' screws sit where "sense" (right-hand rule) says
    dumped = tmp_path / f"quarter_{STEPS_PER_REV // 4}.stl"
    assert dumped.exists(), "no mesh dump after a quarter revolution"
    theirs = read_stl(dumped).vertices
    for name, s in geo["screws"].items():
        ours = read_stl(tmp_path / s["mesh"]).vertices[::10]
        for sense, close in ((s["sense"], True), (-s["sense"], False)):
            turned = rotate(ours, np.array(s["origin"]), np.array(s["axis"]), sense * math.pi / 2)
            gap = np.linalg.norm(theirs[None] - turned[:, None], axis=2).min(axis=1).max()
            assert (gap < 1e-7) == close, (name, sense, gap)
