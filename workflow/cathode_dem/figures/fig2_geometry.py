"""Fig. 2: the scaled extruder (barrel, screws, inlets, outlet, filament) beside the particles.

Offscreen pyvista renders in parallel projection, so one scale bar holds for every
length in the view plane; the particles are spheres at the same scale.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pyvista as pv
from matplotlib.patches import Patch

from cathode_dem.figures import panels
from cathode_dem.figures.style import DOUBLE_COLUMN, TYPE_COLOURS, save_figure, use_style
from cathode_dem.io import read_json

pv.OFF_SCREEN = True

SCREW_COLOURS = {"screw_left": "#4d4d4d", "screw_right": "#7a7a7a"}
INLET_COLOURS = {"premix": "#009E73", "am": TYPE_COLOURS["AM"], "bc": TYPE_COLOURS["BC"]}
OUTLET_COLOUR = "#D55E00"
FILAMENT_COLOUR = "#56B4E9"
VIEW = np.array([0.55, -1.0, 0.35])


def _render(
    geometry_dir: Path,
    geo: dict,
    focus: np.ndarray,
    half_height: float,
    size: tuple[int, int],
    spheres: list[tuple[np.ndarray, float, str]],
) -> tuple[np.ndarray, float]:
    """Render all meshes (and spheres) around ``focus``; return the image and pixels per m."""
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.set_background("white")
    for name, file in geo["meshes"].items():
        mesh = pv.read(str(geometry_dir / file))
        if name in SCREW_COLOURS:
            plotter.add_mesh(mesh, color=SCREW_COLOURS[name], smooth_shading=False)
        elif name == "filament":
            plotter.add_mesh(mesh, color=FILAMENT_COLOUR, opacity=0.35)
        else:
            plotter.add_mesh(mesh, color=TYPE_COLOURS["wall"], opacity=0.18)
    plotter.add_mesh(pv.read(str(geometry_dir / geo["outlet_face"])), color=OUTLET_COLOUR)
    for key, inlet in geo["inlets"].items():
        if key != "premix":
            plotter.add_mesh(pv.read(str(geometry_dir / inlet["face"])), color=INLET_COLOURS[key])
    x0, x1, y0, y1, z0, z1 = geo["inlets"]["premix"]["block"]
    plotter.add_mesh(pv.Box((x0, x1, y0, y1, z0, z1)), color=INLET_COLOURS["premix"], opacity=0.12)
    for centre, radius, colour in spheres:
        plotter.add_mesh(pv.Sphere(radius=radius, center=centre, theta_resolution=24), color=colour)
    direction = VIEW / np.linalg.norm(VIEW)
    plotter.camera.focal_point = focus
    plotter.camera.position = focus + direction * 20.0 * half_height
    plotter.camera.up = (0.0, 0.0, 1.0)
    plotter.enable_parallel_projection()
    plotter.camera.parallel_scale = half_height
    plotter.camera.clipping_range = (1e-3 * half_height, 100.0 * half_height)
    image = plotter.screenshot(return_img=True)
    plotter.close()
    return image, size[1] / (2.0 * half_height)


def _scale_bar(ax: plt.Axes, image: np.ndarray, px_per_m: float) -> None:
    height, width = image.shape[:2]
    length = panels.nice_length(0.25 * width / px_per_m)
    bar = length * px_per_m
    x, y = 0.94 * width - bar, 0.97 * height
    ax.plot([x, x + bar], [y, y], color="black", lw=2.0, solid_capstyle="butt")
    ax.text(x + bar / 2, y - 0.02 * height, f"{length * 1e6:g} µm", ha="center", va="bottom")


def _table(ax: plt.Axes, geo: dict) -> None:
    s = geo["scaled"]

    def um(*keys: str) -> str:
        return " → ".join(f"{s[k] * 1e6:.4g}" for k in keys)

    rows = [
        ("Scale factor (lab → model)", f"{geo['scale_factor']:.3g}"),
        ("Outlet = filament diameter", um("outlet_diameter")),
        ("Filament length", um("filament_length")),
        ("Screw length modelled / full", f"{um('screw_length_modelled')} / {um('screw_length')}"),
        ("Flight-tip diameter, cut → tip", um("screw_tip_diameter_cut", "screw_tip_diameter_tip")),
        ("Root diameter, cut → tip", um("screw_root_diameter_cut", "screw_root_diameter_tip")),
        ("Pitch, cut → tip", um("pitch_cut", "pitch_tip")),
        ("Centre distance, cut → tip", um("centre_distance_cut", "centre_distance_tip")),
        ("Flight land width, feed → tip", um("flight_width_feed", "flight_width_tip")),
        ("Intermesh / barrel clearance", f"{um('intermesh_clearance')} / {um('barrel_clearance')}"),
        ("Die length", um("die_length")),
        ("Axis convergence (deg)", f"{s['convergence_angle_deg']:.2f}"),
        ("Rotation", f"{s['rotation']}-rotating"),
        ("Flight turns modelled", f"{s['flight_turns_modelled']:.1f}"),
        ("Free volume (m³)", f"{geo['volumes']['free_volume']:.3g}"),
        ("Wall triangles", f"{s['triangles_total']}"),
    ]
    ax.axis("off")
    table = ax.table(
        cellText=[[k, v] for k, v in rows],
        colLabels=["Dimension (µm unless stated)", "Value"],
        colLoc="left",
        cellLoc="left",
        loc="center",
        colWidths=[0.68, 0.32],
        bbox=[0.0, 0.0, 1.0, 1.0],
    )
    table.auto_set_font_size(False)
    table.set_fontsize(6)
    for (row, _), cell in table.get_celld().items():
        cell.set_linewidth(0.3)
        if row == 0:
            cell.set_text_props(weight="bold")


def render_fig2_geometry(
    geometry_dir: Path,
    pdf: Path,
    png: Path,
    am_diameter: float,
    bc_diameter: float,
    footnote: str | None = None,
) -> plt.Figure:
    """Fig. 2 from geometry.json and the STL meshes in ``geometry_dir``, saved as PDF and PNG.

    Returns the saved figure (closed; its axes, texts and data stay readable).
    """
    geometry_dir = Path(geometry_dir)
    geo = read_json(geometry_dir / "geometry.json")
    use_style()
    x0, x1, y0, y1, z0, z1 = geo["box"]
    whole_focus = np.array([0.0, 0.0, 0.5 * (z0 + z1)])
    whole, whole_px = _render(
        geometry_dir, geo, whole_focus, 0.5 * (z1 - z0), (700, 1200), spheres=[]
    )
    r_out, z_die = geo["filament"]["radius"], geo["scaled"]["z_die_top"]
    # left of the filament, labelled towards panel (a): to the right, panel (c)'s table
    # would cover the labels
    am_centre = np.array([-(r_out + 2.0 * am_diameter), 0.0, -2.0 * am_diameter])
    bc_centre = am_centre + np.array([0.0, 0.0, -2.0 * am_diameter])
    spheres = [
        (am_centre, 0.5 * am_diameter, TYPE_COLOURS["AM"]),
        (bc_centre, 0.5 * bc_diameter, TYPE_COLOURS["BC"]),
    ]
    z_end = -geo["filament"]["length"]
    zoom_focus = np.array([0.0, 0.0, 0.5 * (z_die + z_end)])
    zoom, zoom_px = _render(
        geometry_dir, geo, zoom_focus, 0.6 * (z_die - z_end), (700, 1200), spheres
    )

    fig = plt.figure(figsize=(DOUBLE_COLUMN, 3.8))
    grid = fig.add_gridspec(1, 3, width_ratios=[0.8, 0.8, 1.3], wspace=0.08)
    for k, (image, px, title) in enumerate(
        (
            (whole, whole_px, "(a) Extruder"),
            (zoom, zoom_px, "(b) Die, filament, particles"),
        )
    ):
        ax = fig.add_subplot(grid[0, k])
        ax.imshow(image)
        _scale_bar(ax, image, px)
        ax.set_title(title, loc="left")
        ax.axis("off")
    ax_b = fig.axes[1]
    view = VIEW / np.linalg.norm(VIEW)
    right = np.cross(-view, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, -view)
    height, width = zoom.shape[:2]
    for centre, label in ((am_centre, "AM"), (bc_centre, "BC")):
        rel = centre - zoom_focus
        px, py = width / 2 + rel @ right * zoom_px, height / 2 - rel @ up * zoom_px
        diameter = am_diameter if label == "AM" else bc_diameter
        ax_b.annotate(
            f"{label} {diameter * 1e6:g} µm",
            (px, py),
            xytext=(px - 0.06 * width, py),
            ha="right",
            va="center",
            color=TYPE_COLOURS[label],
            arrowprops={"arrowstyle": "-", "lw": 0.5, "color": TYPE_COLOURS[label]},
        )
    handles = [
        Patch(color=SCREW_COLOURS["screw_left"], label="screws"),
        Patch(color=TYPE_COLOURS["wall"], alpha=0.5, label="barrel, throat, die"),
        Patch(color=INLET_COLOURS["premix"], alpha=0.5, label="premix inlet"),
        Patch(color=INLET_COLOURS["am"], label="AM inlet"),
        Patch(color=INLET_COLOURS["bc"], label="BC inlet"),
        Patch(color=OUTLET_COLOUR, label="outlet face"),
        Patch(color=FILAMENT_COLOUR, alpha=0.5, label="filament section"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, bbox_to_anchor=(0.5, 0.02))
    ax_t = fig.add_subplot(grid[0, 2])
    _table(ax_t, geo)
    ax_t.set_title("(c) Scaled dimensions", loc="left")
    save_figure(fig, pdf, png, footnote=footnote)
    return fig
