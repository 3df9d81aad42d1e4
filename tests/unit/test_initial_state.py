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


def test_lattice_cells_pack_at_the_asked_solid_fraction_without_overlaps():
    rng = np.random.default_rng(1)
    lo, hi = np.zeros(3), np.full(3, 2e-4)
    centres, offsets, jitter = initial_state.lattice(lo, hi, 1e-5, 5e-6, 0.5, rng)
    spacing = 1e-5 * (math.pi / 3.0) ** (1 / 3)  # pi/6 over 0.5
    assert len(offsets) == 8 and jitter == pytest.approx(0.25 * (spacing - 1e-5))
    # one AM sphere per cell fills a cell at the asked fraction; so do its 8 BC spheres
    assert math.pi / 6 * 1e-15 / spacing**3 == pytest.approx(0.5)
    kinds = initial_state.cell_types(centres, {"feeding": "premix"}, 0.35, rng)
    am = centres[kinds == 1] + rng.uniform(-jitter, jitter, (int((kinds == 1).sum()), 3))
    bc = (centres[kinds == 2][:, None] + offsets[None]).reshape(-1, 3)
    bc += rng.uniform(-jitter / 2, jitter / 2, bc.shape)
    x = np.vstack([am, bc])
    r = np.r_[np.full(len(am), 5e-6), np.full(len(bc), 2.5e-6)]
    assert _gaps(x, r).min() > 0.0
    assert np.mean(kinds == 1) == pytest.approx(0.35, abs=0.03)
    with pytest.raises(ValueError, match="pi/6"):
        initial_state.lattice(lo, hi, 1e-5, 5e-6, 0.6, rng)
    with pytest.raises(ValueError, match="whole number"):
        initial_state.lattice(lo, hi, 1e-5, 4e-6, 0.5, rng)


def test_layouts_put_the_powders_where_the_case_feeds_them():
    rng = np.random.default_rng(2)
    centres = rng.uniform(-1e-4, 1e-4, (20000, 3))
    side = initial_state.cell_types(
        centres, {"feeding": "side_by_side", "am_side_x": -5e-5}, 0.35, rng
    )
    assert set(side[centres[:, 0] > 0]) == {2}  # BC fills its own side
    left = side[centres[:, 0] < 0]
    assert set(left) == {0, 1}  # only AM on the AM side, at its feed's share of the space
    assert np.mean(left == 1) == pytest.approx(0.35 / 0.65, abs=0.02)
    bands = {"feeding": "sequential", "band_period": 5e-5, "bc_share": 0.7, "z_reference": 0.0}
    seq = initial_state.cell_types(centres, bands, 0.35, rng)
    phase = np.mod(centres[:, 2] / 5e-5, 1.0)
    assert set(seq[phase < 0.69]) == {2} and set(seq[phase > 0.71]) == {1}
    with pytest.raises(ValueError, match="no packed layout"):
        initial_state.cell_types(centres, {"feeding": "other"}, 0.35, rng)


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
    cfg["feed"]["prefill"] = {"region": "extruder", "volume_fraction": 0.5}
    case = {"case": "C", "feeding": "side_by_side", "cohesion": "low", "rpm": 500.0}
    plan = runplan.build_plan(cfg, case, geo)
    assert plan["reductions"]["initial_state"]["region"] == "extruder"
    state = initial_state.packed_state(mesh_dir, plan["prefill"], plan["materials"], seed=3)
    again = initial_state.packed_state(mesh_dir, plan["prefill"], plan["materials"], seed=3)
    assert np.array_equal(state["x"], again["x"])  # same seed, same state
    x, r = state["x"], state["radius"]
    assert _gaps(x, r).min() > 0.0
    for names, sign in ((initial_state.BOUNDING_MESHES, 1), (initial_state.SCREW_MESHES, 1)):
        surface = pv.merge([pv.read(str(mesh_dir / f"{n}.stl")) for n in names])
        dist = pv.PolyData(x).compute_implicit_distance(surface)["implicit_distance"]
        assert (sign * dist > r).all()
    z = x[:, 2]
    assert z.min() >= geo["scaled"]["z_outlet"] and z.max() <= geo["scaled"]["z_throat_bottom"]
    packed = initial_state.summary(state, geo["volumes"]["free_volume"])
    assert 0.2 < packed["solid_fraction"] < 0.5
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
