"""Supporting movies (animated GIF, pillow): the extruder filling and the path of two particles.

One frame per snapshot, rendered off screen with the screws at their snapshot
angles. The tracked particles are the AM and the BC particle that got farthest
downstream (along the filament axis) and, among equals, entered first.
"""

from __future__ import annotations

import json
import os
import textwrap
from collections.abc import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from cathode_dem.io import atomic_path
from cathode_dem.plotting import common
from cathode_dem.plotting.style import TYPE_COLOURS
from cathode_dem.snapshots import read_snapshot, snapshot_count

PathLike = str | os.PathLike[str]
FRAME_SIZE = (600, 900)


def _font(size: int) -> ImageFont.FreeTypeFont:
    from matplotlib import font_manager

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)


def annotate(frame: np.ndarray, lines: Sequence[str]) -> Image.Image:
    """The frame with a white strip of text lines on top."""
    font = _font(16)
    width = max(20, frame.shape[1] // 9)
    lines = [part for line in lines for part in (textwrap.wrap(line, width) or [""])]
    strip = 8 + 22 * len(lines)
    image = Image.new("RGB", (frame.shape[1], frame.shape[0] + strip), "white")
    image.paste(Image.fromarray(frame), (0, strip))
    draw = ImageDraw.Draw(image)
    for k, line in enumerate(lines):
        draw.text((8, 4 + 22 * k), line, fill="black", font=font)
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


def _angles(snap: dict) -> dict:
    angles = snap.get("screw_angles")
    return json.loads(angles) if isinstance(angles, (str, bytes)) else (angles or {})


def render_filling_movie(
    snapshots: PathLike, geometry_json: PathLike, case: dict, gif: PathLike, frame_ms: int = 150
) -> None:
    """The extruder contents at every snapshot, coloured by type."""
    scene = common.load_scene(geometry_json)
    view = common.extruder_view(scene)
    frames, notes = [], []
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        frames.append(
            common.render_particles(
                snap["x"], snap["type"], snap["radius"], view, scene, _angles(snap), size=FRAME_SIZE
            )
        )
        n_am = int(np.sum(snap["type"] == common.TYPE_IDS["AM"]))
        n_bc = int(np.sum(snap["type"] == common.TYPE_IDS["BC"]))
        notes.append(f"t = {float(snap['time']) * 1e3:.2f} ms   AM {n_am}   BC {n_bc}")
    frames = common.crop_together(frames)
    title = common.case_label(case)
    write_gif([annotate(f, [title, n]) for f, n in zip(frames, notes, strict=True)], gif, frame_ms)


def track_candidates(snapshots: PathLike, filament: dict) -> dict[str, int]:
    """Id of the AM and of the BC particle to follow (farthest downstream, then earliest)."""
    origin = np.asarray(filament["origin"], dtype=float)
    axis = np.asarray(filament["axis"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    best: dict[int, tuple[float, int]] = {}
    types: dict[int, int] = {}
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        s = (snap["x"] - origin) @ axis
        for pid, t, si in zip(snap["id"].tolist(), snap["type"].tolist(), s.tolist(), strict=True):
            if pid not in best:
                best[pid] = (si, index)
                types[pid] = t
            elif si > best[pid][0]:
                best[pid] = (si, best[pid][1])
    chosen = {}
    for name, type_id in common.TYPE_IDS.items():
        ids = [p for p, t in types.items() if t == type_id]
        if ids:
            chosen[name] = max(ids, key=lambda p: (best[p][0], -best[p][1], -p))
    return chosen


def render_trajectory_movie(
    snapshots: PathLike, geometry_json: PathLike, case: dict, gif: PathLike, frame_ms: int = 150
) -> dict[str, int]:
    """Follow one AM and one BC particle through the extruder; returns their ids."""
    import pyvista as pv

    from cathode_dem.io import read_json

    scene = common.load_scene(geometry_json)
    view = common.extruder_view(scene)
    tracked = track_candidates(snapshots, read_json(geometry_json)["filament"])
    trails: dict[str, list[np.ndarray]] = {name: [] for name in tracked}
    frames, notes = [], []
    for index in range(snapshot_count(snapshots)):
        snap = read_snapshot(snapshots, index)
        plotter = common.make_plotter(FRAME_SIZE)
        common.add_scene(plotter, scene, _angles(snap), housing_opacity=0.08)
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
        common.set_camera(plotter, view)
        frames.append(common.screenshot(plotter, crop=False))
        notes.append(f"t = {float(snap['time']) * 1e3:.2f} ms   " + ",  ".join(status))
    frames = common.crop_together(frames)
    title = common.case_label(case) + ": one AM and one BC particle"
    write_gif([annotate(f, [title, n]) for f, n in zip(frames, notes, strict=True)], gif, frame_ms)
    return tracked
