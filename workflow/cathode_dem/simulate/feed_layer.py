"""Where the flood feed enters the throat, and how much powder its layer holds.

The screws' top cones stand in the throat above the cut plane. With the insertion blocks
above them (``feed.inlet_base: above_screws``), the flood pile fills the throat around
the cones up to the blocks' top: ~40 % of a filled default case's particles, which only
wait there. With ``cut_plane`` the blocks start one insertion margin above the cut plane,
beside the cones (cut out of each block as z-aligned cones one margin wider than the
screws' cones), and a lid over the blocks (a static plane one margin above their top)
keeps the layer ``inlet_height_am_diameters`` deep: without it the paste climbs up the
turning cones and the pile grows back towards the whole throat (docs/model.md). At the
default's gravity the pile's weight stress is 3e-4 of the cohesive stress, so the layer
above the channel mouths never pressed powder into the screws; what feeds them is the
powder at the mouths. The cut plane lies inside the real barrel (the default models the
last 5 % of the screws), where the screws upstream press molten paste on: ``crammer``
stands in for them with a stated pressure on the layer.
"""

from __future__ import annotations

import math

import numpy as np

from cathode_dem.vocabulary import ATOM_TYPES


def insertion_margin(geometry: dict) -> float:
    """The gap the geometry keeps between the insertion blocks and the throat's lid."""
    return geometry["scaled"]["z_throat_top"] - geometry["inlets"]["premix"]["block"][5]


def axis_x(screw: dict, z: float) -> float:
    """x of a screw's axis at height z (the axes lie in the x-z plane)."""
    (ox, _, oz), (ax, _, az) = screw["origin"], screw["axis"]
    return ox + ax * (z - oz) / az


def cone_radius(scaled: dict, z: float) -> float:
    """Radius of a screw's top cone at height z (0 above its apex, the base radius below)."""
    base, apex = scaled["z_top_cone_base"], scaled["z_screw_top"]
    share = (apex - z) / (apex - base)
    return 0.5 * scaled["top_cone_base_diameter"] * min(1.0, max(0.0, share))


def screw_top_exclusions(geometry: dict, zlo: float, zhi: float, margin: float) -> list[dict]:
    """The z-aligned cones the insertion blocks leave out between zlo and zhi: each
    screw's top cone, widened by ``margin`` and by its axis's sideways shift over the band
    (the axes tilt by a few degrees, so a vertical cone holds the tilted one)."""
    scaled = geometry["scaled"]
    out = []
    for name, screw in sorted(geometry["screws"].items()):
        x_lo, x_hi = axis_x(screw, zlo), axis_x(screw, zhi)
        widen = margin + abs(x_hi - x_lo)
        out.append(
            {
                "screw": name,
                "x": 0.5 * (x_lo + x_hi),
                "y": 0.0,
                "radius_lo": cone_radius(scaled, zlo) + widen,
                "radius_hi": cone_radius(scaled, zhi) + widen,
                "zlo": zlo,
                "zhi": zhi,
            }
        )
    return out


def inlet_block(
    block: list[float], feed_cfg: dict, am_diameter: float, geometry: dict
) -> list[float]:
    """The insertion block: the inlet's footprint, from its base to
    ``inlet_height_am_diameters`` above it. ``above_screws`` keeps the geometry's base
    (above the cones); ``cut_plane`` lowers it to one insertion margin above the cut plane."""
    height = feed_cfg.get("inlet_height_am_diameters")
    base = block[4]
    if feed_cfg["inlet_base"] == "cut_plane":
        base = geometry["scaled"]["z_throat_bottom"] + insertion_margin(geometry)
    top = block[5] if height is None else min(block[5], base + height * am_diameter)
    return [*block[:4], base, top]


def exclusions(block: list[float], feed_cfg: dict, geometry: dict) -> list[dict]:
    """The cones cut out of an insertion block (none above the screws)."""
    if feed_cfg["inlet_base"] != "cut_plane":
        return []
    return screw_top_exclusions(geometry, block[4], block[5], insertion_margin(geometry))


def lid_height(feed_cfg: dict, block_top: float, geometry: dict) -> float | None:
    """Height of the lid over a cut-plane feed's blocks: one insertion margin above their
    top (None above the screws, where the blocks themselves cap the pile)."""
    if feed_cfg["inlet_base"] != "cut_plane":
        return None
    return block_top + insertion_margin(geometry)


def open_fraction(block: list[float], cones: list[dict], points_per_axis: int = 40) -> float:
    """Share of the block's volume outside the cut-out cones (a midpoint grid)."""
    if not cones:
        return 1.0
    axes = [
        block[2 * k]
        + (np.arange(points_per_axis) + 0.5) / points_per_axis * (block[2 * k + 1] - block[2 * k])
        for k in range(3)
    ]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    inside = np.zeros(x.shape, dtype=bool)
    for c in cones:
        t = (z - c["zlo"]) / (c["zhi"] - c["zlo"])
        radius = c["radius_lo"] + t * (c["radius_hi"] - c["radius_lo"])
        inside |= (x - c["x"]) ** 2 + (y - c["y"]) ** 2 < radius**2
    return float(1.0 - inside.mean())


def _cone_volume_below(scaled: dict, z: float) -> float:
    """Volume of one screw's top cone between its base and height z."""
    base = scaled["z_top_cone_base"]
    if z <= base:
        return 0.0
    r0, r1 = cone_radius(scaled, base), cone_radius(scaled, z)
    h = min(z, scaled["z_screw_top"]) - base
    return math.pi * h / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1)


def throat_volume(geometry: dict, top: float) -> float:
    """The throat's free volume from its bottom (the cut plane) to ``top``: its area times
    the height, less the screws' top cones below that height (the meshes' volume in the
    throat, times the share of an ideal cone below a ``top`` that cuts the cones)."""
    scaled, volumes = geometry["scaled"], geometry["volumes"]
    height = top - scaled["z_throat_bottom"]
    cones = volumes["screw_volume_in_throat"]
    if top < scaled["z_screw_top"]:
        cones *= _cone_volume_below(scaled, top) / _cone_volume_below(scaled, math.inf)
    return max(0.0, volumes["throat_area"] * height - cones)


def layer_volume(feed_cfg: dict, geometry: dict, top: float) -> float:
    """Volume of the flood feed's layer: the throat up to ``top`` (the inlet blocks' top,
    or the lid over them). A metered feed, and a starve feed (``flood_factor`` below 1,
    which the screws take as it comes), leave no layer of waiting powder."""
    if feed_cfg["mode"] != "flood" or feed_cfg["flood_factor"] < 1.0:
        return 0.0
    return throat_volume(geometry, top)


def crammer(
    pressure_over_strength: float,
    strength: float,
    layer: list[float],
    layer_volume: float,
    bulk_density: float,
) -> dict:
    """The crammer over a cut-plane feed: a downward push on every particle in the feed
    layer (``layer``: xlo xhi ylo yhi zlo zhi, the cut plane to the lid, whose free
    volume is ``layer_volume``) whose sum over a full layer presses the layer's base at
    ``pressure_over_strength`` times the paste's tensile ``strength``. The push is an
    acceleration on each particle's mass: a layer of height H at ``bulk_density`` (solid
    density times the feed's packing) weighs bulk_density a H per unit area. A part-filled
    layer presses in proportion to its mass (``pressure_on_base``)."""
    pressure = pressure_over_strength * strength
    height = layer[5] - layer[4]
    return {
        "block": layer,
        "pressure": pressure,
        "strength": strength,
        "acceleration": pressure / (bulk_density * height),
        "layer_area": layer_volume / height,
    }


def pressure_on_base(crammer: dict, snap: dict, density: dict[str, float]) -> float:
    """The pressure the crammer's push on the particles of a snapshot in its layer exerts
    on the layer's base: the pushed mass times the acceleration, over the layer's free
    cross-section. The stated ``pressure`` only when the layer holds a full layer's mass."""
    zlo, zhi = crammer["block"][4:]
    z = snap["x"][:, 2]
    inside = (z > zlo) & (z < zhi)
    rho = np.zeros(len(z))
    for name, atom_type in ATOM_TYPES.items():
        if name in density:
            rho[snap["type"] == atom_type] = density[name]
    pushed = np.sum(4.0 / 3.0 * np.pi * snap["radius"][inside] ** 3 * rho[inside])
    return float(crammer["acceleration"] * pushed / crammer["layer_area"])
