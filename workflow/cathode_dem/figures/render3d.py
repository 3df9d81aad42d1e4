"""Off-screen pyvista renders of particles and extruder meshes, as RGB arrays.

Renders are drawn ``SUPERSAMPLE`` times larger and downsampled, then embedded in
matplotlib as image panels (``panels.image_panel``); everything else stays vector.
Particle types are ``1`` (AM) and ``2`` (BC), coloured with ``style.TYPE_COLOURS``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from cathode_dem.figures.extruder_scene import Scene
from cathode_dem.figures.style import TYPE_COLOURS
from cathode_dem.figures.views import View, set_camera
from cathode_dem.vocabulary import ATOM_TYPES, PARTICLE_TYPES

if TYPE_CHECKING:
    import pyvista as pv

MESH_COLOUR = "#B0B0B0"
#: Renders are drawn this many times larger, then downsampled (anti-aliasing).
SUPERSAMPLE = 2


def _content_box(image: np.ndarray, background: int = 255) -> tuple[int, int, int, int] | None:
    mask = np.any(image < background - 2, axis=2)
    if not mask.any():
        return None
    rows, cols = np.where(mask.any(axis=1))[0], np.where(mask.any(axis=0))[0]
    return rows[0], rows[-1] + 1, cols[0], cols[-1] + 1


def crop_together(images: Sequence[np.ndarray], margin: int = 4) -> list[np.ndarray]:
    """Crop the white border of same-sized renders by one common box, so scales stay equal."""
    boxes = [b for b in (_content_box(im) for im in images) if b is not None]
    if not boxes:
        return list(images)
    h, w = images[0].shape[:2]
    r0 = max(min(b[0] for b in boxes) - margin, 0)
    r1 = min(max(b[1] for b in boxes) + margin, h)
    c0 = max(min(b[2] for b in boxes) - margin, 0)
    c1 = min(max(b[3] for b in boxes) + margin, w)
    return [im[r0:r1, c0:c1] for im in images]


def _add_particles(plotter, x, types, radius) -> None:
    """Particles as shaded sphere impostors of their true radius (fast for 1e5 particles)."""
    import pyvista as pv

    x = np.asarray(x, dtype=float).reshape(-1, 3)
    types = np.asarray(types).reshape(-1)
    radius = np.asarray(radius, dtype=float).reshape(-1)
    for name in PARTICLE_TYPES:
        type_id = ATOM_TYPES[name]
        sel = types == type_id
        if not sel.any():
            continue
        cloud = pv.PolyData(x[sel])
        cloud["radius"] = radius[sel]
        actor = plotter.add_mesh(
            cloud,
            style="points_gaussian",
            render_points_as_spheres=True,
            emissive=False,
            color=TYPE_COLOURS[name],
        )
        actor.mapper.scale_array = "radius"
        actor.mapper.scale_factor = 1.0


def add_scene(
    plotter: pv.Plotter, scene: Scene | None, screw_angles: dict | None, housing_opacity: float
) -> None:
    """The screws (rotated by ``screw_angles``, radians) and the translucent housing meshes."""
    if scene is None:
        return
    angles = screw_angles or {}
    for name, screw in scene.screws.items():
        mesh = screw["mesh"]
        angle = float(angles.get(name, 0.0))
        if angle:
            mesh = mesh.rotate_vector(
                screw["axis"], math.degrees(angle), point=screw["origin"], inplace=False
            )
        plotter.add_mesh(mesh, color=MESH_COLOUR, smooth_shading=True, opacity=1.0)
    for mesh in scene.housing.values():
        if housing_opacity > 0:
            plotter.add_mesh(mesh, color=MESH_COLOUR, opacity=housing_opacity)


def make_plotter(size: tuple[int, int]) -> pv.Plotter:
    """An off-screen pyvista plotter with white background (``SUPERSAMPLE`` x ``size``)."""
    import pyvista as pv

    pv.OFF_SCREEN = True
    plotter = pv.Plotter(off_screen=True, window_size=[SUPERSAMPLE * s for s in size])
    plotter.set_background("white")
    plotter.enable_parallel_projection()
    return plotter


def screenshot(plotter: pv.Plotter, crop: bool = True) -> np.ndarray:
    """Render and return the RGB image (whitespace cropped), then close the plotter."""
    from PIL import Image

    image = np.asarray(plotter.screenshot(return_img=True))[..., :3]
    plotter.close()
    if SUPERSAMPLE > 1:
        h, w = image.shape[0] // SUPERSAMPLE, image.shape[1] // SUPERSAMPLE
        image = np.asarray(Image.fromarray(image).resize((w, h), Image.Resampling.LANCZOS))
    return crop_together([image])[0] if crop else image


def render_particles(
    x: np.ndarray,
    types: np.ndarray,
    radius: np.ndarray,
    view: View,
    scene: Scene | None = None,
    screw_angles: dict | None = None,
    size: tuple[int, int] = (1000, 800),
    housing_opacity: float = 0.12,
    crop: bool = False,
) -> np.ndarray:
    """Spheres coloured by type (with the extruder meshes if ``scene``) as an RGB array.

    Renders of one figure share ``view`` and ``size``; crop them with ``crop_together``.
    """
    plotter = make_plotter(size)
    add_scene(plotter, scene, screw_angles, housing_opacity)
    if len(np.asarray(x).reshape(-1, 3)):
        _add_particles(plotter, x, types, radius)
    set_camera(plotter, view, size)
    return screenshot(plotter, crop)


def snapshot_screw_angles(snap: dict) -> dict:
    """The screw angles (radians) of a snapshot record (snapshots.h5 keeps them as JSON)."""
    angles = snap.get("screw_angles")
    return json.loads(angles) if isinstance(angles, (str, bytes)) else (angles or {})


def render_snapshot(snap: dict, view: View, scene: Scene, size: tuple[int, int]) -> np.ndarray:
    """A snapshot's particles in the extruder, the screws turned to the snapshot's angles."""
    return render_particles(
        snap["x"], snap["type"], snap["radius"], view, scene, snapshot_screw_angles(snap), size=size
    )
