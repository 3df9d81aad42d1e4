"""Electrode properties: full dict, degenerate sections, resolution study, case table."""

import json

import numpy as np
import pytest
from cathode_dem.io import read_json, write_json
from cathode_dem.properties import electrode
from cathode_dem.section.filament import extract_section

CYL = {"origin": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, -1.0], "radius": 14e-6, "length": 50e-6}
#: Coarser and quicker than any preset; everything else as the preset sets it.
FAST = {
    "voxels_per_bc_diameter": 4.0,
    "monte_carlo_points": 100_000,
    "seed": 7,
    "resolution_study": None,
}


@pytest.fixture
def params(default_config) -> dict:
    """The parameters the properties rule passes (default preset), made quicker by FAST."""
    bc_diameter = default_config["materials"]["BC"]["diameter"]
    return dict(default_config["properties"], bc_diameter=bc_diameter) | FAST


def _packing(n, seed, cylinder=CYL):
    """Random overlapping AM/BC spheres with centres in the cylinder."""
    rng = np.random.default_rng(seed)
    rho = (cylinder["radius"] - 1e-6) * np.sqrt(rng.random(n))
    phi = 2 * np.pi * rng.random(n)
    x = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), -cylinder["length"] * rng.random(n)])
    types = rng.choice([1, 2], n, p=[0.06, 0.94])
    particles = {
        "ids": np.arange(n),
        "types": types,
        "x": x,
        "v": np.zeros((n, 3)),
        "radius": np.where(types == 1, 5e-6, 2.5e-6),
    }
    return extract_section(particles, cylinder, 0.0)


def test_properties_complete_and_json_ready(tmp_path, params):
    out = electrode.compute_properties(_packing(350, seed=1), CYL, params)
    for key in (
        "porosity",
        "porosity_percolating",
        "porosity_exact",
        "porosity_exact_stderr",
        "electrical_conductivity",
        "effective_diffusivity",
        "tortuosity_factor",
        "tortuosity_factor_percolating",
        "macmullin_number",
        "bc_coordination_number",
        "bc_coordination_distribution",
        "coordination_numbers",
        "voxel_size",
        "voxels_per_bc_diameter",
        "solver_tolerance",
        "solver_residual",
        "n_particles",
        "units",
    ):
        assert key in out, key
    assert 0 < out["porosity_percolating"] <= out["porosity"] < 1
    assert abs(out["porosity"] - out["porosity_exact"]) < 0.05
    assert out["tortuosity_factor"] >= 1
    assert out["macmullin_number"] == pytest.approx(1 / out["effective_diffusivity"])
    assert out["tortuosity_factor"] == pytest.approx(out["porosity"] * out["macmullin_number"])
    # above zero (the BC phase percolates), below the parallel (Wiener) bound of the phases
    phases = out["phase_fractions"]
    wiener = phases["AM"] * params["conductivity_am"] + phases["BC"] * params["conductivity_bc"]
    assert 0 < out["electrical_conductivity"] <= wiener
    assert max(out["solver_residual"].values()) <= out["solver_tolerance"]
    assert out["voxel_size"] == pytest.approx(
        params["bc_diameter"] / params["voxels_per_bc_diameter"]
    )
    assert out["n_particles"] == 350 and out["notes"] == []
    path = tmp_path / "C.json"
    write_json(path, out)
    assert json.loads(path.read_text())["porosity"] == out["porosity"]


def test_blocked_section_reports_null_tortuosity(tmp_path, params):
    section = _packing(0, seed=0)
    for key, value in {
        "ids": [0],
        "types": [1],
        "x": [[0.0, 0.0, -25e-6]],
        "v": [[0.0, 0.0, 0.0]],
        "radius": [20e-6],
    }.items():
        section[key] = np.asarray(value)
    out = electrode.compute_properties(section, CYL, params)
    assert out["effective_diffusivity"] == 0.0
    assert out["tortuosity_factor"] is None and out["macmullin_number"] is None
    assert out["porosity_percolating"] == 0.0
    assert any("no pore path" in note for note in out["notes"])
    assert any("coordination" in note for note in out["notes"])
    write_json(tmp_path / "D.json", out)
    assert read_json(tmp_path / "D.json")["tortuosity_factor"] is None


def test_empty_section_is_all_pore(params):
    out = electrode.compute_properties(_packing(0, seed=0), CYL, params)
    assert out["porosity"] == out["porosity_exact"] == 1.0
    assert out["tortuosity_factor"] == pytest.approx(1.0, rel=1e-8)
    assert out["electrical_conductivity"] == 0.0
    assert any("no solid path" in note for note in out["notes"])


def test_unknown_or_missing_parameter_is_rejected(params):
    with pytest.raises(KeyError, match="unknown \\['voxel_per_bc'\\]"):
        electrode.compute_properties(_packing(5, 0), CYL, {**params, "voxel_per_bc": 3})
    without_seed = {k: v for k, v in params.items() if k != "seed"}
    with pytest.raises(KeyError, match="missing \\['seed'\\]"):
        electrode.compute_properties(_packing(5, 0), CYL, without_seed)


def test_richardson_recovers_a_known_limit():
    res = [4.0, 8.0, 16.0]
    fit = electrode.richardson_extrapolate(res, [2 + 3 / n**1.5 for n in res])
    assert fit["value"] == pytest.approx(2.0, rel=1e-9)
    assert fit["order"] == pytest.approx(1.5, rel=1e-6)
    assert fit["order_source"].startswith("estimated")
    two = electrode.richardson_extrapolate([5.0, 10.0], [2 + 1 / 5, 2 + 1 / 10])
    assert two["value"] == pytest.approx(2.0) and two["order_source"] == "assumed"
    study = {"voxels_per_bc_diameter": res, "relative_error": fit["relative_error"]}
    assert electrode.coarsest_resolution(study, 0.05) == 16.0  # errors 0.19, 0.066, 0.023
    assert electrode.coarsest_resolution(study, 0.07) == 8.0
    assert electrode.coarsest_resolution(study, 1e-6) is None


def test_resolution_study_converges(params):
    cyl = dict(CYL, radius=10e-6, length=30e-6)
    packing = _packing(100, seed=3, cylinder=cyl)
    study = electrode.resolution_study(
        packing, cyl, [3, 6, 12], params["bc_diameter"], params["solver_tolerance"]
    )
    tau = study["tortuosity_factor"]
    assert abs(tau[2] - tau[1]) < abs(tau[1] - tau[0])
    errors = study["relative_error"]
    assert errors[2] < errors[1] < errors[0]
    assert study["tortuosity_factor_extrapolated"] >= 1.0


def test_properties_table(tmp_path, params):
    a = electrode.compute_properties(_packing(350, seed=1), CYL, params)
    b = dict(a, tortuosity_factor=None)
    write_json(tmp_path / "A.json", a)
    write_json(tmp_path / "B.json", b)
    tsv = tmp_path / "properties.tsv"
    electrode.write_properties_table([tmp_path / "A.json", tmp_path / "B.json"], ["A", "B"], tsv)
    header, row_a, row_b = (line.split("\t") for line in tsv.read_text().splitlines())
    assert header[0] == "case" and header[1:] == list(electrode.TABLE_KEYS)
    col = header.index("tortuosity_factor")
    assert float(row_a[col]) == a["tortuosity_factor"] and row_b[col] == ""
    assert row_b[0] == "B"
