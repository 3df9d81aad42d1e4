"""Each mesh rule rejects a mesh built to violate it; distances and clearances are exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cathode_dem.geometry import GeometryError
from cathode_dem.geometry.meshcheck import (
    Mesh,
    MeshRules,
    RotatingMesh,
    check_in_box,
    check_mesh,
    check_screw_clearances,
    edge_neighbour_counts,
    rotate,
    triangle_distances,
)

from tests.conftest import mesh_distance


def grid(n: int = 4, z: float = 0.0, offset: float = 0.0) -> Mesh:
    """A flat structured grid: every quad split in two (interior vertices in six triangles)."""
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    vertices = np.c_[x.ravel() + offset, y.ravel(), np.full(x.size, z)]
    ids = np.arange(x.size).reshape(n + 1, n + 1)
    faces = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = ids[i, j], ids[i + 1, j], ids[i + 1, j + 1], ids[i, j + 1]
            faces += [(a, b, c), (a, c, d)]
    return Mesh("grid", vertices, np.array(faces))


def with_extra(mesh: Mesh, vertices: list, faces: list) -> Mesh:
    """``mesh`` plus extra vertices (indexed after the existing ones) and faces."""
    v = np.vstack([mesh.vertices, np.array(vertices, float).reshape(-1, 3)])
    return Mesh("bad", v, np.vstack([mesh.faces, np.array(faces, int).reshape(-1, 3)]))


def test_structured_grid_passes_and_counts_edge_neighbours() -> None:
    mesh = grid()
    stats = check_mesh(mesh)
    assert stats["triangles"] == 32
    assert stats["max_neighbours"] == 3
    # interior vertices are shared by six triangles: LIGGGHTS counts edge neighbours only
    counts = np.bincount(mesh.faces.ravel())
    assert counts.max() == 6


def test_rejects_non_finite() -> None:
    mesh = grid()
    v = mesh.vertices.copy()
    v[0, 0] = np.nan
    with pytest.raises(GeometryError, match="'bad'.*non-finite"):
        check_mesh(Mesh("bad", v, mesh.faces))


def test_rejects_degenerate_element() -> None:
    n = len(grid().vertices)
    bad = with_extra(grid(), [[10, 0, 0], [11, 0, 0], [12, 0, 0]], [[n, n + 1, n + 2]])
    with pytest.raises(GeometryError, match="'bad'.*degenerate.*facet 33"):
        check_mesh(bad)


def test_rejects_repeated_vertex() -> None:
    bad = with_extra(grid(), [], [[0, 0, 1]])
    with pytest.raises(GeometryError, match="degenerate"):
        check_mesh(bad)


def test_rejects_duplicate_element() -> None:
    mesh = grid()
    bad = with_extra(mesh, [], [mesh.faces[5][::-1]])
    with pytest.raises(GeometryError, match="'bad'.*duplicate.*facet 6"):
        check_mesh(bad)


def test_rejects_overlapping_coplanar_elements() -> None:
    mesh = grid()
    a, b, c = mesh.faces[0]
    va, vb, vc = mesh.vertices[[a, b, c]]
    inner = 0.5 * (va + vb) + 0.6 * (vc - 0.5 * (va + vb))  # folded onto face 0's side of a-b
    n = len(mesh.vertices)
    bad = with_extra(mesh, [inner], [[a, b, n]])
    with pytest.raises(GeometryError, match="'bad'.*coplanar.*overlap"):
        check_mesh(bad)


def test_rejects_too_many_edge_neighbours() -> None:
    # seven pages around one spine edge: each page shares that edge with six others
    pages = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    faces = []
    for k in range(7):
        phi = 2 * math.pi * k / 7
        pages.append([math.cos(phi), math.sin(phi), 0.5])
        faces.append([0, 1, 2 + k])
    bad = Mesh("book", np.array(pages), np.array(faces))
    assert edge_neighbour_counts(bad.faces).tolist() == [6] * 7
    with pytest.raises(GeometryError, match="'book'.*more than 5 edge neighbours"):
        check_mesh(bad)
    check_mesh(Mesh("book5", bad.vertices[:8], bad.faces[:6]))  # six pages: five neighbours


def test_rejects_small_angle() -> None:
    n = len(grid().vertices)
    tip = [10 + 1 / math.tan(math.radians(1.5)), 0.0, 0.0]  # isosceles sliver, 3 deg apex
    bad = with_extra(grid(), [[10, -1, 0], [10, 1, 0], tip], [[n, n + 1, n + 2]])
    with pytest.raises(GeometryError, match=r"'bad'.*angle below 5.0 deg \(smallest 3"):
        check_mesh(bad)
    check_mesh(bad, MeshRules(min_angle_deg=1.0, max_aspect=100.0))


def test_rejects_high_aspect_ratio() -> None:
    n = len(grid().vertices)
    apex = [10.5, 0.5 * math.tan(math.radians(6.0)), 0.0]  # angles 6, 6, 168 deg
    bad = with_extra(grid(), [[10, 0, 0], [11, 0, 0], apex], [[n, n + 1, n + 2]])
    with pytest.raises(GeometryError, match="'bad'.*aspect ratio above 8"):
        check_mesh(bad, MeshRules(max_aspect=8.0))


def test_min_angle_must_exceed_liggghts_limit() -> None:
    with pytest.raises(GeometryError, match="hard limit"):
        check_mesh(grid(), MeshRules(min_angle_deg=0.01))


def test_rejects_points_outside_box() -> None:
    check_in_box("grid", grid().vertices, [-1, 5, -1, 5, -1, 1])
    with pytest.raises(GeometryError, match="'grid'.*outside the simulation box"):
        check_in_box("grid", grid().vertices, [-1, 3, -1, 5, -1, 1])


def test_rotate_right_hand_rule() -> None:
    out = rotate(
        np.array([[2.0, 0.0, 0.0]]), np.array([1.0, 0.0, 0.0]), np.array([0, 0, 2.0]), math.pi / 2
    )
    np.testing.assert_allclose(out, [[1.0, 1.0, 0.0]], atol=1e-12)


def test_triangle_distances_exact() -> None:
    t = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], float)
    parallel = t + [0.2, 0.2, 0.3]
    assert triangle_distances(t, parallel)[0] == pytest.approx(0.3)
    crossing = np.array([[[0.2, 0.2, -1], [0.3, 0.2, 1], [0.2, 0.3, 1]]], float)
    assert triangle_distances(t, crossing)[0] == 0.0
    skew = np.array([[[0.5, -1, 0.25], [0.5, 1, 0.25], [0.5, 0, 3.0]]], float)
    beyond = np.array([[[2, -1, 0.5], [2, 1, 0.5], [3, 0, 0.5]]], float)
    assert triangle_distances(t, beyond)[0] == pytest.approx(math.hypot(1.0, 0.5))
    assert triangle_distances(t, skew)[0] == pytest.approx(0.25)


def test_mesh_distance_between_grids() -> None:
    assert mesh_distance(grid(), grid(z=0.05), cutoff=1.0) == pytest.approx(0.05)
    assert mesh_distance(grid(), grid(z=5.0), cutoff=1.0) == 1.0  # capped


def _paddle(name: str, x: float) -> Mesh:
    """A flat blade from the axis x = const outwards along +y, 1 long."""
    v = np.array([[x, 0.0, 0.0], [x, 1.0, 0.0], [x, 1.0, 1.0], [x, 0.0, 1.0]])
    return Mesh(name, v, np.array([[0, 1, 2], [0, 2, 3]]))


def test_clearance_check_rejects_screws_that_collide_when_turning() -> None:
    # two blades on parallel axes 1.5 apart: they clear at 0 deg but sweep through each other
    left = RotatingMesh(_paddle("screw_left", 0.0), np.zeros(3), np.array([0, 0, 1.0]), 1)
    right = RotatingMesh(
        _paddle("screw_right", 1.5), np.array([1.5, 0, 0]), np.array([0, 0, 1.0]), -1
    )
    far = Mesh("barrel", np.array([[10.0, 0, 0], [11, 0, 0], [10, 1, 0]]), np.array([[0, 1, 2]]))
    with pytest.raises(GeometryError, match="'screw_left' and 'screw_right'.*rotation angle"):
        check_screw_clearances([left, right], [far], 0.01, 5.0, cutoff=0.1)


def test_clearance_check_rejects_screw_hitting_barrel() -> None:
    blade = RotatingMesh(_paddle("screw_left", 0.0), np.zeros(3), np.array([0, 0, 1.0]), 1)
    wall = grid(n=2, z=0.0, offset=-1.0)
    wall = Mesh("barrel", wall.vertices[:, [0, 2, 1]] + [0.0, 0.9, -0.5], wall.faces)
    with pytest.raises(GeometryError, match="'screw_left' and 'barrel'"):
        check_screw_clearances([blade], [wall], 0.01, 10.0, cutoff=0.5)


def test_clearance_check_reports_every_angle() -> None:
    blade = RotatingMesh(_paddle("screw_left", 0.0), np.zeros(3), np.array([0, 0, 1.0]), -1)
    ring = grid(n=2, z=-0.2, offset=-1.0)
    out = check_screw_clearances(
        [blade], [Mesh("floor", ring.vertices, ring.faces)], 0.1, 30.0, 0.5
    )
    assert len(out["angles_deg"]) == 12
    np.testing.assert_allclose(out["screw_walls"], 0.2)
