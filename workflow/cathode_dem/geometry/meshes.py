"""Triangle meshes of every extruder part, on the dimension model: screws, walls, inlets.

Every surface is its own structured grid (no boolean unions): LIGGGHTS aborted on
the slivers unions produce, and grids keep the triangle count, which sets the
LIGGGHTS cost, small. A mesh is (vertices (n, 3), faces (m, 3)).
"""

from __future__ import annotations

import math

import numpy as np

from cathode_dem.geometry import GeometryError
from cathode_dem.geometry.dimensions import Dimensions, Screw, TopCone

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
#: Under the top cone the flight ends where its height falls below this share of the
#: channel depth (lower, its land rows would crowd the flank foot into slivers).
TOP_CONE_FLIGHT_END_HEIGHT = 0.3


def check_resolution(resolution: dict) -> dict:
    """The mesh resolution: the defaults, overridden by ``resolution``, every value checked."""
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


def _quad(a: int, b: int, c: int, e: int, pts: np.ndarray) -> list[tuple[int, int, int]]:
    """Split quad a-b-c-e (cyclic) along its shorter diagonal."""
    if np.linalg.norm(pts[a] - pts[c]) <= np.linalg.norm(pts[b] - pts[e]):
        return [(a, b, c), (a, c, e)]
    return [(a, b, e), (b, c, e)]


def grid_faces(ids: np.ndarray, pts: np.ndarray, periodic: bool = True) -> np.ndarray:
    """Triangles of a structured grid of vertex ids (rows, columns); columns wrap if periodic."""
    rows, cols = ids.shape
    faces = []
    for i in range(rows - 1):
        for j in range(cols if periodic else cols - 1):
            k = (j + 1) % cols
            faces += _quad(ids[i, j], ids[i, k], ids[i + 1, k], ids[i + 1, j], pts)
    return np.array(faces, dtype=int)


def tube_volume(pts: np.ndarray, faces: np.ndarray) -> float:
    """Signed volume of a closed mesh, or of a tube closed by horizontal planes."""
    tri = pts[faces]
    area = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centre = tri.mean(axis=1)
    return float(0.5 * np.sum(centre[:, 0] * area[:, 0] + centre[:, 1] * area[:, 1]))


def tube_volume_below(pts: np.ndarray, faces: np.ndarray, z_cut: float) -> float:
    """Signed volume of the part of a closed mesh below the plane z = ``z_cut``.

    Triangles are clipped at the plane; the open cut closes with a horizontal face,
    which adds nothing to the x-y divergence sum of ``tube_volume``.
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
    return tube_volume(flat, np.arange(len(flat)).reshape(-1, 3))


def oriented(pts: np.ndarray, faces: np.ndarray, outward: bool) -> np.ndarray:
    """Faces wound so that normals point out of (or into) the enclosed volume."""
    return faces if (tube_volume(pts, faces) > 0) == outward else faces[:, ::-1]


def _facing_down(pts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = pts[faces]
    nz = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]
    return faces if nz.sum() < 0 else faces[:, ::-1]


def screw_mesh(
    d: Dimensions, scr: Screw, res: dict, cone: TopCone
) -> tuple[np.ndarray, np.ndarray]:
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
    return pts_arr, oriented(pts_arr, faces_arr, outward=True)


def _cone_cap(
    scr: Screw, cone: TopCone, pts: np.ndarray, ring: np.ndarray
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


def _barrel_loop(d: Dimensions, left: Screw, z_rows: np.ndarray, n_lobe: int) -> np.ndarray:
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


def _union_contour(d: Dimensions, left: Screw, z: float, n: int) -> np.ndarray:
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


def fan(centre: np.ndarray, ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A fan of triangles from ``centre`` to each edge of the closed polygon ``ring``."""
    pts = np.vstack([centre, ring])
    n = len(ring)
    faces = np.array([(0, 1 + j, 1 + (j + 1) % n) for j in range(n)], dtype=int)
    return pts, faces


def wall_meshes(d: Dimensions, left: Screw, res: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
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
        oriented(pts, grid_faces(np.arange(rows * cols).reshape(rows, cols), pts), False),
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
    out["throat"] = (pts, oriented(pts, grid_faces(ids, pts), False))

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
    out["die"] = (pts, oriented(pts, grid_faces(ids, pts), False))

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
    out["filament"] = (pts, oriented(pts, grid_faces(ids, pts), False))
    pts, faces = fan(np.array([0.0, 0.0, -length_f]), fil[-1])
    out["outlet"] = (pts, _facing_down(pts, faces))
    return out


def inlet_blocks(d: Dimensions, throat_ring: np.ndarray, screw_top_z: float, margin: float) -> dict:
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


def inlet_face(block: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """An inlet's face: the top of its block, two triangles facing down."""
    x0, x1, y0, y1, _, z = block
    pts = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]])
    return pts, _facing_down(pts, np.array([[0, 1, 2], [0, 2, 3]]))
