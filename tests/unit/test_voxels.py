"""Voxel image: exact sphere stamping, overlap rule, axis alignment, exact porosity, speed."""

import time

import numpy as np
import pytest
from cathode_dem.properties import voxels
from cathode_dem.section.filament import cylinder_frame, extract_section

CYL = {"origin": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, -1.0], "radius": 20e-6, "length": 100e-6}


def _section(x, types, radius, cylinder=CYL, margin=0.0):
    n = len(types)
    particles = {
        "ids": np.arange(n),
        "types": np.asarray(types),
        "x": np.asarray(x, dtype=float),
        "v": np.zeros((n, 3)),
        "radius": np.asarray(radius, dtype=float),
    }
    return extract_section(particles, cylinder, margin)


def _random_section(n, seed, cylinder=CYL):
    rng = np.random.default_rng(seed)
    rho = cylinder["radius"] * np.sqrt(rng.random(n))
    phi = 2 * np.pi * rng.random(n)
    s = cylinder["length"] * rng.random(n)
    frame = cylinder_frame(cylinder)
    x = (
        np.asarray(cylinder["origin"])
        + np.column_stack([s, rho * np.cos(phi), rho * np.sin(phi)]) @ frame
    )
    types = rng.choice([1, 2], n, p=[0.1, 0.9])
    return _section(x, types, np.where(types == 1, 5e-6, 2.5e-6), cylinder)


def test_sphere_stamped_with_exact_centre():
    centre = [0.37e-6, -1.21e-6, -50.3e-6]
    section = _section([centre], [2], [2.5e-6])
    grid = voxels.voxelize(section, CYL, 5.0, 5e-6)
    h = grid.voxel_size
    n0, n1, n2 = grid.labels.shape
    s = grid.axial_range[0] + (np.arange(n0) + 0.5) * h
    u = (np.arange(n1) + 0.5 - n1 / 2) * h
    w = (np.arange(n2) + 0.5 - n2 / 2) * h
    # local frame of axis (0,0,-1): e0 = -z, e1, e2 from cylinder_frame
    frame = cylinder_frame(CYL)
    c = np.asarray(centre) @ frame.T
    d2 = (s[:, None, None] - c[0]) ** 2 + (u[None, :, None] - c[1]) ** 2
    d2 = d2 + (w[None, None, :] - c[2]) ** 2
    assert np.array_equal(grid.labels == voxels.BC, d2 <= (2.5e-6) ** 2)


def test_sphere_volume_converges():
    section = _section([[0.1e-6, 0.2e-6, -50e-6]], [1], [5e-6])
    volume = 4 / 3 * np.pi * (5e-6) ** 3
    errors = []
    for res in (2.0, 4.0, 8.0):
        grid = voxels.voxelize(section, CYL, res, 5e-6)
        errors.append(abs((grid.labels == voxels.AM).sum() * grid.voxel_size**3 / volume - 1))
    assert errors[-1] < 0.01 and errors[-1] < errors[0]


def test_overlap_goes_to_am_and_outside_is_outside():
    section = _section([[0, 0, -50e-6], [5e-6, 0, -50e-6]], [1, 2], [5e-6, 2.5e-6])
    grid = voxels.voxelize(section, CYL, 5.0, 5e-6)
    alone = voxels.voxelize(_section([[0, 0, -50e-6]], [1], [5e-6]), CYL, 5.0, 5e-6)
    assert np.array_equal(grid.labels == voxels.AM, alone.labels == voxels.AM)
    assert (grid.labels == voxels.BC).sum() > 0
    swapped = _section([[5e-6, 0, -50e-6], [0, 0, -50e-6]], [2, 1], [2.5e-6, 5e-6])
    assert np.array_equal(voxels.voxelize(swapped, CYL, 5.0, 5e-6).labels, grid.labels)
    n1 = grid.labels.shape[1]
    u = (np.arange(n1) + 0.5 - n1 / 2) * grid.voxel_size
    outside = u[:, None] ** 2 + u[None, :] ** 2 > CYL["radius"] ** 2
    assert np.all((grid.labels == voxels.OUTSIDE) == outside[None])
    assert grid.domain.sum() == grid.labels.shape[0] * (~outside).sum()


def test_grid_axis_0_follows_the_filament_axis():
    section = _random_section(300, seed=1)
    base = voxels.voxelize(section, CYL, 4.0, 5e-6)
    tilted = dict(CYL, axis=list(np.array([1.0, 2.0, -2.0]) / 3.0), origin=[5e-6, 0, 1e-6])
    frame_a, frame_b = cylinder_frame(CYL), cylinder_frame(tilted)
    x = (section["x"] - CYL["origin"]) @ frame_a.T @ frame_b + tilted["origin"]
    moved = voxels.voxelize(dict(section, x=x), tilted, 4.0, 5e-6)
    assert base.labels.shape == moved.labels.shape
    assert (base.labels != moved.labels).mean() < 1e-4  # only round-off ties may differ


def test_window_keeps_spheres_whole():
    section = _random_section(200, seed=2)
    lo, hi = voxels.voxel_window(section)
    assert lo == pytest.approx(section["axial_range"][0] + 5e-6)
    grid = voxels.voxelize(section, CYL, 4.0, 5e-6)
    eps = 1e-9 * grid.voxel_size
    assert lo - eps <= grid.axial_range[0] and grid.axial_range[1] <= hi + eps
    assert hi - lo - (grid.axial_range[1] - grid.axial_range[0]) < grid.voxel_size


def test_exact_porosity_single_sphere_and_lens():
    r = 5e-6
    section = _section([[0, 0, -50e-6], [0, 0, -57e-6]], [1, 1], [r, r])
    window = (20e-6, 80e-6)
    cyl_volume = np.pi * CYL["radius"] ** 2 * 60e-6
    d = 7e-6
    lens = np.pi * (4 * r + d) * (2 * r - d) ** 2 / 12
    exact = 1 - (2 * 4 / 3 * np.pi * r**3 - lens) / cyl_volume
    p, se = voxels.exact_porosity(section, CYL, window, 400_000, seed=3)
    assert abs(p - exact) < 4 * se
    assert se == pytest.approx(np.sqrt(p * (1 - p) / 400_000))
    assert voxels.exact_porosity(section, CYL, window, 400_000, seed=3) == (p, se)


def test_voxel_porosity_matches_exact_with_wall_truncation():
    section = _random_section(900, seed=4)
    grid = voxels.voxelize(section, CYL, 8.0, 5e-6)
    p, se = voxels.exact_porosity(section, CYL, grid.axial_range, 300_000, seed=5)
    assert 0.2 < p < 0.8
    assert abs(grid.fraction(voxels.PORE) - p) < 0.01


def test_voxelize_100_cubed_is_fast():
    cyl = {"origin": [0, 0, 0], "axis": [0, 0, -1], "radius": 50e-6, "length": 110e-6}
    section = _random_section(3000, seed=6, cylinder=cyl)
    t0 = time.perf_counter()
    grid = voxels.voxelize(section, cyl, 5.0, 5e-6)
    elapsed = time.perf_counter() - t0
    assert grid.labels.shape == (100, 100, 100)
    assert elapsed < 2.0
