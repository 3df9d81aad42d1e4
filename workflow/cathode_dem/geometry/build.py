"""Parametric conical twin-screw extruder: lab dimensions -> scaled, validated STL + geometry.json.

The machine stands vertical: feed throat on top, two intermeshing conical screws whose
axes converge downward, a die narrowing to the outlet at z = 0 and the filament
section below along -z. Every surface is its own structured grid (no boolean
unions): LIGGGHTS aborted on the slivers unions produce, and grids keep the
triangle count, which sets the LIGGGHTS cost, small.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from cathode_dem.config import yaml_text_hint
from cathode_dem.geometry.meshcheck import (
    GeometryError,
    Mesh,
    MeshRules,
    RotatingMesh,
    check_in_box,
    check_mesh,
    check_screw_clearances,
)
from cathode_dem.io import write_json, write_text
from cathode_dem.vocabulary import FEEDING_INLETS

#: Lab parameters that are lengths (m); all are multiplied by the scale factor.
LENGTH_KEYS = (
    "screw_length",
    "screw_tip_diameter_feed",
    "screw_tip_diameter_tip",
    "screw_root_diameter_feed",
    "screw_root_diameter_tip",
    "pitch_feed",
    "pitch_tip",
    "flight_width_feed",
    "flight_width_tip",
    "intermesh_clearance",
    "barrel_clearance",
    "tip_gap",
    "die_length",
    "outlet_diameter",
    "throat_height",
)
OTHER_KEYS = ("flight_starts", "flank_angle_deg", "rotation", "left_sense")

#: Mesh resolution at the default (a few thousand triangles for the whole extruder).
DEFAULT_RESOLUTION = {
    "segments_per_turn": 16,  # screw grid columns per revolution
    "root_segments": 2,  # screw grid rows across the channel root, per flight pitch
    "barrel_segments": 32,  # barrel grid columns per revolution of one lobe
    "barrel_axial_segments": 16,  # barrel rows, graded with the cone radius
    "throat_axial_segments": 4,
    "die_segments": 32,  # around the die (multiple of 4: the cusps are grid nodes)
    "die_axial_segments": 6,
    "filament_segments": 24,
    "filament_axial_segments": 6,
}
#: Top end of the modelled screws: a cone about the screw axis, apex up, so that powder
#: fed from the throat slides off into the flight channel instead of resting on a cut face.
#: Half-angle from the axis; its flank must stand at least TOP_CONE_MIN_FLANK_DEG from the
#: horizontal on the side the axis tilt flattens (steeper than any angle of repose).
TOP_CONE_HALF_ANGLE_DEG = 25.0
TOP_CONE_MIN_FLANK_DEG = 60.0
#: By default the apex rises at most this share of the throat height above the cut plane;
#: a cone taller than that is lowered into the cut length (inlet blocks keep the rest).
TOP_CONE_MAX_THROAT_SHARE = 0.5
#: Under the cone the flight ends where its height falls below this share of the
#: channel depth (lower, its land rows would crowd the flank foot into slivers).
TOP_CONE_FLIGHT_END_HEIGHT = 0.3
WALL_MESHES = ("barrel", "die", "throat", "lid", "filament")
SCREWS = ("screw_left", "screw_right")
#: The inlets each feeding strategy feeds through, as geometry.json lists them.
FEEDING_STRATEGIES = {
    strategy: list(dict.fromkeys(inlets.values())) for strategy, inlets in FEEDING_INLETS.items()
}


# -- parameters ------------------------------------------------------------------------


def _validate_lab(lab: dict) -> dict:
    allowed = (*LENGTH_KEYS, *OTHER_KEYS)
    unknown = [k for k in lab if k not in allowed]
    if unknown:
        raise GeometryError(
            f"unknown lab parameter {', '.join(map(repr, unknown))}; allowed: {', '.join(allowed)}"
        )
    missing = [k for k in allowed if k not in lab]
    if missing:
        raise GeometryError(f"missing lab parameter {', '.join(map(repr, missing))}")
    out = {}
    for k in LENGTH_KEYS:
        v = lab[k]
        if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
            raise GeometryError(
                f"lab parameter {k} = {v!r}: must be a positive length in m{yaml_text_hint(v)}"
            )
        out[k] = float(v)
    starts = lab["flight_starts"]
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise GeometryError(f"lab parameter flight_starts = {starts!r}: must be an integer >= 1")
    angle = lab["flank_angle_deg"]
    if isinstance(angle, bool) or not isinstance(angle, int | float) or not 0 <= angle < 45:
        raise GeometryError(f"lab parameter flank_angle_deg = {angle!r}: must be in [0, 45)")
    if lab["rotation"] not in ("co", "counter"):
        raise GeometryError(f"lab parameter rotation = {lab['rotation']!r}: 'co' or 'counter'")
    if lab["left_sense"] not in (1, -1):
        raise GeometryError(f"lab parameter left_sense = {lab['left_sense']!r}: +1 or -1")
    out.update(
        flight_starts=starts,
        flank_angle_deg=float(angle),
        rotation=lab["rotation"],
        left_sense=int(lab["left_sense"]),
    )
    for end in ("feed", "tip"):
        tip, root = out[f"screw_tip_diameter_{end}"], out[f"screw_root_diameter_{end}"]
        if root + out["intermesh_clearance"] * 2 >= tip:
            raise GeometryError(
                f"lab parameters: screw_root_diameter_{end} = {root!r} plus twice "
                f"intermesh_clearance must stay below screw_tip_diameter_{end} = {tip!r} "
                "(the screws would not intermesh)"
            )
        depth = 0.5 * (tip - root)
        land = out[f"flight_width_{end}"] + 2 * depth * math.tan(math.radians(angle))
        if land >= 0.8 * out[f"pitch_{end}"]:
            raise GeometryError(
                f"lab parameters: flight_width_{end} plus both flanks ({land!r} m) leaves no "
                f"channel in pitch_{end} = {out[f'pitch_{end}']!r}"
            )
    return out


def load_lab_parameters(path: Path) -> dict:
    """Read and validate the lab-scale extruder parameters (YAML, SI units).

    Every mistake, the file's syntax included, is one GeometryError line.
    """
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or type(err).__name__
        raise GeometryError(f"not valid YAML{where}: {problem}") from None
    if not isinstance(data, dict):
        raise GeometryError(
            f"expected a mapping of lab parameters (name: value), found {type(data).__name__}"
        )
    return _validate_lab(data)


def _resolution(resolution: dict) -> dict:
    unknown = sorted(set(resolution) - set(DEFAULT_RESOLUTION))
    if unknown:
        raise GeometryError(
            f"resolution: unknown keys {unknown}; allowed {list(DEFAULT_RESOLUTION)}"
        )
    res = {**DEFAULT_RESOLUTION, **resolution}
    minimum = {"root_segments": 1, "die_segments": 8}
    for k, v in res.items():
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum.get(k, 3):
            raise GeometryError(
                f"resolution.{k} = {v!r}: must be an integer >= {minimum.get(k, 3)}"
            )
    if res["die_segments"] % 4:
        raise GeometryError(f"resolution.die_segments = {res['die_segments']}: multiple of 4")
    return res


# -- scaled dimensions -----------------------------------------------------------------


@dataclass(frozen=True)
class _Dims:
    """Scaled dimensions; ``s`` is the distance along a screw axis from its tip end."""

    p: dict
    length_modelled: float

    def lin(self, key: str, s: np.ndarray | float) -> np.ndarray | float:
        tip, feed = self.p[f"{key}_tip"], self.p[f"{key}_feed"]
        return tip + (feed - tip) * np.asarray(s) / self.p["screw_length"]

    def r_tip(self, s):
        return 0.5 * self.lin("screw_tip_diameter", s)

    def r_root(self, s):
        return 0.5 * self.lin("screw_root_diameter", s)

    def r_barrel(self, s):
        return self.r_tip(s) + self.p["barrel_clearance"]

    def centre_distance(self, s):
        return self.r_tip(s) + self.r_root(s) + self.p["intermesh_clearance"]

    def q_land(self, s):
        return self.lin("flight_width", s) / self.lin("pitch", s)

    def q_flank(self, s):
        depth = self.r_tip(s) - self.r_root(s)
        return depth * math.tan(math.radians(self.p["flank_angle_deg"])) / self.lin("pitch", s)

    @property
    def _dp(self) -> float:
        return (self.p["pitch_feed"] - self.p["pitch_tip"]) / self.p["screw_length"]

    def phase(self, s):
        """Flight pitches between the tip end and ``s`` (the pitch varies linearly)."""
        s, p0, k = np.asarray(s, float), self.p["pitch_tip"], self._dp
        return s / p0 if abs(k) < 1e-12 else np.log1p(k * s / p0) / k

    def phase_inverse(self, t):
        t, p0, k = np.asarray(t, float), self.p["pitch_tip"], self._dp
        return t * p0 if abs(k) < 1e-12 else p0 * np.expm1(k * t) / k

    @property
    def tilt(self) -> float:
        """Angle of each screw axis from the vertical (rad)."""
        a = self.p
        return math.asin(
            0.5
            * (self.centre_distance(a["screw_length"]) - self.centre_distance(0.0))
            / a["screw_length"]
        )

    @property
    def z_die_top(self) -> float:
        return self.p["die_length"]

    @property
    def z_tip(self) -> float:
        return self.p["die_length"] + self.p["tip_gap"]

    @property
    def z_top(self) -> float:
        return self.z_tip + self.length_modelled * math.cos(self.tilt)

    @property
    def z_lid(self) -> float:
        return self.z_top + self.p["throat_height"]


@dataclass(frozen=True)
class _Screw:
    name: str
    origin: np.ndarray  # axis point at the tip end (s = 0)
    axis: np.ndarray  # unit, from the feed end toward the tip (down)
    u: np.ndarray  # unit, perpendicular to the axis, toward the other screw
    v: np.ndarray  # axis x u
    sense: int  # rotation sense about ``axis`` (right-hand rule)
    hand: int  # +1 right-handed flight; -sense so that the flights convey toward the die
    phase0: float  # flight phase offset (pitches): 1/2 puts a flight in the other's channel

    def point(self, s, theta, r) -> np.ndarray:
        s, theta, r = (np.asarray(x, float)[..., None] for x in (s, theta, r))
        return self.origin - s * self.axis + r * (np.cos(theta) * self.u + np.sin(theta) * self.v)


def _screws(d: _Dims) -> tuple[_Screw, _Screw]:
    b, p = d.tilt, d.p
    half = 0.5 * d.centre_distance(0.0)
    left_sense = p["left_sense"]
    right_sense = left_sense if p["rotation"] == "co" else -left_sense
    left = _Screw(
        "screw_left",
        np.array([-half, 0.0, d.z_tip]),
        np.array([math.sin(b), 0.0, -math.cos(b)]),
        np.array([math.cos(b), 0.0, math.sin(b)]),
        np.array([0.0, -1.0, 0.0]),
        left_sense,
        -left_sense,
        0.0,
    )
    right = _Screw(
        "screw_right",
        np.array([half, 0.0, d.z_tip]),
        np.array([-math.sin(b), 0.0, -math.cos(b)]),
        np.array([-math.cos(b), 0.0, math.sin(b)]),
        np.array([0.0, 1.0, 0.0]),
        right_sense,
        -right_sense,
        0.5,
    )
    return left, right


@dataclass(frozen=True)
class _TopCone:
    """The cone that ends each screw at the top (``s`` along the axis from the tip end).

    The screw surface is min(flighted profile, cone radius): above ``s_base`` only the
    cone is left (the core's cut face becomes its base), and between ``s_flight`` and
    ``s_base`` the cone cuts the flight down to the root, so neither the core nor the
    flight ends in a face across the axis.
    """

    half_angle: float  # rad, from the screw axis
    s_apex: float  # apex, on the axis
    s_base: float  # the cone meets the root (core) radius
    s_flight: float  # the cone meets the flight tips: full flights below

    def radius(self, s):
        return (self.s_apex - np.asarray(s, float)) * math.tan(self.half_angle)


def _top_cone(d: _Dims, half_angle_deg: float, max_rise: float | None) -> _TopCone:
    """Cone on the core's cut face, lowered into the cut length where its apex would rise
    more than ``max_rise`` (m; default a share of the throat) above the cut plane."""
    if max_rise is None:
        max_rise = TOP_CONE_MAX_THROAT_SHARE * d.p["throat_height"]
    if isinstance(max_rise, bool) or not isinstance(max_rise, int | float) or max_rise < 0:
        raise GeometryError(f"top_cone_max_rise = {max_rise!r}: must be a length >= 0 in m")
    worst_flank = 90.0 - half_angle_deg - math.degrees(d.tilt)
    if not half_angle_deg > 0.0 or worst_flank < TOP_CONE_MIN_FLANK_DEG:
        raise GeometryError(
            f"top_cone_half_angle_deg = {half_angle_deg!r}: must be > 0 and leave the cone "
            f"flank at least {TOP_CONE_MIN_FLANK_DEG:g} deg from the horizontal (axis tilt "
            f"{math.degrees(d.tilt):.3g} deg)"
        )
    k, length = math.tan(math.radians(half_angle_deg)), d.length_modelled
    rise = min(float(d.r_root(length)) / k, max_rise / math.cos(d.tilt))
    s_apex = length + rise

    def meets(r0: float, r1: float) -> float:  # where the cone meets radius r0 + (r1 - r0) s / L
        slope = (r1 - r0) / d.p["screw_length"]
        return (s_apex * k - r0) / (k + slope)

    p = d.p
    s_base = meets(0.5 * p["screw_root_diameter_tip"], 0.5 * p["screw_root_diameter_feed"])
    s_flight = meets(0.5 * p["screw_tip_diameter_tip"], 0.5 * p["screw_tip_diameter_feed"])
    if s_flight <= 0.0:
        raise GeometryError(
            f"keep_length_fraction / top_cone_max_rise: the modelled screws ({length:.3g} m) "
            f"are shorter than the part of them the top cone cuts ({length - s_flight:.3g} m): "
            "no full flight is left"
        )
    return _TopCone(math.radians(half_angle_deg), s_apex, min(s_base, length), s_flight)


# -- structured grids ------------------------------------------------------------------


def _quad(a: int, b: int, c: int, e: int, pts: np.ndarray) -> list[tuple[int, int, int]]:
    """Split quad a-b-c-e (cyclic) along its shorter diagonal."""
    if np.linalg.norm(pts[a] - pts[c]) <= np.linalg.norm(pts[b] - pts[e]):
        return [(a, b, c), (a, c, e)]
    return [(a, b, e), (b, c, e)]


def _grid_faces(ids: np.ndarray, pts: np.ndarray, periodic: bool = True) -> np.ndarray:
    """Triangles of a structured grid of vertex ids (rows, columns); columns wrap if periodic."""
    rows, cols = ids.shape
    faces = []
    for i in range(rows - 1):
        for j in range(cols if periodic else cols - 1):
            k = (j + 1) % cols
            faces += _quad(ids[i, j], ids[i, k], ids[i + 1, k], ids[i + 1, j], pts)
    return np.array(faces, dtype=int)


def _tube_volume(pts: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume of a closed mesh, or of a tube closed by horizontal planes."""
    tri = pts[faces]
    area = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centre = tri.mean(axis=1)
    return float(0.5 * np.sum(centre[:, 0] * area[:, 0] + centre[:, 1] * area[:, 1]))


def _tube_volume_below(pts: np.ndarray, faces: np.ndarray, z_cut: float) -> float:
    """Signed volume of the part of a closed mesh below the plane z = ``z_cut``.

    Triangles are clipped at the plane; the open cut closes with a horizontal face,
    which adds nothing to the x-y divergence sum of ``_tube_volume``.
    """
    tri = pts[faces]
    below = tri[:, :, 2] <= z_cut
    pieces = [tri[below.all(axis=1)]]
    for t in tri[below.any(axis=1) & ~below.all(axis=1)]:
        poly = []
        for k in range(3):
            a, b = t[k], t[(k + 1) % 3]
            if a[2] <= z_cut:
                poly.append(a)
            if (a[2] <= z_cut) != (b[2] <= z_cut):
                poly.append(a + (z_cut - a[2]) / (b[2] - a[2]) * (b - a))
        pieces.append(np.array([[poly[0], poly[m], poly[m + 1]] for m in range(1, len(poly) - 1)]))
    clipped = np.concatenate([piece.reshape(-1, 3, 3) for piece in pieces])
    flat = clipped.reshape(-1, 3)
    return _tube_volume(flat, np.arange(len(flat)).reshape(-1, 3))


def _oriented(pts: np.ndarray, faces: np.ndarray, outward: bool) -> np.ndarray:
    """Faces wound so that normals point out of (or into) the enclosed volume."""
    return faces if (_tube_volume(pts, faces) > 0) == outward else faces[:, ::-1]


def _facing_down(pts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = pts[faces]
    nz = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]
    return faces if nz.sum() < 0 else faces[:, ::-1]


def _screw_mesh(d: _Dims, scr: _Screw, res: dict, cone: _TopCone) -> tuple[np.ndarray, np.ndarray]:
    """Closed screw: a helix-aligned grid (rows follow the flight), a flat tip-end cap
    and the top cone.

    Every grid row is a helix at a fixed flight phase (land edges, flank feet, root
    points), so flanks and lands are exact with few rows. The grid runs up to the
    circle where the top cone meets the core (``cone.s_base``); its nodes lie at
    min(profile, cone) radius, so the cone cuts the flight's top end down to the root,
    and a fan from that circle to the apex is the bare cone. Near each end, rows
    that run out are closed by a zipper triangulation between neighbouring columns.
    """
    n_root, n_cols = res["root_segments"], res["segments_per_turn"]
    starts, length = d.p["flight_starts"], cone.s_base
    # rows per pitch: land start, land end, flank foot, root points, flank foot; each at
    # flight phase c0 + cl * q_land(s) + cf * q_flank(s) (in pitches from the land centre)
    c0 = np.r_[0.0, 0.0, 0.0, np.arange(1, n_root) / n_root, 1.0]
    cl = np.r_[-0.5, 0.5, 0.5, 0.5 - np.arange(1, n_root) / n_root, -0.5]
    cf = np.r_[0.0, 0.0, 1.0, 1.0 - 2.0 * np.arange(1, n_root) / n_root, -1.0]
    on_tip = np.r_[True, True, np.zeros(n_root + 1, dtype=bool)]
    per_pitch = len(c0)

    def profile_radius(s: float, t: float) -> float:
        frac = t % 1.0
        dist, ql, qf = min(frac, 1.0 - frac), d.q_land(s), d.q_flank(s)
        if dist <= ql / 2:
            return float(d.r_tip(s))
        if dist >= ql / 2 + qf:
            return float(d.r_root(s))
        return float(d.r_tip(s) - (dist - ql / 2) / qf * (d.r_tip(s) - d.r_root(s)))

    pts: list[np.ndarray] = []
    columns = []  # per column: vertex ids and row keys, ordered from the tip end
    for j in range(n_cols):
        theta = 2.0 * math.pi * j / n_cols
        c = scr.hand * starts * theta / (2.0 * math.pi) + scr.phase0
        ks = np.arange(math.floor(c) - 2, math.ceil(float(d.phase(length)) + c) + 3)
        base = ks[:, None] + c0[None, :] - c
        s = d.phase_inverse(base + cl * d.q_land(0.0) + cf * d.q_flank(0.0))
        for _ in range(8):
            s = d.phase_inverse(base + cl * d.q_land(s) + cf * d.q_flank(s))
        keys = (ks[:, None] * per_pitch + np.arange(per_pitch)).ravel().astype(float)
        s = s.ravel()
        tip_row = np.broadcast_to(on_tip, (len(ks), per_pitch)).ravel()
        r = np.minimum(np.where(tip_row, d.r_tip(s), d.r_root(s)), cone.radius(s))
        r_ends = [profile_radius(0.0, c), float(cone.radius(length))]
        ends = scr.point([0.0, length], [theta, theta], r_ends)
        nodes = scr.point(s, np.full(len(s), theta), r)
        # rows closer to an end than a fraction of the column spacing would make slivers
        near = 0.4 * 2.0 * math.pi * r / n_cols
        keep = (s > 0.0) & (s < length)
        keep &= np.linalg.norm(nodes - ends[0], axis=1) > near
        keep &= np.linalg.norm(nodes - ends[1], axis=1) > near
        # where the cone has cut a flight almost to the root, its land rows would lie
        # within a flank's width of the flank foot (slivers): the flight ends there, both
        # land rows at once (one left alone would span land and flank, flatter than the cone)
        high = r - d.r_root(s) > TOP_CONE_FLIGHT_END_HEIGHT * (d.r_tip(s) - d.r_root(s))
        high = high.reshape(len(ks), per_pitch)[:, :2].all(axis=1)
        keep &= ~tip_row | np.repeat(high, per_pitch)
        s, keys, r = s[keep], keys[keep], r[keep]
        s = np.r_[0.0, s, length]
        r = np.r_[r_ends[0], r, r_ends[1]]
        ids = np.arange(len(s)) + sum(len(p) for p in pts)
        pts.append(scr.point(s, np.full(len(s), theta), r))
        columns.append((ids, np.r_[-np.inf, keys, np.inf]))
    pts_arr = np.concatenate(pts)
    faces: list[tuple[int, int, int]] = []
    for j in range(n_cols):
        a_ids, a_keys = columns[j]
        if j + 1 < n_cols:
            b_ids, b_keys = columns[j + 1]
        else:
            b_ids, b_keys = columns[0][0], columns[0][1] + scr.hand * starts * per_pitch
        i = k = 0
        while i < len(a_ids) - 1 or k < len(b_ids) - 1:
            next_a = a_keys[i + 1] if i < len(a_ids) - 1 else np.inf
            next_b = b_keys[k + 1] if k < len(b_ids) - 1 else np.inf
            if next_a < next_b or k == len(b_ids) - 1:
                faces.append((a_ids[i], b_ids[k], a_ids[i + 1]))
                i += 1
            elif next_b < next_a or i == len(a_ids) - 1:
                faces.append((a_ids[i], b_ids[k], b_ids[k + 1]))
                k += 1
            else:
                faces += _quad(a_ids[i], b_ids[k], b_ids[k + 1], a_ids[i + 1], pts_arr)
                i += 1
                k += 1
    bottom = len(pts_arr)
    pts_arr = np.vstack([pts_arr, scr.origin])
    for j in range(n_cols):
        a_ids, b_ids = columns[j][0], columns[(j + 1) % n_cols][0]
        faces.append((bottom, b_ids[0], a_ids[0]))
    pts_arr, cap = _cone_cap(scr, cone, pts_arr, np.array([ids[-1] for ids, _ in columns]))
    faces_arr = np.array(faces + cap, dtype=int)
    return pts_arr, _oriented(pts_arr, faces_arr, outward=True)


def _cone_cap(
    scr: _Screw, cone: _TopCone, pts: np.ndarray, ring: np.ndarray
) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """The bare cone from the grid's top circle (vertex ids ``ring``, at equal angles from
    0) to the apex: a fan, after coarser rings where the fan's apex angle would be small.

    A coarser ring's chords touch the cone at their middles (its nodes stand out of the
    cone by the sagitta), so that no face between two rings is flatter than the cone.
    """
    faces: list[tuple[int, int, int]] = []
    s, half = cone.s_base, cone.half_angle
    angles = 2.0 * math.pi * np.arange(len(ring)) / len(ring)
    # the fan's apex angle is about 2 pi sin(half-angle) / nodes: keep it above ~7 degrees
    while len(ring) > 3 and 2.0 * math.pi * math.sin(half) / len(ring) < math.radians(7.0):
        step = 2.0 * math.pi * float(cone.radius(s)) / len(ring)  # one chord up the slant
        if cone.radius(s + step * math.cos(half)) < 0.5 * cone.radius(s):
            break
        s += step * math.cos(half)
        n_upper = max(3, math.ceil(len(ring) / 2))
        upper = 2.0 * math.pi * np.arange(n_upper) / n_upper
        new = len(pts) + np.arange(len(upper))
        r_upper = cone.radius(s) / math.cos(math.pi / n_upper)
        pts = np.vstack([pts, scr.point(np.full(n_upper, s), upper, np.full(n_upper, r_upper))])
        i = k = 0
        while i < len(ring) or k < len(upper):  # zipper by angle, counter-clockwise
            next_a = angles[i + 1] if i + 1 < len(ring) else 2.0 * math.pi
            next_b = upper[k + 1] if k + 1 < len(upper) else 2.0 * math.pi
            a0, a1 = ring[i % len(ring)], ring[(i + 1) % len(ring)]
            b0, b1 = new[k % len(upper)], new[(k + 1) % len(upper)]
            if k == len(upper) or (i < len(ring) and next_a < next_b - 1e-12):
                faces.append((a0, a1, b0))
                i += 1
            elif i == len(ring) or next_b < next_a - 1e-12:
                faces.append((a0, b1, b0))
                k += 1
            else:
                faces += _quad(a0, a1, b1, b0, pts)
                i += 1
                k += 1
        ring, angles = new, upper
    apex = len(pts)
    pts = np.vstack([pts, scr.origin - cone.s_apex * scr.axis])
    faces += [(apex, ring[j], ring[(j + 1) % len(ring)]) for j in range(len(ring))]
    return pts, faces


def _bisect(f, lo: np.ndarray, hi: np.ndarray, iterations: int = 60) -> np.ndarray:
    """Root of f (negative at lo, positive at hi), elementwise."""
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        neg = f(mid) < 0
        lo, hi = np.where(neg, mid, lo), np.where(neg, hi, mid)
    return 0.5 * (lo + hi)


def _barrel_loop(d: _Dims, left: _Screw, z_rows: np.ndarray, n_lobe: int) -> np.ndarray:
    """Figure-eight barrel section at each height: (rows, 2 n_lobe, 3), seams on x = 0.

    Each lobe is the cone coaxial with its screw (radius flight tip + barrel
    clearance); its grid columns span the lobe from one seam to the other, and the
    right lobe is the mirror image of the left one.
    """
    rb0 = float(d.r_barrel(0.0))
    rb1 = float(d.r_barrel(1.0)) - rb0
    uz, ax, az, ux = left.u[2], left.axis[0], left.axis[2], left.u[0]

    def on_cone(z: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = (z - left.origin[2] - rb0 * np.cos(theta) * uz) / (-az + rb1 * np.cos(theta) * uz)
        return s, rb0 + rb1 * s

    def x_of(z, theta):
        s, r = on_cone(z, theta)
        return left.origin[0] - s * ax + r * np.cos(theta) * ux

    z = z_rows[:, None]
    seam = _bisect(lambda t: -x_of(z, t), np.zeros_like(z), np.full_like(z, math.pi))
    theta = seam + (2.0 * math.pi - 2.0 * seam) * np.arange(n_lobe + 1)[None, :] / n_lobe
    s, r = on_cone(z, theta)
    lobe = left.point(s, theta, r)
    lobe[:, [0, -1], 0] = 0.0
    mirror = lobe[:, n_lobe - 1 : 0 : -1] * np.array([-1.0, 1.0, 1.0])
    return np.concatenate([lobe, mirror], axis=1)


def _union_contour(d: _Dims, left: _Screw, z: float, n: int) -> np.ndarray:
    """Figure-eight section at height z sampled at n equal polar angles about the z axis."""
    phi = 2.0 * math.pi * np.arange(n) / n
    rmax = 4.0 * float(d.r_barrel(d.length_modelled) + d.centre_distance(d.length_modelled))

    def outside(directions: np.ndarray):
        def g(rho):
            p = np.stack([rho * directions[:, 0], rho * directions[:, 1], np.full_like(rho, z)], 1)
            rel = p - left.origin
            s = -(rel @ left.axis)
            return np.linalg.norm(rel + s[:, None] * left.axis, axis=1) - d.r_barrel(s)

        return g

    dirs = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    rho_left = _bisect(outside(dirs), np.zeros(n), np.full(n, rmax))
    rho_right = _bisect(outside(dirs * [-1.0, 1.0]), np.zeros(n), np.full(n, rmax))
    rho = np.maximum(rho_left, rho_right)
    return np.stack([rho * dirs[:, 0], rho * dirs[:, 1], np.full(n, z)], axis=1)


def _fan(centre: np.ndarray, ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pts = np.vstack([centre, ring])
    n = len(ring)
    faces = np.array([(0, 1 + j, 1 + (j + 1) % n) for j in range(n)], dtype=int)
    return pts, faces


def _wall_meshes(d: _Dims, left: _Screw, res: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Barrel, throat, lid, die and filament wall grids, and the outlet face."""
    p, out = d.p, {}
    seam = math.acos(
        min(1.0, 0.5 * d.centre_distance(d.length_modelled) / d.r_barrel(d.length_modelled))
    )
    n_lobe = max(3, round(res["barrel_segments"] * (1.0 - seam / math.pi)))
    # rows of the full-length barrel, spaced in proportion to the cone radius, cut at z_top
    rb_lo, rb_hi = float(d.r_barrel(-p["tip_gap"])), float(d.r_barrel(p["screw_length"]))
    n_ax = res["barrel_axial_segments"]
    grading = (rb_lo * (rb_hi / rb_lo) ** (np.arange(n_ax + 1) / n_ax) - rb_lo) / (rb_hi - rb_lo)
    z_full = d.z_tip + p["screw_length"] * math.cos(d.tilt)
    z_rows = d.z_die_top + (z_full - d.z_die_top) * grading
    spacing = np.diff(z_rows)
    z_rows = np.r_[z_rows[:-1][z_rows[:-1] < d.z_top - 0.5 * spacing], d.z_top]
    loop = _barrel_loop(d, left, z_rows, n_lobe)
    rows, cols = loop.shape[:2]
    pts = loop.reshape(-1, 3)
    out["barrel"] = (
        pts,
        _oriented(pts, _grid_faces(np.arange(rows * cols).reshape(rows, cols), pts), False),
    )

    top = loop[-1]
    heights = (
        d.z_top
        + p["throat_height"]
        * np.arange(res["throat_axial_segments"] + 1)
        / res["throat_axial_segments"]
    )
    throat = np.repeat(top[None], len(heights), axis=0)
    throat[:, :, 2] = heights[:, None]
    pts = throat.reshape(-1, 3)
    ids = np.arange(len(pts)).reshape(throat.shape[:2])
    out["throat"] = (pts, _oriented(pts, _grid_faces(ids, pts), False))

    lid_ring = throat[-1]
    half = 0.5 * float(d.centre_distance(d.length_modelled))
    pts = np.vstack([lid_ring, [-half, 0.0, d.z_lid], [half, 0.0, d.z_lid]])
    cl, cr = len(lid_ring), len(lid_ring) + 1
    faces = [(cl, m, m + 1) for m in range(n_lobe)] + [(cl, n_lobe, 0)]
    faces += [(cr, m, (m + 1) % cols) for m in range(n_lobe, cols)] + [(cr, 0, n_lobe)]
    out["lid"] = (pts, _facing_down(pts, np.array(faces, dtype=int)))

    n_die, r_out = res["die_segments"], 0.5 * p["outlet_diameter"]
    contour = _union_contour(d, left, d.z_die_top, n_die)
    phi = 2.0 * math.pi * np.arange(n_die) / n_die
    outlet = np.stack([r_out * np.cos(phi), r_out * np.sin(phi), np.zeros(n_die)], axis=1)
    perimeter_top = np.linalg.norm(np.roll(contour, -1, 0) - contour, axis=1).sum()
    ratio = 2.0 * math.pi * r_out / perimeter_top
    n_rows = res["die_axial_segments"]
    lam = (1.0 - ratio ** (np.arange(n_rows + 1) / n_rows)) / (1.0 - ratio)
    die = (1.0 - lam)[:, None, None] * contour[None] + lam[:, None, None] * outlet[None]
    pts = die.reshape(-1, 3)
    ids = np.arange(len(pts)).reshape(die.shape[:2])
    out["die"] = (pts, _oriented(pts, _grid_faces(ids, pts), False))

    n_f, length_f = res["filament_segments"], p["filament_length"]
    phi = 2.0 * math.pi * np.arange(n_f) / n_f
    zs = -length_f * np.arange(res["filament_axial_segments"] + 1) / res["filament_axial_segments"]
    fil = np.stack(
        [
            np.broadcast_to(r_out * np.cos(phi), (len(zs), n_f)),
            np.broadcast_to(r_out * np.sin(phi), (len(zs), n_f)),
            np.broadcast_to(zs[:, None], (len(zs), n_f)),
        ],
        axis=2,
    )
    pts = fil.reshape(-1, 3)
    ids = np.arange(len(pts)).reshape(fil.shape[:2])
    out["filament"] = (pts, _oriented(pts, _grid_faces(ids, pts), False))
    pts, faces = _fan(np.array([0.0, 0.0, -length_f]), fil[-1])
    out["outlet"] = (pts, _facing_down(pts, faces))
    return out


def _inlets(d: _Dims, throat_ring: np.ndarray, screw_top_z: float, margin: float) -> dict:
    """Insertion blocks in the throat: premix over both screws, AM over the left, BC the right."""
    n_lobe = len(throat_ring) // 2
    half = 0.5 * float(d.centre_distance(d.length_modelled))
    centre = np.array([-half, 0.0])
    lobe = throat_ring[: n_lobe + 1, :2]
    a, b = lobe[:-1], lobe[1:]
    t = np.clip(
        np.einsum("ij,ij->i", centre - a, b - a) / np.einsum("ij,ij->i", b - a, b - a), 0, 1
    )
    inscribed = float(np.linalg.norm(a + t[:, None] * (b - a) - centre, axis=1).min())
    cusp = float(abs(throat_ring[0, 1]))
    zlo, zhi = screw_top_z + margin, d.z_lid - margin
    y_half = cusp - margin
    reach = (inscribed - margin) ** 2 - y_half**2
    h = (inscribed - margin) / math.sqrt(2.0)
    if zhi - zlo < margin or reach <= 0 or h <= margin:
        raise GeometryError(
            f"feed throat: no insertion block keeps {margin:.3g} m from the walls "
            f"(throat_height, barrel size or the insertion margin)"
        )
    x_half = half + math.sqrt(reach)
    am = [-half - h, min(-half + h, -0.5 * margin), -h, h, zlo, zhi]
    bc = [-am[1], -am[0], -h, h, zlo, zhi]
    return {
        "premix": {"block": [-x_half, x_half, -y_half, y_half, zlo, zhi]},
        "am": {"block": am},
        "bc": {"block": bc},
    }


def _block_face(block: list[float]) -> tuple[np.ndarray, np.ndarray]:
    x0, x1, y0, y1, _, z = block
    pts = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])
    return pts, _facing_down(pts, np.array([[0, 1, 2], [0, 2, 3]]))


# -- STL -------------------------------------------------------------------------------


def stl_text(name: str, vertices: np.ndarray, faces: np.ndarray) -> str:
    """ASCII STL of a triangle mesh (LIGGGHTS reads ASCII only)."""
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    lines = [f"solid {name}"]
    for t, n in zip(tri, normal, strict=True):
        lines.append(f"  facet normal {n[0]:.6e} {n[1]:.6e} {n[2]:.6e}")
        lines.append("    outer loop")
        lines += [f"      vertex {x:.10e} {y:.10e} {z:.10e}" for x, y, z in t]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


_VERTEX = re.compile(r"^\s*vertex\s+(\S+)\s+(\S+)\s+(\S+)", re.MULTILINE)


def parse_stl(name: str, text: str) -> Mesh:
    """Mesh from ASCII STL text; identical coordinates become one vertex."""
    coords = np.array(_VERTEX.findall(text), dtype=float)
    if len(coords) == 0 or len(coords) % 3:
        raise GeometryError(f"mesh '{name}': not an ASCII STL of triangles")
    vertices, inverse = np.unique(coords, axis=0, return_inverse=True)
    return Mesh(name, vertices, inverse.reshape(-1, 3))


def read_stl(path: Path) -> Mesh:
    """Read an ASCII STL file as a Mesh named after the file."""
    path = Path(path)
    return parse_stl(path.stem, path.read_text())


# -- the whole extruder ----------------------------------------------------------------


def _swept_bounds(mesh: Mesh, scr: _Screw) -> np.ndarray:
    """Corners (2, 3) of the box holding the screw at every rotation angle."""
    rel = mesh.vertices - scr.origin
    s = -(rel @ scr.axis)
    r = np.linalg.norm(rel + s[:, None] * scr.axis, axis=1)
    centre = scr.origin - s[:, None] * scr.axis
    reach = r[:, None] * np.sqrt(np.clip(1.0 - scr.axis**2, 0.0, 1.0))
    return np.array([(centre - reach).min(axis=0), (centre + reach).max(axis=0)])


def _scaled_dimensions(d: _Dims, cone: _TopCone, scale: float, triangles_total: int) -> dict:
    p, s_cut, full = d.p, d.length_modelled, d.p["screw_length"]
    out = {k: p[k] for k in LENGTH_KEYS}
    out.update(
        flight_starts=p["flight_starts"],
        flank_angle_deg=p["flank_angle_deg"],
        rotation=p["rotation"],
        channel_depth_feed=float(d.r_tip(full) - d.r_root(full)),
        channel_depth_tip=float(d.r_tip(0.0) - d.r_root(0.0)),
        centre_distance_feed=float(d.centre_distance(full)),
        centre_distance_tip=float(d.centre_distance(0.0)),
        barrel_diameter_feed=float(2 * d.r_barrel(full)),
        barrel_diameter_tip=float(2 * d.r_barrel(0.0)),
        axis_tilt_deg=math.degrees(d.tilt),
        convergence_angle_deg=2.0 * math.degrees(d.tilt),
        screw_length_modelled=s_cut,
        screw_tip_diameter_cut=float(2 * d.r_tip(s_cut)),
        screw_root_diameter_cut=float(2 * d.r_root(s_cut)),
        channel_depth_cut=float(d.r_tip(s_cut) - d.r_root(s_cut)),
        pitch_cut=float(d.lin("pitch", s_cut)),
        centre_distance_cut=float(d.centre_distance(s_cut)),
        barrel_diameter_cut=float(2 * d.r_barrel(s_cut)),
        flight_turns_modelled=float(d.phase(s_cut)) / p["flight_starts"],
        # top cone; lengths along the screw axis (tilted by axis_tilt_deg from vertical)
        top_cone_half_angle_deg=math.degrees(cone.half_angle),  # from the screw axis
        # its flank from the horizontal where the axis tilt flattens it most
        top_cone_flank_angle_min_deg=90.0 - math.degrees(cone.half_angle + d.tilt),
        top_cone_height=cone.s_apex - cone.s_base,  # base circle (on the core) to apex
        top_cone_base_diameter=float(2 * cone.radius(cone.s_base)),
        top_cone_apex_above_cut=cone.s_apex - s_cut,
        # below the cone's base the cone cuts the flight down to the root over this length
        # (the mesh ends the flight where less than TOP_CONE_FLIGHT_END_HEIGHT is left)
        flight_taper_length=cone.s_base - cone.s_flight,
        screw_length_full_flight=cone.s_flight,  # from the tip end
        z_top_cone_base=d.z_tip + cone.s_base * math.cos(d.tilt),  # its centre, on the axis
        z_screw_top=d.z_tip + cone.s_apex * math.cos(d.tilt),  # the apex
        filament_diameter=p["outlet_diameter"],
        filament_length=p["filament_length"],
        z_outlet=0.0,
        z_die_top=d.z_die_top,
        z_screw_tip=d.z_tip,
        z_throat_bottom=d.z_top,
        z_throat_top=d.z_lid,
        z_filament_end=-p["filament_length"],
        triangles_total=triangles_total,
        scale_factor=scale,
    )
    return out


def build_geometry(
    lab: dict,
    outlet_diameter: float,
    keep_length_fraction: float,
    filament_length_diameters: float,
    resolution: dict,
    min_clearance: float,
    outdir: Path,
    *,
    insertion_margin: float = 10e-6,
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
    lab = _validate_lab(dict(lab))
    res = _resolution(dict(resolution))
    for key, value, ok in (
        ("outlet_diameter", outlet_diameter, outlet_diameter > 0),
        ("keep_length_fraction", keep_length_fraction, 0 < keep_length_fraction <= 1),
        ("filament_length_diameters", filament_length_diameters, filament_length_diameters > 0),
        ("min_clearance", min_clearance, min_clearance > 0),
        ("insertion_margin", insertion_margin, insertion_margin > 0),
    ):
        if not ok:
            raise GeometryError(f"{key} = {value!r}: out of range")
    scale = outlet_diameter / lab["outlet_diameter"]
    scaled = {k: lab[k] * scale for k in LENGTH_KEYS} | {k: lab[k] for k in OTHER_KEYS}
    scaled["outlet_diameter"] = outlet_diameter
    scaled["filament_length"] = filament_length_diameters * outlet_diameter
    for key in ("intermesh_clearance", "barrel_clearance"):
        if scaled[key] < min_clearance:
            raise GeometryError(
                f"lab parameter {key} scales to {scaled[key]:.3g} m, below min_clearance "
                f"{min_clearance:.3g} m"
            )
    d = _Dims(scaled, keep_length_fraction * scaled["screw_length"])
    left, right = _screws(d)
    cone = _top_cone(d, top_cone_half_angle_deg, top_cone_max_rise)

    raw: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for scr in (left, right):
        raw[scr.name] = _screw_mesh(d, scr, res, cone)
    raw |= _wall_meshes(d, left, res)
    screw_top_z = max(float(raw[s][0][:, 2].max()) for s in SCREWS)
    inlets = _inlets(d, raw["lid"][0][:-2], screw_top_z, insertion_margin)
    for key, inlet in inlets.items():
        raw[f"inlet_{key}"] = _block_face(inlet["block"])
        inlet["face"] = f"inlet_{key}.stl"

    rules = rules or MeshRules()
    texts, meshes, stats = {}, {}, {}
    for name, (pts, faces) in raw.items():
        texts[name] = stl_text(name, pts, faces)
        meshes[name] = parse_stl(name, texts[name])
        stats[name] = check_mesh(meshes[name], rules)

    static_pts = np.vstack([m.vertices for n, m in meshes.items() if n not in SCREWS])
    swept = [_swept_bounds(meshes[s.name], s) for s in (left, right)]
    lo = np.min([static_pts.min(axis=0), *(b[0] for b in swept)], axis=0)
    hi = np.max([static_pts.max(axis=0), *(b[1] for b in swept)], axis=0)
    margin = 0.05 * float((hi - lo).max())
    box = np.ravel(np.column_stack([lo - margin, hi + margin])).tolist()
    for name, mesh in meshes.items():
        check_in_box(name, mesh.vertices, box)
    for s, b in zip((left, right), swept, strict=True):
        check_in_box(f"{s.name} (swept over one revolution)", b, box)

    cutoff = 4.0 * max(scaled["intermesh_clearance"], scaled["barrel_clearance"], min_clearance)
    clearances = check_screw_clearances(
        [RotatingMesh(meshes[s.name], s.origin, s.axis, s.sense) for s in (left, right)],
        [meshes[n] for n in WALL_MESHES],
        min_clearance,
        clearance_angle_step_deg,
        cutoff,
    )

    barrel_volume = -_tube_volume(meshes["barrel"].vertices, meshes["barrel"].faces) - _tube_volume(
        meshes["die"].vertices, meshes["die"].faces
    )
    # the barrel ends at the throat bottom; the cone above it stands in the throat
    screw_volume = sum(
        _tube_volume_below(meshes[s].vertices, meshes[s].faces, d.z_top) for s in SCREWS
    )
    screw_volume_total = sum(_tube_volume(meshes[s].vertices, meshes[s].faces) for s in SCREWS)
    r_out = 0.5 * outlet_diameter
    triangles = {name: s["triangles"] for name, s in stats.items()}
    wall_names = (*SCREWS, *WALL_MESHES)
    geometry = {
        "units": "SI (m, m^3); angles in degrees where the key says _deg",
        "scale_factor": scale,
        "outlet_diameter": outlet_diameter,
        "keep_length_fraction": keep_length_fraction,
        "filament_length_diameters": filament_length_diameters,
        "lab": lab,
        "scaled": _scaled_dimensions(d, cone, scale, sum(triangles[n] for n in wall_names)),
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
        "feeding_strategies": FEEDING_STRATEGIES,
        "filament": {
            "origin": [0.0, 0.0, 0.0],
            "axis": [0.0, 0.0, -1.0],
            "radius": r_out,
            "length": scaled["filament_length"],
        },
        "box": box,
        "volumes": {
            "free_volume": barrel_volume - screw_volume,
            "barrel_volume": barrel_volume,
            "screw_volume": screw_volume,
            "screw_volume_in_throat": screw_volume_total - screw_volume,
            "filament_volume": math.pi * r_out**2 * scaled["filament_length"],
        },
        "triangles": triangles,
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
    for name, text in texts.items():
        write_text(outdir / f"{name}.stl", text)
    write_json(outdir / "geometry.json", geometry)
    return geometry
