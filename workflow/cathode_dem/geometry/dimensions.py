"""The dimension model: the lab extruder scaled to the simulation, its screws and top cones.

The machine stands vertical: feed throat on top, two intermeshing conical screws whose
axes converge downward, a die narrowing to the outlet at z = 0 and the filament
section below along -z. Pure functions of the parameters (``meshes`` grids the parts
on them); :func:`scaled_record` is geometry.json's ``scaled``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cathode_dem.geometry import GeometryError
from cathode_dem.geometry.lab import LENGTH_KEYS, OTHER_KEYS

#: Top end of the modelled screws: a cone about the screw axis, apex up, so that powder
#: fed from the throat slides off into the flight channel instead of resting on a cut face.
#: Half-angle from the axis; its flank must stand at least TOP_CONE_MIN_FLANK_DEG from the
#: horizontal on the side the axis tilt flattens (steeper than any angle of repose).
TOP_CONE_HALF_ANGLE_DEG = 25.0
TOP_CONE_MIN_FLANK_DEG = 60.0
#: By default the apex rises at most this share of the throat height above the cut plane;
#: a cone taller than that is lowered into the cut length (inlet blocks keep the rest).
TOP_CONE_MAX_THROAT_SHARE = 0.5


@dataclass(frozen=True)
class Dimensions:
    """Scaled dimensions; ``s`` is the distance along a screw axis from its tip end."""

    p: dict
    length_modelled: float
    scale: float  # simulation length per lab length

    def lin(self, key: str, s: np.ndarray | float) -> np.ndarray | float:
        tip, feed = self.p[f"{key}_tip"], self.p[f"{key}_feed"]
        return tip + (feed - tip) * np.asarray(s) / self.p["screw_length"]

    def r_tip(self, s: np.ndarray | float) -> np.ndarray | float:
        return 0.5 * self.lin("screw_tip_diameter", s)

    def r_root(self, s: np.ndarray | float) -> np.ndarray | float:
        return 0.5 * self.lin("screw_root_diameter", s)

    def r_barrel(self, s: np.ndarray | float) -> np.ndarray | float:
        return self.r_tip(s) + self.p["barrel_clearance"]

    def centre_distance(self, s: np.ndarray | float) -> np.ndarray | float:
        return self.r_tip(s) + self.r_root(s) + self.p["intermesh_clearance"]

    def q_land(self, s: np.ndarray | float) -> np.ndarray | float:
        return self.lin("flight_width", s) / self.lin("pitch", s)

    def q_flank(self, s: np.ndarray | float) -> np.ndarray | float:
        depth = self.r_tip(s) - self.r_root(s)
        return depth * math.tan(math.radians(self.p["flank_angle_deg"])) / self.lin("pitch", s)

    @property
    def _dp(self) -> float:
        return (self.p["pitch_feed"] - self.p["pitch_tip"]) / self.p["screw_length"]

    def phase(self, s: np.ndarray | float) -> np.ndarray | float:
        """Flight pitches between the tip end and ``s`` (the pitch varies linearly)."""
        s, p0, k = np.asarray(s, float), self.p["pitch_tip"], self._dp
        return s / p0 if abs(k) < 1e-12 else np.log1p(k * s / p0) / k

    def phase_inverse(self, t: np.ndarray | float) -> np.ndarray | float:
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


def scale_lab(
    lab: dict,
    outlet_diameter: float,
    keep_length_fraction: float,
    filament_length_diameters: float,
    min_clearance: float,
) -> Dimensions:
    """The (validated) lab extruder scaled so that its outlet is ``outlet_diameter``.

    Modelled: the tip-end ``keep_length_fraction`` of the screws, and a filament section
    ``filament_length_diameters`` outlets long. GeometryError if a clearance scales below
    ``min_clearance``.
    """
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
    return Dimensions(scaled, keep_length_fraction * scaled["screw_length"], scale)


@dataclass(frozen=True)
class Screw:
    """Where one screw stands and how it turns: axis frame, rotation sense, flight hand."""

    name: str
    origin: np.ndarray  # axis point at the tip end (s = 0)
    axis: np.ndarray  # unit, from the feed end toward the tip (down)
    u: np.ndarray  # unit, perpendicular to the axis, toward the other screw
    v: np.ndarray  # axis x u
    sense: int  # rotation sense about ``axis`` (right-hand rule)
    hand: int  # +1 right-handed flight; -sense so that the flights convey toward the die
    phase0: float  # flight phase offset (pitches): 1/2 puts a flight in the other's channel

    def point(self, s: ArrayLike, theta: ArrayLike, r: ArrayLike) -> np.ndarray:
        """Points at axial distance ``s``, angle ``theta`` (rad, from ``u``), radius ``r``."""
        s, theta, r = (np.asarray(x, float)[..., None] for x in (s, theta, r))
        return self.origin - s * self.axis + r * (np.cos(theta) * self.u + np.sin(theta) * self.v)


def place_screws(d: Dimensions) -> tuple[Screw, Screw]:
    """Left and right screw, tips at ``z_tip``, axes tilted toward each other below."""
    b, p = d.tilt, d.p
    half = 0.5 * d.centre_distance(0.0)
    left_sense = p["left_sense"]
    right_sense = left_sense if p["rotation"] == "co" else -left_sense
    left = Screw(
        "screw_left",
        np.array([-half, 0.0, d.z_tip]),
        np.array([math.sin(b), 0.0, -math.cos(b)]),
        np.array([math.cos(b), 0.0, math.sin(b)]),
        np.array([0.0, -1.0, 0.0]),
        left_sense,
        -left_sense,
        0.0,
    )
    right = Screw(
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
class TopCone:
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

    def radius(self, s: np.ndarray | float) -> np.ndarray | float:
        return (self.s_apex - np.asarray(s, float)) * math.tan(self.half_angle)


def top_cone(d: Dimensions, half_angle_deg: float, max_rise: float | None) -> TopCone:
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
    return TopCone(math.radians(half_angle_deg), s_apex, min(s_base, length), s_flight)


def scaled_record(d: Dimensions, cone: TopCone, triangles_total: int) -> dict:
    """geometry.json's ``scaled``: every scaled dimension, derived ones and heights included."""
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
        # (the mesh ends the flight where less than meshes.TOP_CONE_FLIGHT_END_HEIGHT is left)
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
        scale_factor=d.scale,
    )
    return out
