"""The packed initial state: a lattice without overlaps, the case's layout, inside the walls."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cathode_dem.geometry.build import build_geometry
from cathode_dem.geometry.lab import load_lab_parameters
from cathode_dem.simulate import deck, initial_state, runplan
from cathode_dem.vocabulary import ATOM_TYPES
from scipy.spatial import cKDTree

from tests.conftest import ROOT


def _gaps(x: np.ndarray, r: np.ndarray) -> np.ndarray:
    pairs = cKDTree(x).query_pairs(2.0 * r.max() * 1.01, output_type="ndarray")
    return np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1) - r[pairs].sum(axis=1)


def test_fcc_sites_pack_at_the_asked_lattice_fraction_without_overlaps():
    rng = np.random.default_rng(1)
    lo, hi = np.zeros(3), np.full(3, 1e-4)
    for d, fraction in ((1e-5, 0.5), (5e-6, initial_state.MAX_LATTICE_FRACTION)):
        x = initial_state.fcc_sites(lo, hi, d, fraction, rng)
        assert ((x > lo - d) & (x < hi + d)).all()
        assert cKDTree(x).query(x, k=2)[0][:, 1].min() > d  # no two spheres overlap
        # away from the box's faces the spheres fill the lattice fraction
        core = (np.abs(x - 5e-5) < 3e-5).all(axis=1)
        filled = core.sum() * math.pi / 6 * d**3 / (6e-5) ** 3
        assert filled == pytest.approx(fraction, rel=0.05)
    with pytest.raises(ValueError, match="lattice solid fraction"):
        initial_state.fcc_sites(lo, hi, 1e-5, 0.7, rng)


def test_layouts_put_the_powders_where_the_case_feeds_them():
    rng = np.random.default_rng(2)
    points = rng.uniform(-1e-4, 1e-4, (20000, 3))
    key = rng.random(len(points))
    side = {"feeding": "side_by_side", "am_side_x": -5e-5}
    am = initial_state.am_region(points, side, key, 2e-5)
    assert (points[am, 0] < -2e-5).all() and (points[~am, 0] >= -2e-5).all()
    premix = initial_state.am_region(points, {"feeding": "premix"}, key, 0.35)
    assert np.mean(premix) == pytest.approx(0.35, abs=0.02)
    assert not initial_state.am_region(points, {"feeding": "premix"}, np.ones(9), 0.35).any()
    bands = {"feeding": "sequential", "band_period": 5e-5, "bc_share": 0.7, "z_reference": 0.0}
    seq = initial_state.am_region(points, bands, key, 0.0)
    phase = np.mod(points[:, 2] / 5e-5, 1.0)
    assert not seq[phase < 0.69].any() and seq[phase > 0.71].all()
    with pytest.raises(ValueError, match="no packed layout"):
        initial_state.am_region(points, {"feeding": "other"}, key, 0.0)


@pytest.fixture(scope="module")
def smoke_extruder(tmp_path_factory) -> tuple[dict, object]:
    """The smoke preset's extruder meshes (real STL files)."""
    from tests.conftest import load_config

    cfg = load_config("smoke.yaml")
    g = cfg["geometry"]
    out = tmp_path_factory.mktemp("geometry")
    lab = load_lab_parameters(ROOT / g["lab_parameters"])
    geo = build_geometry(
        lab,
        g["outlet_diameter"],
        g["keep_length_fraction"],
        g["filament_length_diameters"],
        g.get("resolution") or {},
        g["min_clearance"],
        out,
        clearance_angle_step_deg=60.0,
    )
    return geo, out, cfg


def test_packed_state_lies_inside_barrel_and_die_and_outside_the_screws(smoke_extruder, tmp_path):
    import pyvista as pv

    geo, mesh_dir, cfg = smoke_extruder
    cfg["feed"]["prefill"] = {"region": "extruder", "volume_fraction": 0.55}
    case = {"case": "C", "feeding": "side_by_side", "cohesion": "low", "rpm": 500.0}
    plan = runplan.build_plan(cfg, case, geo)
    assert plan["reductions"]["initial_state"]["region"] == "extruder"
    free = geo["volumes"]["free_volume"]
    state = initial_state.packed_state(mesh_dir, plan["prefill"], plan["materials"], free, 3)
    again = initial_state.packed_state(mesh_dir, plan["prefill"], plan["materials"], free, 3)
    assert np.array_equal(state["x"], again["x"])  # same seed, same state
    x, r = state["x"], state["radius"]
    assert _gaps(x, r).min() > 0.0
    for names, sign in ((initial_state.BOUNDING_MESHES, 1), (initial_state.SCREW_MESHES, 1)):
        surface = pv.merge([pv.read(str(mesh_dir / f"{n}.stl")) for n in names])
        dist = pv.PolyData(x).compute_implicit_distance(surface)["implicit_distance"]
        assert (sign * dist > r).all()
    z = x[:, 2]
    assert z.min() >= geo["scaled"]["z_outlet"] and z.max() <= geo["scaled"]["z_throat_bottom"]
    packed = initial_state.summary(state, free)
    # the lattice is made denser until the free volume holds the asked fraction, or it
    # reaches its densest; the AM side takes the formulation's share of the solid
    assert packed["solid_fraction"] >= 0.99 * 0.55 or (
        packed["lattice_solid_fraction"] == initial_state.MAX_LATTICE_FRACTION
    )
    assert packed["solid_fraction"] > 0.45
    assert packed["am_volume_fraction"] == pytest.approx(
        plan["formulation"]["am_volume_fraction"], abs=0.01
    )
    # AM on its inlet's side only
    am = state["type"] == ATOM_TYPES["AM"]
    assert (np.sign(x[am, 0]) == np.sign(plan["prefill"]["layout"]["am_side_x"])).all()
    # the data file LIGGGHTS reads: header counts, then one row per particle
    path = tmp_path / "state.data"
    initial_state.write_data_file(path, state, plan["box"], "test")
    lines = path.read_text().splitlines()
    assert f"{len(x)} atoms" in lines and "3 atom types" in lines
    row = lines[lines.index("Atoms") + 2].split()
    assert len(row) == 7 and float(row[3]) in (3510.0, plan["materials"]["density"]["BC"])
    assert all(len(line.split()) == 7 for line in lines[lines.index("Atoms") + 2 :])
    text = deck.render_deck(plan)
    assert f"read_data {deck.INITIAL_STATE_FILE}" in text and "create_box" not in text
    assert "insert/pack" not in text and "n_pre_am equal (step>0)*${n_read_am}" in text
