"""The extruder as the 3D views draw it: the meshes and screw axes of ``geometry.json``.

Screw meshes rotate about their axes with the snapshot angles (``render3d.add_scene``);
the bounds of all meshes and the filament are what the cameras fit (``views``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cathode_dem.io import read_json


@dataclass
class Scene:
    """The extruder meshes of ``geometry.json`` (screws rotate with the snapshot angles)."""

    screws: dict[str, dict] = field(default_factory=dict)
    housing: dict[str, object] = field(default_factory=dict)
    filament: dict | None = None
    bounds: tuple[float, ...] | None = None


def unit_vector(v) -> np.ndarray:
    """``v`` scaled to length one."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def cylinder_bounds(cylinder: dict) -> tuple[float, ...]:
    """``(xmin, xmax, ymin, ymax, zmin, zmax)`` of a cylinder (origin, axis, length, radius)."""
    origin = np.asarray(cylinder["origin"], dtype=float)
    end = origin + unit_vector(cylinder["axis"]) * float(cylinder["length"])
    r = float(cylinder["radius"])
    lo, hi = np.minimum(origin, end) - r, np.maximum(origin, end) + r
    return (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def load_scene(geometry_json: str | os.PathLike[str]) -> Scene:
    """Meshes and screw axes of a geometry folder (meshes that fail to load are left out)."""
    import pyvista as pv

    geometry_json = Path(geometry_json)
    geometry = read_json(geometry_json)
    folder = geometry_json.parent
    meshes = {}
    for name, file in geometry.get("meshes", {}).items():
        path = folder / file
        if path.is_file():
            meshes[name] = pv.read(str(path))
    screws = {}
    for name, screw in geometry.get("screws", {}).items():
        mesh_name = screw.get("mesh", name)
        key = next((k for k, f in geometry.get("meshes", {}).items() if f == mesh_name), mesh_name)
        mesh = meshes.pop(key, None)
        if mesh is not None:
            screws[name] = {"mesh": mesh, "origin": screw["origin"], "axis": screw["axis"]}
    boxes = [m.bounds for m in [s["mesh"] for s in screws.values()] + list(meshes.values())]
    if geometry.get("filament"):
        boxes.append(cylinder_bounds(geometry["filament"]))
    bounds = None
    if boxes:
        b = np.array(boxes, dtype=float)
        bounds = (
            b[:, 0].min(),
            b[:, 1].max(),
            b[:, 2].min(),
            b[:, 3].max(),
            b[:, 4].min(),
            b[:, 5].max(),
        )
    return Scene(screws=screws, housing=meshes, filament=geometry.get("filament"), bounds=bounds)
