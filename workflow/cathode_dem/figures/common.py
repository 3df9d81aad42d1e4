"""Helpers every figure shares: case labels and colours, 3D particle renders, bar panels.

3D views are rendered off screen with pyvista (``pv.OFF_SCREEN``) into an RGB
array and embedded in matplotlib as an image panel; everything else stays vector.
Particle types are ``1`` (AM) and ``2`` (BC), coloured with ``style.TYPE_COLOURS``.
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Patch

from cathode_dem.figures.style import SINGLE_COLUMN, TYPE_COLOURS, save_figure, use_style
from cathode_dem.io import read_json
from cathode_dem.vocabulary import ATOM_TYPES, PARTICLE_TYPES

#: Colours of cases (Okabe-Ito and Tol, colour-blind safe, never the AM or BC colour).
CASE_PALETTE = ("#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#882255", "#999933")
#: Line styles, markers and hatches of the cases within one figure (distinct without colour).
CASE_LINESTYLES = ("-", "--", ":", "-.")
CASE_MARKERS = ("o", "s", "^", "D", "v", "P")
CASE_HATCHES = ("", "//", "..", "xx", "\\\\", "++")
#: Partial RDF pairs: colour and line style (distinct without colour, too).
PAIR_STYLES = {
    "AM-AM": {"color": TYPE_COLOURS["AM"], "linestyle": "-"},
    "AM-BC": {"color": "#009E73", "linestyle": "--"},
    "BC-BC": {"color": TYPE_COLOURS["BC"], "linestyle": ":"},
}
#: Property keys of properties/{case}.json -> (axis label with unit, log scale).
PROPERTY_LABELS = {
    "porosity": ("Porosity (–)", False),
    "electrical_conductivity": ("Conductivity $\\sigma$ (S m$^{-1}$)", True),
    "effective_diffusivity": ("$D_\\mathrm{eff}/D_0$ (–)", False),
    "tortuosity_factor": ("Tortuosity factor (–)", False),
    "macmullin_number": ("MacMullin number (–)", False),
    "bc_coordination_number": ("Mean BC-BC coordination (–)", False),
}
#: The four properties of Figs. 5 and 6, in panel order.
FILAMENT_PROPERTIES = (
    "porosity",
    "electrical_conductivity",
    "effective_diffusivity",
    "tortuosity_factor",
)
MESH_COLOUR = "#B0B0B0"


def case_label(case: dict, width: int | None = None) -> str:
    """``"C: description"`` from a case-matrix entry, wrapped to ``width`` characters."""
    label = f"{case['case']}: {case['description']}" if case.get("description") else case["case"]
    return textwrap.fill(label, width) if width else label


def number(value) -> float:
    """``float(value)``, NaN for a missing or non-numeric value (a property left empty)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def case_colour(name: str, all_names: Sequence[str]) -> str:
    """The colour of a case: fixed by its position in the case matrix, the same in every figure."""
    names = list(all_names)
    index = names.index(name) if name in names else len(names)
    return CASE_PALETTE[index % len(CASE_PALETTE)]


def type_legend_handles() -> list[Patch]:
    """Legend patches for AM and BC particles."""
    return [Patch(facecolor=TYPE_COLOURS[t], label=t) for t in ("AM", "BC")]


# ---------------------------------------------------------------------- 3D views


@dataclass
class View:
    """A camera: look along ``direction`` (towards the scene), ``up`` on screen, fit ``bounds``."""

    direction: tuple[float, float, float] = (-1.0, -1.0, -1.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    bounds: tuple[float, ...] | None = None
    zoom: float = 1.0


@dataclass
class Scene:
    """The extruder meshes of ``geometry.json`` (screws rotate with the snapshot angles)."""

    screws: dict[str, dict] = field(default_factory=dict)
    housing: dict[str, object] = field(default_factory=dict)
    filament: dict | None = None
    bounds: tuple[float, ...] | None = None


def _normal(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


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
        boxes.append(_cylinder_bounds(geometry["filament"]))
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


def extruder_view(scene: Scene, zoom: float = 1.0) -> View:
    """Look at the extruder across the plane of the two screw axes, slightly from above."""
    axes = [_normal(s["axis"]) for s in scene.screws.values()]
    if len(axes) >= 2:
        mean_axis = _normal(axes[0] + axes[1])
        origins = [np.asarray(s["origin"], dtype=float) for s in scene.screws.values()]
        across = origins[1] - origins[0]
        across = across - across.dot(mean_axis) * mean_axis
        normal = np.cross(mean_axis, across if np.linalg.norm(across) > 0 else axes[1])
        if np.linalg.norm(normal) < 1e-12:
            normal = np.cross(mean_axis, [0.0, 0.0, 1.0])
        normal = _normal(normal)
        if normal[2] > 0:
            normal = -normal
        direction = _normal(normal + 0.35 * _normal(np.cross(normal, mean_axis)))
        return View(tuple(direction), tuple(_screen_up(direction, mean_axis)), scene.bounds, zoom)
    return View(bounds=scene.bounds, zoom=zoom)


def _screen_up(direction: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """World +z as seen on screen, or ``fallback`` rotated into the screen if z is the view axis."""
    z = np.array([0.0, 0.0, 1.0])
    up = z - z.dot(direction) * direction
    if np.linalg.norm(up) < 0.3:
        up = np.cross(direction, fallback)
    return _normal(up)


def _cylinder_bounds(cylinder: dict) -> tuple[float, ...]:
    origin = np.asarray(cylinder["origin"], dtype=float)
    end = origin + _normal(cylinder["axis"]) * float(cylinder["length"])
    r = float(cylinder["radius"])
    lo, hi = np.minimum(origin, end) - r, np.maximum(origin, end) + r
    return (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])


def section_view(cylinder: dict, zoom: float = 1.0) -> View:
    """Look at the filament section from the side, its axis horizontal, a little from above."""
    from cathode_dem.section.filament import cylinder_frame

    e0, e1, e2 = cylinder_frame(cylinder)
    direction = _normal(-e1 - 0.35 * e2)
    bounds = _cylinder_bounds(cylinder)
    up = e2 - e2.dot(direction) * direction
    return View(tuple(direction), tuple(_normal(up)), bounds, zoom)


def snapshot_times(path: str | os.PathLike[str]) -> np.ndarray:
    """Simulated time of every snapshot in a ``snapshots.h5`` store (attributes only)."""
    import h5py

    with h5py.File(path, "r") as f:
        group = f["snapshots"]
        return np.array([float(group[name].attrs["time"]) for name in sorted(group)])


def nearest_index(times: Sequence[float], time: float) -> int:
    """Index of the time closest to ``time``."""
    return int(np.argmin(np.abs(np.asarray(times, dtype=float) - float(time))))


def panel_letter(ax: plt.Axes, letter: str) -> None:
    """A bold panel letter ``(a)`` outside the upper left corner of a plot."""
    ax.text(
        -0.02,
        1.02,
        f"({letter})",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontweight="bold",
        fontsize=8,
    )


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


def add_scene(plotter, scene: Scene | None, screw_angles: dict | None, housing_opacity: float):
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


#: Renders are drawn this many times larger, then downsampled (anti-aliasing).
SUPERSAMPLE = 2


def make_plotter(size: tuple[int, int]):
    """An off-screen pyvista plotter with white background (``SUPERSAMPLE`` x ``size``)."""
    import pyvista as pv

    pv.OFF_SCREEN = True
    plotter = pv.Plotter(off_screen=True, window_size=[SUPERSAMPLE * s for s in size])
    plotter.set_background("white")
    plotter.enable_parallel_projection()
    return plotter


def _fit(view: View, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Focal point, unit direction and up, and the parallel scale that fits ``view.bounds``."""
    d = _normal(view.direction)
    up = np.asarray(view.up, dtype=float)
    up = _normal(up - up.dot(d) * d)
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


def set_camera(plotter, view: View, size: tuple[int, int]) -> None:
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


def nice_length(target: float) -> float:
    """The largest of 1, 2, 5 x 10^k not above ``target`` (a scale-bar length)."""
    exponent = 10.0 ** np.floor(np.log10(target))
    return max(m * exponent for m in (1.0, 2.0, 5.0) if m * exponent <= target)


def screenshot(plotter, crop: bool = True) -> np.ndarray:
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
    screw_angles: dict | str | None = None,
    size: tuple[int, int] = (1000, 800),
    housing_opacity: float = 0.12,
    crop: bool = False,
) -> np.ndarray:
    """Spheres coloured by type (with the extruder meshes if ``scene``) as an RGB array.

    Renders of one figure share ``view`` and ``size``; crop them with ``crop_together``.
    """
    import json

    if isinstance(screw_angles, (str, bytes)):
        screw_angles = json.loads(screw_angles)
    plotter = make_plotter(size)
    add_scene(plotter, scene, screw_angles, housing_opacity)
    if len(np.asarray(x).reshape(-1, 3)):
        _add_particles(plotter, x, types, radius)
    set_camera(plotter, view, size)
    return screenshot(plotter, crop)


# ---------------------------------------------------------------------- panels


def image_height(images: Sequence[np.ndarray], width: float, limit: float) -> float:
    """Height (in) that shows the tallest of ``images`` at ``width`` (in), at most ``limit``."""
    aspect = max(im.shape[0] / im.shape[1] for im in images)
    return min(width * aspect, limit)


def image_panel(
    ax: plt.Axes,
    image: np.ndarray,
    title: str | None = None,
    letter: str | None = None,
    px_per_m: float | None = None,
    bar_fraction: float = 0.3,
    show_bar: bool = True,
) -> None:
    """Show a render without axes: title with panel letter above, scale bar in a strip below.

    With ``show_bar=False`` the strip stays (panels keep one size) but is left empty.
    """
    strip = 0
    if px_per_m:
        strip = max(int(0.09 * image.shape[0]), int(0.12 * image.shape[1]), 24)
        image = np.concatenate([image, np.full((strip, *image.shape[1:]), 255, image.dtype)])
    ax.imshow(image, interpolation="antialiased")
    ax.set_axis_off()
    head = " ".join(p for p in (f"({letter})" if letter else None, title) if p)
    if head:
        ax.set_title(head)
    if px_per_m and show_bar:
        h, w = image.shape[:2]
        length = nice_length(bar_fraction * w / px_per_m)
        px = length * px_per_m
        x1, y = w - 2, h - 0.4 * strip
        ax.plot([x1 - px, x1], [y, y], color="black", linewidth=1.5, solid_capstyle="butt")
        ax.text(x1 - px - 0.02 * w, y, f"{length * 1e6:g} µm", ha="right", va="center", fontsize=7)


def bar_panel(
    ax: plt.Axes,
    names: Sequence[str],
    values: Sequence[float],
    colours: Sequence[str],
    ylabel: str,
    log: bool = False,
    relative: bool = True,
) -> None:
    """Bars of one property per case, labelled relative to the first (``relative``).

    Bars are labelled with their values instead when the first is zero or missing;
    ``log`` asks for a log axis, used when the values span more than a decade.
    """
    values = np.asarray(values, dtype=float)
    positions = np.arange(len(values))
    finite = np.isfinite(values)
    hatches = [CASE_HATCHES[k % len(CASE_HATCHES)] for k in range(len(values))]
    for p in positions[finite]:
        ax.bar(
            p,
            values[p],
            color=colours[p],
            hatch=hatches[p],
            edgecolor="white",
            width=0.6,
            linewidth=0,
            hatch_linewidth=0.6,
        )
    ax.set_xticks(positions, list(names))
    ax.set_ylabel(ylabel)
    positive = values[finite][values[finite] > 0]
    if log and positive.size == finite.sum() > 1 and positive.max() > 10 * positive.min():
        ax.set_yscale("log")
    else:
        top = np.max(np.abs(values[finite]), initial=0.0)
        if np.all(values[finite] >= 0):
            ax.set_ylim(0.0, 1.18 * top if top > 0 else 1.0)
    ratio = relative and len(values) > 1 and finite[0] and values[0] != 0
    for p, v in zip(positions, values, strict=True):
        if not np.isfinite(v):
            text, y = "n/a", 0.0
        elif ratio:
            text, y = (f"×{v / values[0]:.3g}" if p else "ref."), v
        else:
            text, y = f"{v:.3g}", v
        ax.annotate(
            text,
            (p, max(y, 0.0) if ax.get_yscale() == "linear" else y),
            xytext=(0, 1.5),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=7,
        )


def placeholder_figure(
    pdf: str | os.PathLike[str], png: str | os.PathLike[str], title: str, message: str
) -> plt.Figure:
    """A small figure that states why a figure has nothing to show (so the target exists).

    Returns the saved figure (closed).
    """
    use_style()
    fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 1.2))
    ax.set_axis_off()
    ax.text(0.5, 0.65, title, ha="center", va="center", fontweight="bold", transform=ax.transAxes)
    ax.text(0.5, 0.3, textwrap.fill(message, 60), ha="center", va="center", transform=ax.transAxes)
    save_figure(fig, pdf, png)
    return fig
