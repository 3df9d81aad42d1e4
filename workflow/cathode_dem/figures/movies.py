"""Supporting movies (animated GIF, pillow): the extruder filling and the path of two particles.

One frame per snapshot, rendered off screen with the screws at their snapshot
angles. The tracked particles are the AM and the BC particle that got farthest
downstream (along the filament axis) and, among equals, entered first.
"""

from __future__ import annotations

import os
import textwrap
from collections.abc import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from cathode_dem.figures import case_styles, extruder_scene, render3d, views
from cathode_dem.figures.style import TYPE_COLOURS
from cathode_dem.io import atomic_path
from cathode_dem.simulate.snapshots import read_snapshot, snapshot_count
from cathode_dem.vocabulary import ATOM_TYPES, PARTICLE_TYPES

PathLike = str | os.PathLike[str]
FRAME_SIZE = (600, 900)


def _font(size: int) -> ImageFont.FreeTypeFont:
    from matplotlib import font_manager

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)


def annotate(frame: np.ndarray, lines: Sequence[str], min_width: int = 480) -> Image.Image:
    """The frame (centred, at least ``min_width`` wide) under a white strip of text lines."""
    font = _font(15)
    width = max(min_width, frame.shape[1])
    lines = [part for line in lines for part in (textwrap.wrap(line, width // 9) or [""])]
    strip = 8 + 21 * len(lines)
    image = Image.new("RGB", (width, frame.shape[0] + strip), "white")
    image.paste(Image.fromarray(frame), ((width - frame.shape[1]) // 2, strip))
    draw = ImageDraw.Draw(image)
    for k, line in enumerate(lines):
        draw.text((8, 4 + 21 * k), line, fill="black", font=font)
    return image


def write_gif(frames: Sequence[Image.Image], path: PathLike, frame_ms: int = 150) -> None:
    """An endlessly looping GIF, written atomically."""
    if not frames:
        raise ValueError(f"{path}: no frames")
    with atomic_path(path) as tmp:
        frames[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=list(frames[1:]),
            duration=frame_ms,
            loop=0,
            optimize=True,
        )


def render_filling_movie(
    snapshots: PathLike, geometry_json: PathLike, case: dict, gif: PathLike, frame_ms: int = 150
) -> None:
    """The extruder contents at every snapshot, coloured by type."""
    scene = extruder_scene.load_scene(geometry_json)
    view = views.extruder_view(scene)
    frames, notes = [], []
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        frames.append(render3d.render_snapshot(snap, view, scene, FRAME_SIZE))
        n_am = int(np.sum(snap["type"] == ATOM_TYPES["AM"]))
        n_bc = int(np.sum(snap["type"] == ATOM_TYPES["BC"]))
        notes.append(f"t = {float(snap['time']) * 1e3:.2f} ms   AM {n_am}   BC {n_bc}")
    frames = render3d.crop_together(frames)
    title = case_styles.case_label(case)
    write_gif([annotate(f, [title, n]) for f, n in zip(frames, notes, strict=True)], gif, frame_ms)


def _corners(block: Sequence[float]) -> np.ndarray:
    x0, x1, y0, y1, z0, z1 = block
    return np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])


def track_candidates(snapshots: PathLike, geometry: dict) -> dict[str, int]:
    """Id of the AM and of the BC particle to follow.

    Candidates are particles first seen near the feed: upstream of the inlet
    blocks' lowest point plus a quarter of the way from there to the die outlet
    (not those placed in the filament at the start). Of these, the one that got
    farthest along the filament axis wins, then the earliest seen.
    """
    filament = geometry["filament"]
    origin = np.asarray(filament["origin"], dtype=float)
    axis = np.asarray(filament["axis"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    blocks = [b["block"] for b in (geometry.get("inlets") or {}).values() if "block" in b]
    feed = max(float(((_corners(b) - origin) @ axis).max()) for b in blocks) if blocks else 0.0
    threshold = 0.75 * feed if feed < 0 else 0.0
    first: dict[int, tuple[float, int]] = {}
    reach: dict[int, float] = {}
    types: dict[int, int] = {}
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        s = (snap["x"] - origin) @ axis
        for pid, t, si in zip(snap["id"].tolist(), snap["type"].tolist(), s.tolist(), strict=True):
            if pid not in first:
                first[pid], reach[pid], types[pid] = (si, index), si, t
            elif si > reach[pid]:
                reach[pid] = si
    chosen = {}
    for name in PARTICLE_TYPES:
        type_id = ATOM_TYPES[name]
        ids = [p for p, t in types.items() if t == type_id]
        fed = [p for p in ids if first[p][0] <= threshold]
        if fed or ids:
            chosen[name] = max(fed or ids, key=lambda p: (reach[p], -first[p][1], -p))
    return chosen


def render_trajectory_movie(
    snapshots: PathLike, geometry_json: PathLike, case: dict, gif: PathLike, frame_ms: int = 150
) -> dict[str, int]:
    """Follow one AM and one BC particle through the extruder; returns their ids."""
    import pyvista as pv

    from cathode_dem.io import read_json

    scene = extruder_scene.load_scene(geometry_json)
    view = views.extruder_view(scene)
    tracked = track_candidates(snapshots, read_json(geometry_json))
    trails: dict[str, list[np.ndarray]] = {name: [] for name in tracked}
    frames, notes = [], []
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        plotter = render3d.make_plotter(FRAME_SIZE)
        render3d.add_scene(
            plotter, scene, render3d.snapshot_screw_angles(snap), housing_opacity=0.08
        )
        if len(snap["x"]):
            plotter.add_mesh(
                pv.PolyData(snap["x"]),
                color="#999999",
                opacity=0.25,
                point_size=2,
                render_points_as_spheres=False,
            )
        status = []
        for name, pid in tracked.items():
            hit = np.nonzero(snap["id"] == pid)[0]
            if hit.size:
                trails[name].append(snap["x"][hit[0]])
                radius = float(snap["radius"][hit[0]])
                plotter.add_mesh(
                    pv.Sphere(radius=2.0 * radius, center=snap["x"][hit[0]]),
                    color=TYPE_COLOURS[name],
                    smooth_shading=True,
                )
            status.append(f"{name} #{pid}" + ("" if hit.size else " (left)"))
            if len(trails[name]) >= 2:
                line = pv.lines_from_points(np.asarray(trails[name]))
                plotter.add_mesh(line, color=TYPE_COLOURS[name], line_width=3)
        views.set_camera(plotter, view, FRAME_SIZE)
        frames.append(render3d.screenshot(plotter, crop=False))
        notes.append(f"t = {float(snap['time']) * 1e3:.2f} ms   " + ",  ".join(status))
    frames = render3d.crop_together(frames)
    title = case_styles.case_label(case) + ": one AM and one BC particle"
    write_gif([annotate(f, [title, n]) for f, n in zip(frames, notes, strict=True)], gif, frame_ms)
    return tracked
