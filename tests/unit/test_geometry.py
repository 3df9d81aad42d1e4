"""Scaled extruder geometry: scaling rule, contract of geometry.json, walls, inlets, clearances."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from cathode_dem.geometry import GeometryError
from cathode_dem.geometry.build import build_geometry, scaled_extruder
from cathode_dem.geometry.lab import load_lab_parameters
from cathode_dem.geometry.meshcheck import Mesh, RotatingMesh, check_screw_clearances
from cathode_dem.geometry.meshes import DEFAULT_RESOLUTION
from cathode_dem.io import read_json
from scipy.spatial import cKDTree

from tests.conftest import load_config, mesh_distance, read_stl

ROOT = Path(__file__).resolve().parents[2]
#: The default preset: outlet, clearance and lab file of its geometry, its particle sizes.
CONFIG = load_config()
LAB_FILE = ROOT / CONFIG["geometry"]["lab_parameters"]
TARGET = CONFIG["geometry"]["outlet_diameter"]
MIN_CLEARANCE = CONFIG["geometry"]["min_clearance"]
FILAMENT_DIAMETERS = CONFIG["geometry"]["filament_length_diameters"]
AM_DIAMETER = CONFIG["materials"]["AM"]["diameter"]
BC_DIAMETER = CONFIG["materials"]["BC"]["diameter"]
#: The smoke preset's geometry, the base of the variants built in single tests.
SMOKE = load_config("smoke.yaml")["geometry"]
#: A longer modelled screw than any preset's, for the module's reference build.
KEEP = 0.25
#: Powder rests on a face flatter than this from the horizontal (above any angle of
#: repose of the fed powders); the screw's top end must be steeper.
REPOSE_LIMIT_DEG = 60.0
#: A face swept by the turning screw moves along its normal by at least this share of
#: its speed (a helical flight flank: 0.3-0.6); a face of a body of revolution, such as
#: a flat end across the axis or a cone, moves within its own plane (0) and holds powder
#: that rests on it.
MIN_SWEEP = 0.1
PRESETS = {"default": (), "smoke": ("smoke.yaml",)}


@pytest.fixture(scope="module")
def lab() -> dict:
    return load_lab_parameters(LAB_FILE)


@pytest.fixture(scope="module")
def built(lab: dict, tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("geometry")
    geo = build_geometry(
        lab, TARGET, KEEP, FILAMENT_DIAMETERS, {}, MIN_CLEARANCE, out, clearance_angle_step_deg=15.0
    )
    return geo, out


def _build(lab: dict, tmp_path: Path, **changes) -> dict:
    args = dict(
        lab=lab,
        outlet_diameter=SMOKE["outlet_diameter"],
        keep_length_fraction=SMOKE["keep_length_fraction"],
        filament_length_diameters=SMOKE["filament_length_diameters"],
        resolution=SMOKE["resolution"],
        min_clearance=SMOKE["min_clearance"],
        outdir=tmp_path,
        clearance_angle_step_deg=60.0,
    )
    return build_geometry(**(args | changes))


def test_lab_file_documents_every_value() -> None:
    lines = LAB_FILE.read_text().splitlines()
    is_key = [bool(re.match(r"^\w+:", line)) for line in lines]
    for k, line in enumerate(lines):
        if is_key[k]:  # the key, or the group of keys it belongs to, follows a comment
            above = next(m for m in range(k - 1, -1, -1) if not is_key[m])
            assert lines[above].startswith("#"), f"{line!r} has no comment above it"
    assert set(yaml.safe_load(LAB_FILE.read_text())) == set(load_lab_parameters(LAB_FILE))


def test_scaled_extruder_is_the_build_less_its_checks(built: tuple[dict, Path], lab: dict) -> None:
    """What the start-up budget reads: geometry.json but the checks, the STL text unwritten."""
    geo, out = built
    extruder = scaled_extruder(lab, TARGET, KEEP, FILAMENT_DIAMETERS, {}, MIN_CLEARANCE)
    checks = ("mesh_quality", "min_clearance_found", "checks")
    assert extruder.geometry == {k: v for k, v in geo.items() if k not in checks}
    assert sorted(extruder.stl) == sorted(p.stem for p in out.glob("*.stl"))
    for name, text in extruder.stl.items():
        assert (out / f"{name}.stl").read_text() == text


def test_outlet_diameter_equals_target(built: tuple[dict, Path], lab: dict) -> None:
    geo, out = built
    assert geo["scale_factor"] == pytest.approx(TARGET / lab["outlet_diameter"])
    filament = read_stl(out / "filament.stl").vertices
    outlet = read_stl(out / geo["outlet_face"]).vertices
    for points in (filament, outlet[np.linalg.norm(outlet[:, :2], axis=1) > 0]):
        diameter = 2 * np.linalg.norm(points[:, :2], axis=1)
        assert np.all(np.abs(diameter / TARGET - 1) < 0.005)
    die = read_stl(out / "die.stl").vertices
    exit_ring = die[np.abs(die[:, 2]) < 1e-12]
    np.testing.assert_allclose(2 * np.linalg.norm(exit_ring[:, :2], axis=1), TARGET, rtol=0.005)
    assert geo["scaled"]["screw_length"] == pytest.approx(lab["screw_length"] * geo["scale_factor"])


def test_geometry_json_contract(built: tuple[dict, Path]) -> None:
    geo, out = built
    assert read_json(out / "geometry.json") == geo
    for key in (
        "scale_factor",
        "outlet_diameter",
        "lab",
        "scaled",
        "keep_length_fraction",
        "meshes",
        "screws",
        "outlet_face",
        "inlets",
        "filament",
        "box",
        "volumes",
        "triangles",
        "min_clearance_found",
    ):
        assert key in geo
    assert set(geo["screws"]) == {"screw_left", "screw_right"}
    assert set(geo["screws"]) <= set(geo["meshes"])
    for name, file in geo["meshes"].items():
        assert file == f"{name}.stl"
        assert (out / file).read_text().startswith(f"solid {name}\n")
        assert geo["triangles"][name] == len(read_stl(out / file).faces)
    for s in geo["screws"].values():
        assert np.linalg.norm(s["axis"]) == pytest.approx(1.0)
        assert s["axis"][2] < -0.99  # converging downward toward the die
        assert s["sense"] in (1, -1)
    left, right = geo["screws"]["screw_left"], geo["screws"]["screw_right"]
    assert left["origin"][0] < 0 < right["origin"][0]
    assert left["axis"][0] > 0 > right["axis"][0]
    assert left["sense"] == right["sense"]  # co-rotating lab default
    assert geo["filament"]["axis"] == [0.0, 0.0, -1.0]
    assert geo["filament"]["origin"] == [0.0, 0.0, 0.0]
    assert geo["filament"]["radius"] == pytest.approx(TARGET / 2)
    assert geo["filament"]["length"] == pytest.approx(FILAMENT_DIAMETERS * TARGET)
    outlet = read_stl(out / geo["outlet_face"])
    tri = outlet.vertices[outlet.faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.all(normals[:, 2] < 0)
    assert np.allclose(tri[:, :, 2], -FILAMENT_DIAMETERS * TARGET)
    assert geo["keep_length_fraction"] == KEEP  # read back by the reduction report


def test_every_mesh_inside_box_with_margin(built: tuple[dict, Path]) -> None:
    geo, out = built
    lo, hi = np.array(geo["box"][0::2]), np.array(geo["box"][1::2])
    for file in [*geo["meshes"].values(), geo["outlet_face"]]:
        v = read_stl(out / file).vertices
        assert np.all(v > lo) and np.all(v < hi)
    for s in geo["screws"].values():
        v = read_stl(out / s["mesh"]).vertices
        for angle in np.linspace(0, 2 * math.pi, 13):
            turned = _rotate(v, s, angle)
            assert np.all(turned > lo) and np.all(turned < hi)


def _rotate(v: np.ndarray, s: dict, angle: float) -> np.ndarray:
    from cathode_dem.geometry.meshcheck import rotate

    return rotate(v, np.array(s["origin"]), np.array(s["axis"]), s["sense"] * angle)


def _box_mesh(block: list[float]) -> Mesh:
    x0, x1, y0, y1, z0, z1 = block
    v = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return Mesh("block", v, np.array(faces))


def test_inlet_blocks_inside_throat_with_clearance(built: tuple[dict, Path]) -> None:
    geo, out = built
    walls = [
        read_stl(out / geo["meshes"][n])
        for n in ("throat", "lid", "barrel", "screw_left", "screw_right")
    ]
    inlets = geo["inlets"]
    for key in ("premix", "am", "bc"):
        block = inlets[key]["block"]
        assert block[0] < block[1] and block[2] < block[3] and block[4] < block[5]
        assert block[4] >= geo["scaled"]["z_throat_bottom"]  # above the screws
        box = _box_mesh(block)
        for wall in walls:
            assert mesh_distance(box, wall, cutoff=1e-3) >= AM_DIAMETER * (1 - 1e-6), (
                key,
                wall.name,
            )
        face = read_stl(out / inlets[key]["face"]).vertices
        assert np.allclose(face[:, 2], block[5])
    am, bc, premix = (inlets[k]["block"] for k in ("am", "bc", "premix"))
    assert am[1] < 0 < bc[0]  # side by side, one over each screw
    assert premix[0] < am[0] + 1e-12 and premix[1] > bc[1] - 1e-12


def test_clearances_hold_at_every_checked_angle(built: tuple[dict, Path]) -> None:
    geo, out = built
    screws = [
        RotatingMesh(
            read_stl(out / s["mesh"]), np.array(s["origin"]), np.array(s["axis"]), s["sense"]
        )
        for s in geo["screws"].values()
    ]
    walls = [read_stl(out / geo["meshes"][n]) for n in ("barrel", "die", "throat")]
    found = check_screw_clearances(screws, walls, MIN_CLEARANCE, 5.0, cutoff=30e-6)
    assert len(found["angles_deg"]) == 72
    assert np.all(found["screw_screw"] >= MIN_CLEARANCE)
    assert np.all(found["screw_walls"] >= MIN_CLEARANCE)
    scaled = geo["scaled"]
    # the mesh clearances stay close to the designed ones (facets only open the gaps up to chords)
    assert found["screw_screw"].min() <= scaled["intermesh_clearance"] * 1.05
    assert found["screw_walls"].min() > 0.5 * scaled["barrel_clearance"]
    assert geo["min_clearance_found"]["screw_screw"] >= MIN_CLEARANCE
    assert geo["min_clearance_found"]["screw_barrel"] >= MIN_CLEARANCE


def test_flights_convey_toward_the_die(built: tuple[dict, Path]) -> None:
    """Turning a screw by its sense equals shifting its flights down along the axis."""
    geo, out = built
    sc = geo["scaled"]
    step = 2 * math.pi / DEFAULT_RESOLUTION["segments_per_turn"]
    for s in geo["screws"].values():
        v = read_stl(out / s["mesh"]).vertices
        axis, origin = np.array(s["axis"]), np.array(s["origin"])
        rel = v - origin
        along = -(rel @ axis)
        radius = np.linalg.norm(rel + along[:, None] * axis, axis=1)
        frac = along / sc["screw_length"]
        r_tip = 0.5 * (
            sc["screw_tip_diameter_tip"] * (1 - frac) + sc["screw_tip_diameter_feed"] * frac
        )
        middle = (along > 0.2 * sc["screw_length_modelled"]) & (
            along < 0.8 * sc["screw_length_modelled"]
        )
        land = middle & (radius > r_tip * (1 - 1e-9))
        pitch = sc["pitch_tip"] * (1 - frac[land]) + sc["pitch_feed"] * frac[land]
        shift = (pitch * step / (2 * math.pi))[:, None] * axis  # down the axis by one step of lead
        turned = _rotate(v[land], s, step)
        tree = cKDTree(v)
        back_up = np.median(tree.query(turned - shift)[0])
        back_down = np.median(tree.query(turned + shift)[0])
        assert back_up < 0.2 * np.median(pitch) * step / (2 * math.pi) < back_down


def test_volumes_are_physical(built: tuple[dict, Path]) -> None:
    geo, _ = built
    vol, s = geo["volumes"], geo["scaled"]
    length = s["screw_length_modelled"]
    root = (
        math.pi / 4 * min(s["screw_root_diameter_tip"], s["screw_root_diameter_cut"]) ** 2 * length
    )
    tip = math.pi / 4 * max(s["screw_tip_diameter_tip"], s["screw_tip_diameter_cut"]) ** 2 * length
    assert 2 * root < vol["screw_volume"] < 2 * tip
    assert 0 < vol["free_volume"] == pytest.approx(vol["barrel_volume"] - vol["screw_volume"])
    # the top cones stand in the throat, outside the barrel's free volume (16-gon pyramids)
    n = DEFAULT_RESOLUTION["segments_per_turn"]
    cone = math.pi / 3 * (s["top_cone_base_diameter"] / 2) ** 2 * s["top_cone_height"]
    faceted = n / (2 * math.pi) * math.sin(2 * math.pi / n)
    assert vol["screw_volume_in_throat"] == pytest.approx(2 * faceted * cone, rel=0.01)
    length = FILAMENT_DIAMETERS * TARGET
    assert vol["filament_volume"] == pytest.approx(math.pi * (TARGET / 2) ** 2 * length)
    # the die's projection: two barrel lobes (at the screw tips, just above the die's
    # top, so a little wider) less the outlet; the mesh's rings are inscribed polygons
    r, c = s["barrel_diameter_tip"] / 2, s["centre_distance_tip"]
    lens = 2 * r * r * math.acos(c / (2 * r)) - c / 2 * math.sqrt(4 * r * r - c * c)
    lobes = 2 * math.pi * r * r - lens - math.pi * (TARGET / 2) ** 2
    assert 0.85 * lobes < vol["die_projected_area"] < lobes


def test_default_resolution_gives_a_few_thousand_triangles(built: tuple[dict, Path]) -> None:
    geo, _ = built
    assert 1500 < geo["scaled"]["triangles_total"] < 5000
    assert geo["scaled"]["triangles_total"] == sum(geo["triangles"][n] for n in geo["meshes"])


def test_resolution_and_keep_length_fraction(
    lab: dict, built: tuple[dict, Path], tmp_path: Path
) -> None:
    geo, _ = built
    short = _build(lab, tmp_path / "short")
    coarse = _build(
        lab, tmp_path / "coarse", resolution={"segments_per_turn": 12, "barrel_segments": 24}
    )
    assert short["keep_length_fraction"] == SMOKE["keep_length_fraction"] < KEEP
    assert short["scaled"]["screw_length_modelled"] == pytest.approx(
        SMOKE["keep_length_fraction"] * short["scaled"]["screw_length"]
    )
    assert short["scaled"]["z_throat_bottom"] < geo["scaled"]["z_throat_bottom"]
    assert short["volumes"]["free_volume"] < geo["volumes"]["free_volume"]
    assert short["triangles"]["screw_left"] < geo["triangles"]["screw_left"]
    assert coarse["scaled"]["triangles_total"] < short["scaled"]["triangles_total"]
    assert short["scaled"]["screw_tip_diameter_cut"] < geo["scaled"]["screw_tip_diameter_cut"]


@pytest.fixture(scope="module", params=sorted(PRESETS))
def preset_built(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> tuple[dict, Path]:
    """The geometry of a preset (config/config.yaml ``geometry:``, merged with the overlay)."""
    cfg = load_config(*PRESETS[request.param])["geometry"]
    out = tmp_path_factory.mktemp(f"geometry_{request.param}")
    geo = build_geometry(
        load_lab_parameters(ROOT / cfg["lab_parameters"]),
        cfg["outlet_diameter"],
        cfg["keep_length_fraction"],
        cfg["filament_length_diameters"],
        cfg["resolution"],
        cfg["min_clearance"],
        out,
        clearance_angle_step_deg=30.0,
    )
    return geo, out


def _assert_screw_tops_shed_powder(geo: dict, out: Path) -> None:
    """No screw face at the cut end holds powder fed from the throat.

    Above the cut plane (in the throat, where the feed lands first) every face is
    steeper than REPOSE_LIMIT_DEG. In the top pitch below it, every face flatter than
    that must be swept by the turning screw (a flight flank carrying the powder along),
    not a face of revolution such as a flat cut end.
    """
    sc = geo["scaled"]
    blocks = [inlet["block"] for inlet in geo["inlets"].values()]
    limit = math.cos(math.radians(REPOSE_LIMIT_DEG))
    for s in geo["screws"].values():
        mesh = read_stl(out / s["mesh"])
        origin, axis = np.array(s["origin"]), np.array(s["axis"])
        tri = mesh.vertices[mesh.faces]
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        area = 0.5 * np.linalg.norm(normal, axis=1)
        normal /= 2 * area[:, None]
        centre = tri.mean(axis=1)
        assert np.sum(np.einsum("ij,ij->i", centre, normal) * area) > 0  # normals point out
        in_throat = centre[:, 2] > sc["z_throat_bottom"]
        assert np.all(normal[in_throat, 2] <= limit), (s["mesh"], normal[in_throat, 2].max())
        flat = (centre[:, 2] > sc["z_throat_bottom"] - sc["pitch_cut"]) & (normal[:, 2] > limit)
        speed = np.cross(axis, centre[flat] - origin)
        sweep = np.abs(np.einsum("ij,ij->i", speed, normal[flat])) / np.linalg.norm(speed, axis=1)
        assert flat.any() and sweep.min() >= MIN_SWEEP, (s["mesh"], np.sort(sweep)[:5])
        # the highest point is the cone's apex, on the axis, below every inlet block
        top = mesh.vertices[np.argmax(mesh.vertices[:, 2])]
        rel = top - origin
        assert np.linalg.norm(rel - (rel @ axis) * axis) < 1e-9 * sc["screw_length"]
        assert top[2] == pytest.approx(sc["z_screw_top"], abs=1e-12)
        assert top[2] >= sc["z_throat_bottom"] - 1e-12
        assert all(b[4] >= top[2] + AM_DIAMETER * (1 - 1e-6) for b in blocks)
    assert sc["top_cone_half_angle_deg"] <= REPOSE_LIMIT_DEG / 2
    assert sc["top_cone_flank_angle_min_deg"] == pytest.approx(
        90 - sc["top_cone_half_angle_deg"] - sc["axis_tilt_deg"]
    )
    assert sc["top_cone_flank_angle_min_deg"] >= REPOSE_LIMIT_DEG
    cos_tilt = math.cos(math.radians(sc["axis_tilt_deg"]))
    assert sc["z_screw_top"] - sc["z_top_cone_base"] == pytest.approx(
        sc["top_cone_height"] * cos_tilt
    )
    assert sc["top_cone_base_diameter"] / 2 == pytest.approx(
        sc["top_cone_height"] * math.tan(math.radians(sc["top_cone_half_angle_deg"]))
    )
    # the cone cuts the flights over the last part of a turn only
    assert 0 < sc["flight_taper_length"] < sc["pitch_cut"]
    assert sc["screw_length_full_flight"] + sc["flight_taper_length"] <= (
        sc["screw_length_modelled"] * (1 + 1e-9)
    )


def test_preset_screw_tops_are_steep_cones_not_shelves(preset_built: tuple[dict, Path]) -> None:
    geo, out = preset_built
    _assert_screw_tops_shed_powder(geo, out)
    sc = geo["scaled"]
    # the cone stands on the core's cut face, apex up in the throat
    assert sc["z_screw_top"] > sc["z_throat_bottom"]
    assert sc["z_top_cone_base"] == pytest.approx(sc["z_throat_bottom"])
    assert sc["top_cone_base_diameter"] == pytest.approx(sc["screw_root_diameter_cut"])


def test_top_cone_is_lowered_into_a_short_throat(lab: dict, tmp_path: Path) -> None:
    """A throat too short for the whole cone keeps its upper half for the inlet blocks."""
    geo = _build(lab | {"throat_height": 0.005}, tmp_path)
    _assert_screw_tops_shed_powder(geo, tmp_path)
    sc = geo["scaled"]
    assert sc["z_screw_top"] - sc["z_throat_bottom"] == pytest.approx(0.5 * sc["throat_height"])
    assert sc["z_top_cone_base"] < sc["z_throat_bottom"]
    assert sc["top_cone_base_diameter"] < sc["screw_root_diameter_cut"]


def test_top_cone_inside_the_cut_length(
    lab: dict, built: tuple[dict, Path], tmp_path: Path
) -> None:
    """top_cone_max_rise = 0: the apex on the cut plane, the inlet blocks one margin above."""
    geo = _build(lab, tmp_path, keep_length_fraction=KEEP, top_cone_max_rise=0.0)
    _assert_screw_tops_shed_powder(geo, tmp_path)
    sc, standing = geo["scaled"], built[0]["scaled"]
    assert sc["z_screw_top"] == pytest.approx(sc["z_throat_bottom"])
    # full flight, flight taper and cone share the cut length: the flights are shorter
    parts = ("screw_length_full_flight", "flight_taper_length", "top_cone_height")
    assert sum(sc[k] for k in parts) == pytest.approx(sc["screw_length_modelled"])
    assert sc["screw_length_full_flight"] < standing["screw_length_full_flight"]
    assert geo["volumes"]["screw_volume_in_throat"] == pytest.approx(0.0, abs=1e-20)
    zlo = sc["z_throat_bottom"] + AM_DIAMETER
    assert geo["inlets"]["premix"]["block"][4] == pytest.approx(zlo)


def test_counter_rotating_variant(lab: dict, tmp_path: Path) -> None:
    geo = _build(lab | {"rotation": "counter", "left_sense": -1}, tmp_path)
    left, right = geo["screws"]["screw_left"], geo["screws"]["screw_right"]
    assert (left["sense"], right["sense"]) == (-1, 1)
    assert (left["handedness"], right["handedness"]) == ("right", "left")
    assert geo["min_clearance_found"]["screw_screw"] >= MIN_CLEARANCE


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"keep_length_fraction": 0.0}, "keep_length_fraction"),
        ({"keep_length_fraction": 1.5}, "keep_length_fraction"),
        ({"outlet_diameter": -1.0}, "outlet_diameter"),
        ({"min_clearance": 5e-6}, "barrel_clearance scales to"),
        ({"resolution": {"segments": 3}}, "unknown keys"),
        ({"resolution": {"die_segments": 30}}, "multiple of 4"),
        ({"top_cone_half_angle_deg": 30.0}, "top_cone_half_angle_deg"),  # tilt flattens it
        ({"top_cone_half_angle_deg": 0.0}, "top_cone_half_angle_deg"),
        ({"keep_length_fraction": 0.01}, "no full flight is left"),
        ({"top_cone_max_rise": 0.0, "keep_length_fraction": 0.04}, "no full flight is left"),
        ({"top_cone_max_rise": -1e-6}, "top_cone_max_rise"),
    ],
)
def test_rejects_bad_arguments(lab: dict, tmp_path: Path, change: dict, message: str) -> None:
    with pytest.raises(GeometryError, match=message):
        _build(lab, tmp_path, **change)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"pitch_tip": -0.001}, "pitch_tip"),
        ({"rotation": "sideways"}, "rotation"),
        ({"screw_root_diameter_tip": 0.0049}, "would not intermesh"),
        ({"flight_width_tip": 0.007}, "leaves no channel"),
        ({"flight_starts": 0}, "flight_starts"),
    ],
)
def test_rejects_bad_lab_parameters(lab: dict, tmp_path: Path, change: dict, message: str) -> None:
    with pytest.raises(GeometryError, match=message):
        _build(lab | change, tmp_path)
    missing = dict(lab)
    del missing["die_length"]
    with pytest.raises(GeometryError, match="die_length"):
        _build(missing, tmp_path)


def test_rejects_screws_wider_than_the_gap(lab: dict, tmp_path: Path) -> None:
    """Wide flights on co-rotating screws collide in the nip: caught over the revolution."""
    wide = lab | {"flight_width_feed": 0.0055, "flight_width_tip": 0.0028}
    with pytest.raises(GeometryError, match="'screw_left' and 'screw_right'.*rotation angle"):
        _build(wide, tmp_path, clearance_angle_step_deg=10.0)


def test_fig2_shows_this_geometry_and_the_preset_particles(
    built: tuple[dict, Path], tmp_path: Path
) -> None:
    from cathode_dem.figures.fig2_geometry import render_fig2_geometry
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.image import imread

    geo, out = built
    pdf, png = tmp_path / "fig2.pdf", tmp_path / "fig2.png"
    fig = render_fig2_geometry(out, pdf, png, AM_DIAMETER, BC_DIAMETER)
    image = imread(png)[..., :3]
    assert pdf.stat().st_size > 10_000
    assert image.shape[0] > 500 and image.shape[1] > 1000
    assert image.std() > 0.05  # not blank
    dark = (image.mean(axis=2) < 0.4).mean()
    assert 0.005 < dark < 0.5  # screws and text drawn, not a black frame
    # the particles at the preset's sizes, the dimensions of this geometry.json
    shown = [t.get_text() for ax in fig.axes for t in ax.texts]
    for name, diameter in (("AM", AM_DIAMETER), ("BC", BC_DIAMETER)):
        assert f"{name} {diameter * 1e6:g} µm" in shown
    # the particle labels are not hidden under panel (c)'s table
    renderer = FigureCanvasAgg(fig).get_renderer()
    table_box = fig.axes[-1].get_window_extent(renderer)
    for label in fig.axes[1].texts:
        assert not label.get_window_extent(renderer).overlaps(table_box), label.get_text()
    cells = fig.axes[-1].tables[0].get_celld()
    table = {cells[r, 0].get_text().get_text(): cells[r, 1].get_text().get_text() for r, _ in cells}
    sc = geo["scaled"]
    assert table["Outlet = filament diameter"] == f"{TARGET * 1e6:.4g}"
    assert table["Filament length"] == f"{FILAMENT_DIAMETERS * TARGET * 1e6:.4g}"
    assert table["Screw length modelled / full"] == (
        f"{sc['screw_length_modelled'] * 1e6:.4g} / {sc['screw_length'] * 1e6:.4g}"
    )
    assert table["Free volume (m³)"] == f"{geo['volumes']['free_volume']:.3g}"
    assert table["Wall triangles"] == str(sc["triangles_total"])
