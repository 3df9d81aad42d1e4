"""The die's walls as triangle meshes (barrel, cone, filament tube, lid, piston), written as
STL in LIGGGHTS's coordinates, and the simulation box around them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cathode_dem.geometry.meshcheck import Mesh, check_mesh
from cathode_dem.geometry.meshes import fan, grid_faces, oriented
from cathode_dem.geometry.stl import stl_text
from cathode_dem.invariance.configuration import Die
from cathode_dem.io import write_text

#: LIGGGHTS rejects a mesh whose coordinates span less than 1e-4 (all components
#: together): the die exit sits at this height in LIGGGHTS's coordinates, and every
#: height handed to or read from LIGGGHTS is shifted by it.
Z_OFFSET = 1.0e-3


def _tube(z: np.ndarray, r: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Structured surface of revolution: rings at heights ``z`` with radii ``r``, normals inward."""
    phi = 2.0 * math.pi * np.arange(n) / n
    pts = np.stack(
        [
            (r[:, None] * np.cos(phi)[None]).ravel(),
            (r[:, None] * np.sin(phi)[None]).ravel(),
            np.repeat(z, n),
        ],
        axis=1,
    )
    faces = grid_faces(np.arange(len(z) * n).reshape(len(z), n), pts, periodic=True)
    return pts, oriented(pts, faces, outward=False)


def _disc(radius: float, z: float, n: int, normal_up: bool) -> tuple[np.ndarray, np.ndarray]:
    """A flat disc: a fan of ``n`` triangles around its centre."""
    phi = 2.0 * math.pi * np.arange(n) / n
    ring = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.full(n, z)], axis=1)
    pts, faces = fan(np.array([0.0, 0.0, z]), ring)
    return pts, faces if normal_up else faces[:, ::-1]


def _rings(length: float, spacing: float) -> int:
    """Rings of a tube of ``length`` so that the axial spacing is at most ``spacing``."""
    return max(2, math.ceil(length / spacing)) + 1


def die_meshes(
    die: Die, z_barrel_top: float, z_piston: float, piston_clearance: float, closed: bool
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Barrel (cone top to ``z_barrel_top``), cone, piston disc at ``z_piston``, and either
    the filament tube (``closed=False``) or a lid closing the die exit (``closed=True``)."""
    n = die.segments_around
    around = 2.0 * math.pi / n
    out = {}
    z = np.linspace(
        die.cone_height, z_barrel_top, _rings(z_barrel_top - die.cone_height, around * die.r_barrel)
    )
    out["barrel"] = _tube(z, np.full(len(z), die.r_barrel), n)
    slant = math.hypot(die.cone_height, die.r_barrel - die.r_outlet)
    z = np.linspace(
        0.0, die.cone_height, _rings(slant, around * 0.5 * (die.r_barrel + die.r_outlet))
    )
    out["cone"] = _tube(z, die.radius_at(z), n)
    if closed:
        out["lid"] = _disc(die.r_outlet, 0.0, n, normal_up=True)
    else:
        z = np.linspace(
            -die.filament_length, 0.0, _rings(die.filament_length, around * die.r_outlet)
        )
        out["filament"] = _tube(z, np.full(len(z), die.r_outlet), n)
    out["piston"] = _disc(die.r_barrel - piston_clearance, z_piston, n, normal_up=False)
    return out


def write_meshes(meshes: dict[str, tuple[np.ndarray, np.ndarray]], outdir: Path) -> dict:
    """Check every mesh with the project's rules, write ASCII STL; return the statistics."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    stats = {}
    for name, (pts, faces) in meshes.items():
        s = check_mesh(Mesh(name, pts, faces))
        stats[name] = {"triangles": len(faces), **{k: v for k, v in s.items() if k != "name"}}
        shifted = pts + np.array([0.0, 0.0, Z_OFFSET])
        write_text(outdir / f"{name}.stl", stl_text(name, shifted, faces))
    return stats


def simulation_box(die: Die, z_top: float, margin: float = 2e-6) -> list[float]:
    """Simulation box (LIGGGHTS coordinates): particles whose centres are one AM diameter
    past the filament's end leave it and are lost."""
    half = die.r_barrel + margin
    zlo = -die.filament_length - 10e-6 - margin
    return [-half, half, -half, half, zlo + Z_OFFSET, z_top + margin + Z_OFFSET]
