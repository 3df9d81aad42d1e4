"""Mesh validation before LIGGGHTS sees a mesh: element quality, topology, box and screw clearances.

LIGGGHTS 3.8 halts on bad meshes, sometimes without a message (see fix mesh/surface,
"Quality checks"). These checks apply its rules, stricter where it helps, and raise
GeometryError naming the mesh and the defect.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from cathode_dem.geometry import GeometryError

#: LIGGGHTS hard limit: no element angle below this (degrees).
LIGGGHTS_MIN_ANGLE_DEG = 0.0181185
#: LIGGGHTS limit on neighbours (elements sharing an edge) per element.
LIGGGHTS_MAX_NEIGHBOURS = 5


@dataclass(frozen=True)
class Mesh:
    """A named triangle mesh: vertices (n, 3) in m, faces (m, 3) vertex indices."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray


@dataclass(frozen=True)
class MeshRules:
    """Thresholds of the element checks (defaults safer than LIGGGHTS' own limits)."""

    min_angle_deg: float = 5.0
    #: Longest edge over the inradius, normalised so that an equilateral triangle is 1.
    max_aspect: float = 12.0
    max_neighbours: int = LIGGGHTS_MAX_NEIGHBOURS
    #: Faces whose normals differ by less than this are coplanar (overlap check).
    coplanar_tol_deg: float = 0.01


@dataclass(frozen=True)
class RotatingMesh:
    """A screw mesh that turns about ``axis`` (unit) through ``origin``; ``sense`` = +1 or -1."""

    mesh: Mesh
    origin: np.ndarray
    axis: np.ndarray
    sense: int


def _facets(indices: np.ndarray, limit: int = 5) -> str:
    shown = ", ".join(str(int(i) + 1) for i in indices[:limit])
    more = f" and {len(indices) - limit} more" if len(indices) > limit else ""
    return f"facet {shown}{more}"


def element_angles(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The three interior angles (degrees) of every triangle, shape (m, 3)."""
    tri = vertices[faces]
    angles = np.empty(faces.shape, dtype=float)
    for k in range(3):
        e1 = tri[:, (k + 1) % 3] - tri[:, k]
        e2 = tri[:, (k + 2) % 3] - tri[:, k]
        cos = np.einsum("ij,ij->i", e1, e2) / (
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        )
        angles[:, k] = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return angles


def aspect_ratios(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Longest edge over inradius, normalised to 1 for an equilateral triangle."""
    tri = vertices[faces]
    edges = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    with np.errstate(divide="ignore"):
        return edges.max(axis=1) * edges.sum(axis=1) / (4.0 * np.sqrt(3.0) * area)


def edge_neighbour_counts(faces: np.ndarray) -> np.ndarray:
    """Per element, the number of other elements sharing one of its edges (LIGGGHTS' count)."""
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, inverse, counts = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    return (counts[inverse.ravel()] - 1).reshape(-1, 3).sum(axis=1)


def _shared_edge_pairs(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All (face i, face j, edge) with i < j sharing an edge; edge as two vertex indices."""
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    owner = np.repeat(np.arange(len(faces)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, owner = edges[order], owner[order]
    starts = np.flatnonzero(np.r_[True, np.any(edges[1:] != edges[:-1], axis=1)])
    ends = np.r_[starts[1:], len(edges)]
    fi, fj, ed = [], [], []
    for lo, hi in zip(starts[ends - starts > 1], ends[ends - starts > 1], strict=True):
        for a in range(lo, hi):
            for b in range(a + 1, hi):
                fi.append(owner[a])
                fj.append(owner[b])
                ed.append(edges[a])
    return np.array(fi, dtype=int), np.array(fj, dtype=int), np.array(ed, dtype=int).reshape(-1, 2)


def check_mesh(mesh: Mesh, rules: MeshRules | None = None) -> dict:
    """Apply every element rule to ``mesh``; return its statistics or raise GeometryError.

    Rules, in order: finite coordinates; no degenerate element; no duplicate element;
    no coplanar edge-sharing elements that overlap; at most ``max_neighbours``
    elements sharing an edge with any element (LIGGGHTS counts edge neighbours, so a
    vertex shared by six triangles of a structured grid is fine); every angle above
    ``min_angle_deg``; aspect ratio at most ``max_aspect``.
    """
    rules = rules or MeshRules()
    if rules.min_angle_deg <= LIGGGHTS_MIN_ANGLE_DEG:
        raise GeometryError(
            f"min_angle_deg = {rules.min_angle_deg!r}: must exceed the LIGGGHTS hard limit "
            f"{LIGGGHTS_MIN_ANGLE_DEG} deg"
        )
    name, v, f = mesh.name, np.asarray(mesh.vertices, float), np.asarray(mesh.faces, int)
    if len(f) == 0:
        raise GeometryError(f"mesh '{name}': has no elements")
    if not np.all(np.isfinite(v)):
        raise GeometryError(f"mesh '{name}': non-finite vertex coordinates")
    tri = v[f]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    longest = np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2).max(axis=1)
    repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])
    bad = np.flatnonzero(repeated | (area <= 1e-12 * longest**2))
    if len(bad):
        raise GeometryError(
            f"mesh '{name}': {len(bad)} degenerate element(s) (zero area or a repeated "
            f"vertex), {_facets(bad)}"
        )
    _, first, counts = np.unique(np.sort(f, axis=1), axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        dup = np.sort(first[counts > 1])
        raise GeometryError(f"mesh '{name}': {len(dup)} duplicate element(s), {_facets(dup)}")
    fi, fj, ed = _shared_edge_pairs(f)
    if len(fi):
        normal = cross / (2.0 * area)[:, None]
        coplanar = np.abs(np.einsum("ij,ij->i", normal[fi], normal[fj])) >= np.cos(
            np.radians(rules.coplanar_tol_deg)
        )
        a, b = v[ed[:, 0]], v[ed[:, 1]]
        edge_normal = np.cross(b - a, normal[fi])
        third_i = v[f[fi]].sum(axis=1) - a - b
        third_j = v[f[fj]].sum(axis=1) - a - b
        side_i = np.einsum("ij,ij->i", third_i - a, edge_normal)
        side_j = np.einsum("ij,ij->i", third_j - a, edge_normal)
        overlap = np.flatnonzero(coplanar & (side_i * side_j > 0.0))
        if len(overlap):
            raise GeometryError(
                f"mesh '{name}': {len(overlap)} pair(s) of coplanar elements share an edge and "
                f"overlap, {_facets(np.c_[fi[overlap], fj[overlap]].ravel())}"
            )
    neighbours = edge_neighbour_counts(f)
    bad = np.flatnonzero(neighbours > rules.max_neighbours)
    if len(bad):
        raise GeometryError(
            f"mesh '{name}': {len(bad)} element(s) with more than {rules.max_neighbours} "
            f"edge neighbours (up to {neighbours.max()}), {_facets(bad)}"
        )
    angles = element_angles(v, f).min(axis=1)
    bad = np.flatnonzero(angles < rules.min_angle_deg)
    if len(bad):
        raise GeometryError(
            f"mesh '{name}': {len(bad)} element(s) with an angle below {rules.min_angle_deg} deg "
            f"(smallest {angles.min():.3g} deg), {_facets(bad[np.argsort(angles[bad])])}"
        )
    aspect = aspect_ratios(v, f)
    bad = np.flatnonzero(aspect > rules.max_aspect)
    if len(bad):
        raise GeometryError(
            f"mesh '{name}': {len(bad)} element(s) with aspect ratio above {rules.max_aspect} "
            f"(largest {aspect.max():.3g}), {_facets(bad[np.argsort(-aspect[bad])])}"
        )
    return {
        "triangles": len(f),
        "min_angle_deg": float(angles.min()),
        "max_aspect": float(aspect.max()),
        "max_neighbours": int(neighbours.max()),
    }


def check_in_box(name: str, points: np.ndarray, box: Sequence[float]) -> None:
    """Raise GeometryError if any point lies outside ``box`` = [xlo, xhi, ylo, yhi, zlo, zhi]."""
    lo, hi = np.asarray(box[0::2], float), np.asarray(box[1::2], float)
    outside = np.flatnonzero(np.any((points < lo) | (points > hi), axis=1))
    if len(outside):
        raise GeometryError(
            f"mesh '{name}': {len(outside)} point(s) outside the simulation box {list(box)}, "
            f"e.g. {points[outside[0]].tolist()}"
        )


def rotate(points: np.ndarray, origin: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotate ``points`` by ``angle`` (rad, right-hand rule) about ``axis`` through ``origin``."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    p = points - origin
    c, s = np.cos(angle), np.sin(angle)
    return origin + p * c + np.cross(k, p) * s + np.outer(p @ k, k) * (1.0 - c)


# -- exact triangle-triangle distances (vectorised over pairs) ---------------------------


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(_dot(p - a, ab) / _dot(ab, ab), 0.0, 1.0)
    return np.linalg.norm(p - a - t[..., None] * ab, axis=-1)


def _point_triangle(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    n = np.cross(b - a, c - a)
    n_hat = n / np.linalg.norm(n, axis=-1, keepdims=True)
    height = _dot(p - a, n_hat)
    q = p - height[..., None] * n_hat
    inside = (
        (_dot(np.cross(b - a, q - a), n) >= 0.0)
        & (_dot(np.cross(c - b, q - b), n) >= 0.0)
        & (_dot(np.cross(a - c, q - c), n) >= 0.0)
    )
    edge = np.minimum(
        np.minimum(_point_segment(p, a, b), _point_segment(p, b, c)), _point_segment(p, c, a)
    )
    return np.where(inside, np.abs(height), edge)


def _segment_segment(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    b, c = _dot(d1, d2), _dot(d1, r)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e
        s = np.where(
            t < 0.0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a, 0.0, 1.0), s)
        )
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p1 + d1 * s[..., None] - p2 - d2 * t[..., None], axis=-1)


def _segment_hits_triangle(
    p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray
) -> np.ndarray:
    d, ab, ac = q - p, b - a, c - a
    h = np.cross(d, ac)
    det = _dot(ab, h)
    ok = np.abs(det) > 1e-14 * np.linalg.norm(d, axis=-1) * np.linalg.norm(
        ab, axis=-1
    ) * np.linalg.norm(ac, axis=-1)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    sv = p - a
    u = inv * _dot(sv, h)
    qv = np.cross(sv, ab)
    v = inv * _dot(d, qv)
    t = inv * _dot(ac, qv)
    return ok & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t >= 0.0) & (t <= 1.0)


def triangle_distances(ta: np.ndarray, tb: np.ndarray) -> np.ndarray:
    """Exact distances between triangle pairs ta[k], tb[k] (P, 3, 3); 0 where they intersect."""
    d = np.full(len(ta), np.inf)
    for i in range(3):
        d = np.minimum(d, _point_triangle(ta[:, i], tb[:, 0], tb[:, 1], tb[:, 2]))
        d = np.minimum(d, _point_triangle(tb[:, i], ta[:, 0], ta[:, 1], ta[:, 2]))
    hit = np.zeros(len(ta), dtype=bool)
    for i in range(3):
        pa, qa = ta[:, i], ta[:, (i + 1) % 3]
        hit |= _segment_hits_triangle(pa, qa, tb[:, 0], tb[:, 1], tb[:, 2])
        hit |= _segment_hits_triangle(tb[:, i], tb[:, (i + 1) % 3], ta[:, 0], ta[:, 1], ta[:, 2])
        for j in range(3):
            d = np.minimum(d, _segment_segment(pa, qa, tb[:, j], tb[:, (j + 1) % 3]))
    return np.where(hit, 0.0, d)


@dataclass(frozen=True)
class _Prepared:
    triangles: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    normals: np.ndarray
    tree: cKDTree


def _prepare(vertices: np.ndarray, faces: np.ndarray) -> _Prepared:
    tri = vertices[faces]
    centres = tri.mean(axis=1)
    radii = np.linalg.norm(tri - centres[:, None], axis=2).max(axis=1)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return _Prepared(tri, centres, radii, normals, cKDTree(centres))


def _plane_gap(tri: np.ndarray, normal: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Lower bound of the distance between triangles: how far ``other`` lies off ``tri``'s plane."""
    h = np.einsum("ikj,ij->ik", other - tri[:, :1], normal)
    return np.maximum(np.maximum(h.min(axis=1), -h.max(axis=1)), 0.0)


def _distance(a: _Prepared, b: _Prepared, cutoff: float) -> tuple[float, int, int]:
    """Smallest distance between two meshes (capped at ``cutoff``) and the facets where it is.

    Candidate pairs come from bounding spheres; exact distances are computed in
    order of a lower bound (spheres, planes) until no remaining pair can be closer.
    """
    pairs = a.tree.sparse_distance_matrix(
        b.tree, a.radii.max() + b.radii.max() + cutoff, output_type="ndarray"
    )
    i, j = pairs["i"], pairs["j"]
    bound = pairs["v"] - a.radii[i] - b.radii[j]
    keep = bound < cutoff
    i, j, bound = i[keep], j[keep], bound[keep]
    ta, tb = a.triangles[i], b.triangles[j]
    bound = np.maximum(bound, _plane_gap(ta, a.normals[i], tb))
    bound = np.maximum(bound, _plane_gap(tb, b.normals[j], ta))
    order = np.argsort(bound)
    order = order[bound[order] < cutoff]
    best, best_i, best_j = cutoff, -1, -1
    for start in range(0, len(order), 256):
        chunk = order[start : start + 256]
        if bound[chunk[0]] >= best:
            break
        d = triangle_distances(ta[chunk], tb[chunk])
        k = int(np.argmin(d))
        if d[k] < best:
            best, best_i, best_j = float(d[k]), int(i[chunk[k]]), int(j[chunk[k]])
    return best, best_i, best_j


def check_screw_clearances(
    screws: Sequence[RotatingMesh],
    walls: Sequence[Mesh],
    min_clearance: float,
    angle_step_deg: float,
    cutoff: float,
) -> dict:
    """Turn all screws together through one revolution and check every clearance.

    At each angle (step ``angle_step_deg``) every screw is rotated by ``sense *
    angle`` about its own axis (same rpm for all); the distances screw-screw and
    screw-static walls must be at least ``min_clearance``. Returns the angles (deg)
    and the minimum distances per angle, capped at ``cutoff``.
    """
    angles = np.arange(0.0, 360.0, angle_step_deg)
    static = [_prepare(w.vertices, w.faces) for w in walls]
    screw_screw = np.full(len(angles), cutoff)
    screw_walls = np.full(len(angles), cutoff)
    for k, angle in enumerate(angles):
        moved = [
            _prepare(
                rotate(s.mesh.vertices, s.origin, s.axis, s.sense * np.radians(angle)), s.mesh.faces
            )
            for s in screws
        ]
        for m, s in zip(moved, screws, strict=True):
            for w, wp in zip(walls, static, strict=True):
                d, fi, fj = _distance(m, wp, cutoff)
                screw_walls[k] = min(screw_walls[k], d)
                if d < min_clearance:
                    raise GeometryError(
                        f"meshes '{s.mesh.name}' and '{w.name}': clearance {d:.3g} m below the "
                        f"minimum {min_clearance:.3g} m at rotation angle {angle:g} deg "
                        f"(facets {fi + 1} and {fj + 1})"
                    )
        for p in range(len(screws)):
            for q in range(p + 1, len(screws)):
                d, fi, fj = _distance(moved[p], moved[q], cutoff)
                screw_screw[k] = min(screw_screw[k], d)
                if d < min_clearance:
                    raise GeometryError(
                        f"meshes '{screws[p].mesh.name}' and '{screws[q].mesh.name}': clearance "
                        f"{d:.3g} m below the minimum {min_clearance:.3g} m at rotation angle "
                        f"{angle:g} deg (facets {fi + 1} and {fj + 1})"
                    )
    return {"angles_deg": angles, "screw_screw": screw_screw, "screw_walls": screw_walls}
