"""Cameras of the 3D views: where they look from, the bounds they fit, pixels per metre.

Every view is a parallel projection, so one scale bar holds for the whole render.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cathode_dem.figures.extruder_scene import Scene, cylinder_bounds, unit_vector

if TYPE_CHECKING:
    import pyvista as pv


@dataclass
class View:
    """A camera: look along ``direction`` (towards the scene), ``up`` on screen, fit ``bounds``."""

    direction: tuple[float, float, float] = (-1.0, -1.0, -1.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    bounds: tuple[float, ...] | None = None
    zoom: float = 1.0


def extruder_view(scene: Scene, zoom: float = 1.0) -> View:
    """Look at the extruder across the plane of the two screw axes, slightly from above."""
    axes = [unit_vector(s["axis"]) for s in scene.screws.values()]
    if len(axes) >= 2:
        mean_axis = unit_vector(axes[0] + axes[1])
        origins = [np.asarray(s["origin"], dtype=float) for s in scene.screws.values()]
        across = origins[1] - origins[0]
        across = across - across.dot(mean_axis) * mean_axis
        normal = np.cross(mean_axis, across if np.linalg.norm(across) > 0 else axes[1])
        if np.linalg.norm(normal) < 1e-12:
            normal = np.cross(mean_axis, [0.0, 0.0, 1.0])
        normal = unit_vector(normal)
        if normal[2] > 0:
            normal = -normal
        direction = unit_vector(normal + 0.35 * unit_vector(np.cross(normal, mean_axis)))
        return View(tuple(direction), tuple(_screen_up(direction, mean_axis)), scene.bounds, zoom)
    return View(bounds=scene.bounds, zoom=zoom)


def _screen_up(direction: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """World +z as seen on screen, or ``fallback`` rotated into the screen if z is the view axis."""
    z = np.array([0.0, 0.0, 1.0])
    up = z - z.dot(direction) * direction
    if np.linalg.norm(up) < 0.3:
        up = np.cross(direction, fallback)
    return unit_vector(up)


def section_view(cylinder: dict, zoom: float = 1.0) -> View:
    """Look at the filament section from the side, its axis horizontal, a little from above."""
    from cathode_dem.section.filament import cylinder_frame

    e0, e1, e2 = cylinder_frame(cylinder)
    direction = unit_vector(-e1 - 0.35 * e2)
    bounds = cylinder_bounds(cylinder)
    up = e2 - e2.dot(direction) * direction
    return View(tuple(direction), tuple(unit_vector(up)), bounds, zoom)


def _fit(view: View, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Focal point, unit direction and up, and the parallel scale that fits ``view.bounds``."""
    d = unit_vector(view.direction)
    up = np.asarray(view.up, dtype=float)
    up = unit_vector(up - up.dot(d) * d)
    right = np.cross(d, up)
    b = np.asarray(view.bounds, dtype=float)
    corners = np.array([[x, y, z] for x in b[0:2] for y in b[2:4] for z in b[4:6]])
    focal = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    half_h = np.abs((corners - focal) @ up).max()
    half_w = np.abs((corners - focal) @ right).max()
    scale = 1.02 * max(half_h, half_w * size[1] / size[0]) / view.zoom
    return focal, d, up, scale


def pixels_per_metre(view: View, size: tuple[int, int]) -> float | None:
    """Image pixels per metre of a render of ``view`` at ``size`` (None without bounds)."""
    if view.bounds is None:
        return None
    return size[1] / (2.0 * _fit(view, size)[3])


def set_camera(plotter: pv.Plotter, view: View, size: tuple[int, int]) -> None:
    """Parallel projection along ``view.direction``, fitted to its bounds (or the scene's)."""
    if view.bounds is None:
        plotter.view_vector([-c for c in view.direction], viewup=list(view.up), render=False)
        plotter.reset_camera(render=False)
        plotter.camera.zoom(view.zoom)
        return
    focal, d, up, scale = _fit(view, size)
    b = np.asarray(view.bounds, dtype=float)
    distance = 4.0 * float(np.linalg.norm(b[1::2] - b[0::2])) + 1e-12
    camera = plotter.camera
    camera.focal_point = tuple(focal)
    camera.position = tuple(focal - d * distance)
    camera.up = tuple(up)
    camera.parallel_projection = True
    camera.parallel_scale = scale
    plotter.renderer.ResetCameraClippingRange()
