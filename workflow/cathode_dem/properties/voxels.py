"""Voxel image of the filament section, and its exact (voxel-free) porosity.

The grid is aligned with the cylinder: grid axis 0 is the filament axis ``s``,
axes 1 and 2 span the cross-section. A voxel takes the phase of a sphere when its
centre lies inside that sphere (exact float centres and radii, no snapping).
Overlap rule: where an AM and a BC sphere overlap, the voxel is AM (BC is the
soft, fluid-like binder that the DEM lets overlap the rigid active material).
Voxels whose centre is outside the cylinder radius are OUTSIDE.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from cathode_dem.section.filament import local_coordinates

PORE, AM, BC, OUTSIDE = 0, 1, 2, 3
#: DEM particle type of each solid label.
TYPE_OF_LABEL = {AM: 1, BC: 2}


@dataclass(frozen=True)
class VoxelGrid:
    """Labels ``(n0, n1, n2)`` uint8; ``axial_range`` is ``s`` at the first and last grid faces."""

    labels: np.ndarray
    voxel_size: float
    axial_range: tuple[float, float]

    @property
    def domain(self) -> np.ndarray:
        """Voxels inside the cylinder."""
        return self.labels != OUTSIDE

    def fraction(self, label: int) -> float:
        """Volume fraction of ``label`` among the voxels inside the cylinder."""
        return float((self.labels == label).sum() / self.domain.sum())


def voxel_window(section: dict) -> tuple[float, float]:
    """Axial interval whose intersecting spheres all have their centres in the section.

    The section's selected interval shrunk by the largest radius at each end.
    """
    lo, hi = section["axial_range"]
    r_max = float(np.max(section["radius"], initial=0.0))
    if hi - lo <= 2.0 * r_max:
        raise ValueError(f"section interval {lo}..{hi} m is shorter than one particle diameter")
    return lo + r_max, hi - r_max


def voxelize(
    section: dict,
    cylinder: dict,
    voxels_per_bc_diameter: float,
    bc_diameter: float,
    axial_range: tuple[float, float] | None = None,
) -> VoxelGrid:
    """Label voxels PORE/AM/BC/OUTSIDE at ``bc_diameter / voxels_per_bc_diameter`` voxel size.

    ``axial_range`` defaults to :func:`voxel_window`; the grid has the largest whole
    number of layers that fits in it, centred. Across, it covers the cylinder disc.
    """
    h = bc_diameter / voxels_per_bc_diameter
    lo, hi = voxel_window(section) if axial_range is None else axial_range
    n0 = int(np.floor((hi - lo) / h + 1e-9))
    if n0 < 1:
        raise ValueError(f"voxel size {h} m exceeds the axial window {hi - lo} m")
    s0 = 0.5 * (lo + hi) - 0.5 * n0 * h
    radius = float(cylinder["radius"])
    n1 = int(np.ceil(2.0 * radius / h - 1e-9))
    corner = np.array([s0, -0.5 * n1 * h, -0.5 * n1 * h])
    shape = np.array([n0, n1, n1])
    centre_axes = [corner[k] + (np.arange(shape[k]) + 0.5) * h for k in range(3)]

    labels = np.zeros(tuple(shape), dtype=np.uint8)
    local = local_coordinates(section["x"], cylinder)
    rad = np.asarray(section["radius"], dtype=float)
    types = np.asarray(section["types"])
    # BC first, AM second: AM wins where the two overlap.
    for label in (BC, AM):
        of_type = types == TYPE_OF_LABEL[label]
        for c, r in zip(local[of_type], rad[of_type], strict=True):
            first = np.maximum(np.ceil((c - r - corner) / h - 0.5).astype(int), 0)
            last = np.minimum(np.floor((c + r - corner) / h - 0.5).astype(int), shape - 1)
            if np.any(last < first):
                continue
            d2 = [(centre_axes[k][first[k] : last[k] + 1] - c[k]) ** 2 for k in range(3)]
            inside = d2[0][:, None, None] + d2[1][None, :, None] + d2[2][None, None, :] <= r * r
            box = labels[first[0] : last[0] + 1, first[1] : last[1] + 1, first[2] : last[2] + 1]
            box[inside] = label
    outside = centre_axes[1][:, None] ** 2 + centre_axes[2][None, :] ** 2 > radius**2
    labels[:, outside] = OUTSIDE
    return VoxelGrid(labels=labels, voxel_size=h, axial_range=(s0, s0 + n0 * h))


def exact_porosity(
    section: dict,
    cylinder: dict,
    axial_range: tuple[float, float],
    n_points: int,
    seed: int,
) -> tuple[float, float]:
    """Pore fraction of the sphere set in the cylinder window, by Monte Carlo: (value, std error).

    Points are uniform in the cylinder between ``axial_range``; a point is solid if
    it lies in any sphere (KD-tree per distinct radius). Overlaps and the wall
    truncation are thus exact; only the sampling error ``sqrt(p (1 - p) / n)`` remains.
    """
    rng = np.random.default_rng(seed)
    local = local_coordinates(section["x"], cylinder)
    rad = np.asarray(section["radius"], dtype=float)
    trees = [(cKDTree(local[rad == r]), r) for r in np.unique(rad)]
    lo, hi = axial_range
    n_pore = 0
    for start in range(0, n_points, 200_000):
        n = min(200_000, n_points - start)
        rho = cylinder["radius"] * np.sqrt(rng.random(n))
        phi = 2.0 * np.pi * rng.random(n)
        pts = np.column_stack(
            [lo + (hi - lo) * rng.random(n), rho * np.cos(phi), rho * np.sin(phi)]
        )
        solid = np.zeros(n, dtype=bool)
        for tree, r in trees:
            dist, _ = tree.query(pts, k=1, distance_upper_bound=r * (1.0 + 1e-12))
            solid |= dist <= r
        n_pore += int(n - solid.sum())
    p = n_pore / n_points
    return p, float(np.sqrt(p * (1.0 - p) / n_points))
