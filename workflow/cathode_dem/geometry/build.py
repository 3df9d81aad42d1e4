"""Rule geometry's assembly: lab dimensions -> scaled, checked STL files + geometry.json.

:func:`scaled_extruder` computes all of geometry.json but the mesh checks and writes
nothing; :func:`dimension_model` is it for a config (what the start-up budget and the
run plans read); :func:`build_geometry` checks every mesh and writes the STL files and
geometry.json.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cathode_dem.config import ROOT, derived_error
from cathode_dem.geometry import GeometryError, dimensions, meshes
from cathode_dem.geometry.dimensions import TOP_CONE_HALF_ANGLE_DEG, Screw
from cathode_dem.geometry.lab import check_lab_parameters, validate_lab_parameters
from cathode_dem.geometry.meshcheck import (
    Mesh,
    MeshRules,
    RotatingMesh,
    check_in_box,
    check_mesh,
    check_screw_clearances,
)
from cathode_dem.geometry.stl import parse_stl, stl_text
from cathode_dem.io import write_json, write_text

#: Mesh names: the static walls the screws must clear, and the two screws.
WALL_MESHES = ("barrel", "die", "throat", "lid", "filament")
SCREWS = ("screw_left", "screw_right")
#: Default gap between the inlet blocks and every wall (m).
INSERTION_MARGIN = 10e-6


@dataclass(frozen=True)
class Extruder:
    """The scaled extruder: geometry.json less the mesh checks, and every mesh as STL."""

    geometry: dict
    stl: dict[str, str]  # mesh name -> ASCII STL text
    meshes: dict[str, Mesh]  # the same meshes parsed back from that text
    screws: tuple[Screw, Screw]


def _swept_bounds(mesh: Mesh, scr: Screw) -> np.ndarray:
    """Corners (2, 3) of the box holding the screw at every rotation angle."""
    rel = mesh.vertices - scr.origin
    s = -(rel @ scr.axis)
    r = np.linalg.norm(rel + s[:, None] * scr.axis, axis=1)
    centre = scr.origin - s[:, None] * scr.axis
    reach = r[:, None] * np.sqrt(np.clip(1.0 - scr.axis**2, 0.0, 1.0))
    return np.array([(centre - reach).min(axis=0), (centre + reach).max(axis=0)])


def scaled_extruder(
    lab: dict,
    outlet_diameter: float,
    keep_length_fraction: float,
    filament_length_diameters: float,
    resolution: dict,
    min_clearance: float,
    *,
    insertion_margin: float = INSERTION_MARGIN,
    top_cone_half_angle_deg: float = TOP_CONE_HALF_ANGLE_DEG,
    top_cone_max_rise: float | None = None,
) -> Extruder:
    """The lab extruder scaled to ``outlet_diameter``, its meshes and geometry.json; no files.

    Arguments as :func:`build_geometry`'s. Dimensions, box and volumes are those of
    the meshes as their STL text holds them, so they equal what rule geometry writes;
    only the record of the mesh checks (``mesh_quality``, ``min_clearance_found``,
    ``checks``) is left out.
    """
    lab = validate_lab_parameters(dict(lab))
    res = meshes.check_resolution(dict(resolution))
    for key, value, ok in (
        ("outlet_diameter", outlet_diameter, outlet_diameter > 0),
        ("keep_length_fraction", keep_length_fraction, 0 < keep_length_fraction <= 1),
        ("filament_length_diameters", filament_length_diameters, filament_length_diameters > 0),
        ("min_clearance", min_clearance, min_clearance > 0),
        ("insertion_margin", insertion_margin, insertion_margin > 0),
    ):
        if not ok:
            raise GeometryError(f"{key} = {value!r}: out of range")
    d = dimensions.scale_lab(
        lab, outlet_diameter, keep_length_fraction, filament_length_diameters, min_clearance
    )
    left, right = dimensions.place_screws(d)
    cone = dimensions.top_cone(d, top_cone_half_angle_deg, top_cone_max_rise)

    raw: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for scr in (left, right):
        raw[scr.name] = meshes.screw_mesh(d, scr, res, cone)
    raw |= meshes.wall_meshes(d, left, res)
    screw_top_z = max(float(raw[s][0][:, 2].max()) for s in SCREWS)
    inlets = meshes.inlet_blocks(d, raw["lid"][0][:-2], screw_top_z, insertion_margin)
    for key, inlet in inlets.items():
        raw[f"inlet_{key}"] = meshes.inlet_face(inlet["block"])
        inlet["face"] = f"inlet_{key}.stl"
    texts = {name: stl_text(name, pts, faces) for name, (pts, faces) in raw.items()}
    parsed = {name: parse_stl(name, text) for name, text in texts.items()}

    static_pts = np.vstack([m.vertices for n, m in parsed.items() if n not in SCREWS])
    swept = [_swept_bounds(parsed[s.name], s) for s in (left, right)]
    lo = np.min([static_pts.min(axis=0), *(b[0] for b in swept)], axis=0)
    hi = np.max([static_pts.max(axis=0), *(b[1] for b in swept)], axis=0)
    margin = 0.05 * float((hi - lo).max())
    box = np.ravel(np.column_stack([lo - margin, hi + margin])).tolist()

    def volume(name: str) -> float:
        return meshes.tube_volume(parsed[name].vertices, parsed[name].faces)

    barrel_volume = -volume("barrel") - volume("die")
    # the barrel ends at the throat bottom; the cone above it stands in the throat
    screw_volume = sum(
        meshes.tube_volume_below(parsed[s].vertices, parsed[s].faces, d.z_top) for s in SCREWS
    )
    screw_volume_total = sum(volume(s) for s in SCREWS)
    r_out = 0.5 * outlet_diameter
    filament_length = d.p["filament_length"]
    triangles = {name: len(mesh.faces) for name, mesh in parsed.items()}
    wall_names = (*SCREWS, *WALL_MESHES)
    geometry = {
        "units": "SI (m, m^3); angles in degrees where the key says _deg",
        "scale_factor": d.scale,
        "outlet_diameter": outlet_diameter,
        "keep_length_fraction": keep_length_fraction,
        "filament_length_diameters": filament_length_diameters,
        "lab": lab,
        "scaled": dimensions.scaled_record(d, cone, sum(triangles[n] for n in wall_names)),
        "resolution": res,
        "meshes": {name: f"{name}.stl" for name in wall_names},
        "screws": {
            s.name: {
                "mesh": f"{s.name}.stl",
                "origin": s.origin.tolist(),
                "axis": s.axis.tolist(),
                "sense": s.sense,
                "handedness": "right" if s.hand > 0 else "left",
            }
            for s in (left, right)
        },
        "rotation": lab["rotation"],
        "outlet_face": "outlet.stl",
        "inlets": inlets,
        "filament": {
            "origin": [0.0, 0.0, 0.0],
            "axis": [0.0, 0.0, -1.0],
            "radius": r_out,
            "length": filament_length,
        },
        "box": box,
        "volumes": {
            "free_volume": barrel_volume - screw_volume,
            "barrel_volume": barrel_volume,
            "screw_volume": screw_volume,
            "screw_volume_in_throat": screw_volume_total - screw_volume,
            "filament_volume": math.pi * r_out**2 * filament_length,
            # the throat's horizontal section (m^2): where the flood feed's pile lies
            "throat_area": abs(volume("throat")) / d.p["throat_height"],
            # the die's section where it starts less the outlet's (m^2): the area over
            # which the die's axial force is an axial stress
            "die_projected_area": die_projected_area(parsed["die"].vertices),
        },
        "triangles": triangles,
    }
    return Extruder(geometry, texts, parsed, (left, right))


def die_projected_area(vertices: np.ndarray) -> float:
    """Area of the die's top ring (a polygon star-shaped about the axis) less that of its
    bottom ring, the outlet: the die's projection along the axis (m^2)."""

    def ring_area(z: float) -> float:
        ring = vertices[np.isclose(vertices[:, 2], z, rtol=0.0, atol=1e-12)]
        ring = ring[np.argsort(np.arctan2(ring[:, 1], ring[:, 0]))]
        x, y = ring[:, 0], ring[:, 1]
        return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    return ring_area(vertices[:, 2].max()) - ring_area(vertices[:, 2].min())


def dimension_model(config: dict, root: Path = ROOT) -> dict:
    """The scaled extruder of ``config`` as rule geometry records it in geometry.json,
    without writing it.

    :func:`scaled_extruder`: the job's meshes and numbers, less the element and
    clearance checks, which rule geometry still runs. A parameter that makes the
    extruder impossible is a ConfigError naming the geometry keys the user set.
    """
    g = config["geometry"]
    lab = check_lab_parameters(config, root)
    try:
        return scaled_extruder(
            lab,
            g["outlet_diameter"],
            g["keep_length_fraction"],
            g["filament_length_diameters"],
            g.get("resolution") or {},
            g["min_clearance"],
        ).geometry
    except GeometryError as err:
        raise derived_error(
            config, ("geometry",), f"the scaled extruder cannot be built: {err}", root
        ) from None


def build_geometry(
    lab: dict,
    outlet_diameter: float,
    keep_length_fraction: float,
    filament_length_diameters: float,
    resolution: dict,
    min_clearance: float,
    outdir: Path,
    *,
    insertion_margin: float = INSERTION_MARGIN,
    clearance_angle_step_deg: float = 2.0,
    rules: MeshRules | None = None,
    top_cone_half_angle_deg: float = TOP_CONE_HALF_ANGLE_DEG,
    top_cone_max_rise: float | None = None,
) -> dict:
    """Scale the lab extruder to ``outlet_diameter``, write outdir/*.stl and geometry.json.

    ``keep_length_fraction`` (0 < f <= 1) keeps only the tip-end fraction f of the
    screws (barrel and throat start there); ``insertion_margin`` is the gap between
    the inlet blocks and every wall (at least one AM diameter). Each screw ends at
    the top in a cone of ``top_cone_half_angle_deg`` (from its axis) standing on the
    core's cut face, apex up in the throat (the inlet blocks start above it); the cone
    also cuts the flight's last part of a turn down to the root, so nothing at the cut
    end is a shelf for the fed powder. Where the apex would rise more than
    ``top_cone_max_rise`` (m; default half the throat height) above the cut plane, the
    cone stands lower, replacing the top of the core inside the cut length. Every mesh is
    validated (element rules, simulation box, clearances over one revolution in
    steps of ``clearance_angle_step_deg``) before anything is written; any defect
    raises GeometryError. Returns the geometry.json content.
    """
    extruder = scaled_extruder(
        lab,
        outlet_diameter,
        keep_length_fraction,
        filament_length_diameters,
        resolution,
        min_clearance,
        insertion_margin=insertion_margin,
        top_cone_half_angle_deg=top_cone_half_angle_deg,
        top_cone_max_rise=top_cone_max_rise,
    )
    rules = rules or MeshRules()
    parsed, box = extruder.meshes, extruder.geometry["box"]
    stats = {name: check_mesh(mesh, rules) for name, mesh in parsed.items()}
    for name, mesh in parsed.items():
        check_in_box(name, mesh.vertices, box)
    for s in extruder.screws:
        swept = _swept_bounds(parsed[s.name], s)
        check_in_box(f"{s.name} (swept over one revolution)", swept, box)

    scaled = extruder.geometry["scaled"]
    cutoff = 4.0 * max(scaled["intermesh_clearance"], scaled["barrel_clearance"], min_clearance)
    clearances = check_screw_clearances(
        [RotatingMesh(parsed[s.name], s.origin, s.axis, s.sense) for s in extruder.screws],
        [parsed[n] for n in WALL_MESHES],
        min_clearance,
        clearance_angle_step_deg,
        cutoff,
    )
    geometry = extruder.geometry | {
        "mesh_quality": stats,
        "min_clearance_found": {
            "screw_screw": float(clearances["screw_screw"].min()),
            "screw_barrel": float(clearances["screw_walls"].min()),
        },
        "checks": {
            "min_clearance": min_clearance,
            "clearance_angle_step_deg": clearance_angle_step_deg,
            "clearance_search_cutoff": cutoff,
            "insertion_margin": insertion_margin,
            "min_angle_deg": rules.min_angle_deg,
            "max_aspect": rules.max_aspect,
            "max_neighbours": rules.max_neighbours,
        },
    }
    outdir = Path(outdir)
    for name, text in extruder.stl.items():
        write_text(outdir / f"{name}.stl", text)
    write_json(outdir / "geometry.json", geometry)
    return geometry
