"""The flood feed's insertion blocks and layer (simulate/feed_layer.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cathode_dem.simulate import feed_layer

AM = 10e-6
FLOOD = {"mode": "flood", "flood_factor": 1.0}


def _feed(base: str, height: float = 4.0) -> dict:
    return {"inlet_base": base, "inlet_height_am_diameters": height}


def test_above_screws_keeps_the_geometry_base(plan_geometry):
    block = plan_geometry["inlets"]["premix"]["block"]
    out = feed_layer.inlet_block(block, _feed("above_screws"), AM, plan_geometry)
    assert out[:5] == block[:5]
    assert out[5] == pytest.approx(block[4] + 4 * AM)
    assert feed_layer.exclusions(out, _feed("above_screws"), plan_geometry) == []


def test_cut_plane_lowers_the_block_to_one_margin_above_the_cut(plan_geometry):
    scaled = plan_geometry["scaled"]
    block = plan_geometry["inlets"]["am"]["block"]
    margin = scaled["z_throat_top"] - block[5]
    out = feed_layer.inlet_block(block, _feed("cut_plane", 2.0), AM, plan_geometry)
    assert out[:4] == block[:4]
    assert out[4] == pytest.approx(scaled["z_throat_bottom"] + margin)
    assert out[5] == pytest.approx(out[4] + 2 * AM)
    assert out[4] < scaled["z_screw_top"]  # beside the cones, not above them


def test_cut_out_cones_hold_each_tilted_screw_cone_with_the_margin(plan_geometry):
    """At every height of the band, every point within the margin of a screw's (tilted)
    top cone lies inside the vertical cone cut out of the block."""
    scaled = plan_geometry["scaled"]
    block = feed_layer.inlet_block(
        plan_geometry["inlets"]["premix"]["block"], _feed("cut_plane"), AM, plan_geometry
    )
    margin = scaled["z_throat_top"] - plan_geometry["inlets"]["premix"]["block"][5]
    cones = feed_layer.exclusions(block, _feed("cut_plane"), plan_geometry)
    assert len(cones) == 2
    for cone in cones:
        screw = plan_geometry["screws"][cone["screw"]]
        for z in np.linspace(block[4], block[5], 9):
            # the screw axis at height z, and the cone's radius there plus the margin
            axis_x = feed_layer.axis_x(screw, z)
            needed = feed_layer.cone_radius(scaled, z) + margin
            t = (z - cone["zlo"]) / (cone["zhi"] - cone["zlo"])
            cut_radius = cone["radius_lo"] + t * (cone["radius_hi"] - cone["radius_lo"])
            assert abs(axis_x - cone["x"]) + needed <= cut_radius + 1e-12


def test_open_fraction_of_a_block_matches_the_cut_cylinder():
    block = [-1.0, 1.0, -1.0, 1.0, 0.0, 1.0]
    cylinder = {"x": 0.0, "y": 0.0, "radius_lo": 0.5, "radius_hi": 0.5, "zlo": 0.0, "zhi": 1.0}
    assert feed_layer.open_fraction(block, []) == 1.0
    expected = 1.0 - math.pi * 0.25 / 4.0
    assert feed_layer.open_fraction(block, [cylinder], 200) == pytest.approx(expected, abs=2e-3)


def test_cut_plane_layer_is_the_band_less_the_cones(plan_geometry):
    scaled, volumes = plan_geometry["scaled"], plan_geometry["volumes"]
    top_high = plan_geometry["inlets"]["premix"]["block"][4] + 4 * AM  # above the apex
    above = feed_layer.layer_volume(FLOOD, plan_geometry, top_high)
    height = top_high - scaled["z_throat_bottom"]
    assert above == pytest.approx(
        volumes["throat_area"] * height - volumes["screw_volume_in_throat"]
    )
    # a band below the apex keeps only the cones' part below its top
    apex, base = scaled["z_screw_top"], scaled["z_top_cone_base"]
    r0 = 0.5 * scaled["top_cone_base_diameter"]
    top = base + 0.5 * (apex - base)
    frustum = math.pi * (top - base) / 3 * (r0**2 + r0 * 0.5 * r0 + 0.25 * r0**2)
    whole = math.pi * (apex - base) / 3 * r0**2
    band = feed_layer.layer_volume(FLOOD, plan_geometry, top)
    assert band == pytest.approx(
        volumes["throat_area"] * (top - scaled["z_throat_bottom"])
        - volumes["screw_volume_in_throat"] * frustum / whole
    )
    assert band < above
    assert feed_layer.layer_volume({"mode": "metered"}, plan_geometry, top) == 0.0
    starve = {"mode": "flood", "flood_factor": 0.159}
    assert feed_layer.layer_volume(starve, plan_geometry, top) == 0.0


def test_crammer_presses_a_full_layer_at_its_pressure():
    """The push per unit mass times the layer's bulk density and height is the stated
    pressure: a full layer presses its base at pressure_over_strength x strength; a
    half-filled one at half of it, and particles below the cut plane are not pushed."""
    layer = [-1e-4, 1e-4, -1e-4, 1e-4, 3e-4, 3.6e-4]
    volume = 2e-4 * 2e-4 * 0.6e-4
    solid_density, packing = 2000.0, 0.55
    out = feed_layer.crammer(2.0, 0.5, layer, volume, solid_density * packing)
    assert out["pressure"] == pytest.approx(1.0)
    assert out["acceleration"] * solid_density * packing * 0.6e-4 == pytest.approx(1.0)
    assert out["block"] == layer

    rng = np.random.default_rng(3)
    n, below = 1000, 200
    radius = (packing * volume * 3.0 / (4.0 * math.pi * n)) ** (1.0 / 3.0)
    z = np.concatenate([rng.uniform(3.01e-4, 3.59e-4, n), rng.uniform(2.0e-4, 2.9e-4, below)])
    snap = {
        "x": np.column_stack([np.zeros(n + below), np.zeros(n + below), z]),
        "radius": np.full(n + below, radius),
        "type": np.full(n + below, 1),
    }
    density = {"AM": solid_density, "BC": 1.0}
    assert feed_layer.pressure_on_base(out, snap, density) == pytest.approx(1.0)
    half = {k: v[n // 2 :] for k, v in snap.items()}
    assert feed_layer.pressure_on_base(out, half, density) == pytest.approx(0.5)
