"""How evenly a static LIGGGHTS processor grid splits a state's particles.

LIGGGHTS 3.8 as packaged has no load balancing: ``processors Px Py Pz`` cuts the box
into Px x Py x Pz equal bricks for the whole run, and each rank integrates the
particles of its brick. The rank with the most particles sets the pace of every step,
so a grid's cost is its imbalance, the largest brick's count over the mean. This module
computes that from positions alone (no run), for every grid of a rank count.
"""

from __future__ import annotations

import numpy as np

#: Fewer particles per rank than this and communication outweighs the work it shares
#: (LIGGGHTS/LAMMPS strong scaling flattens at a few thousand atoms per core).
MIN_PARTICLES_PER_RANK = 1000


def grids(ranks: int) -> list[tuple[int, int, int]]:
    """Every processor grid (Px, Py, Pz) with Px * Py * Pz == ranks."""
    if ranks < 1:
        raise ValueError(f"ranks = {ranks}: must be at least 1")
    found = []
    for px in range(1, ranks + 1):
        if ranks % px:
            continue
        for py in range(1, ranks // px + 1):
            if (ranks // px) % py == 0:
                found.append((px, py, ranks // px // py))
    return found


def brick_counts(x: np.ndarray, box: list[float], grid: tuple[int, int, int]) -> np.ndarray:
    """Particles in each brick of ``grid`` over ``box`` (xlo xhi ylo yhi zlo zhi), shape grid."""
    lo, hi = np.asarray(box[0::2], float), np.asarray(box[1::2], float)
    cells = np.asarray(grid)
    index = np.floor((np.asarray(x, float) - lo) / (hi - lo) * cells).astype(int)
    index = np.clip(index, 0, cells - 1)
    flat = np.ravel_multi_index(index.T, grid)
    return np.bincount(flat, minlength=int(np.prod(grid))).reshape(grid)


def imbalance(counts: np.ndarray) -> float:
    """The largest brick's particles over the mean: the slowdown against a perfect split."""
    mean = counts.mean()
    return float(counts.max() / mean) if mean > 0 else float("inf")


def grid_report(x: np.ndarray, box: list[float], grid: tuple[int, int, int]) -> dict:
    """One grid's imbalance and its fullest and emptiest brick."""
    counts = brick_counts(x, box, grid)
    return {
        "grid": " ".join(str(g) for g in grid),
        "imbalance": imbalance(counts),
        "max_particles": int(counts.max()),
        "min_particles": int(counts.min()),
        "mean_particles": float(counts.mean()),
    }


def best_grid(x: np.ndarray, box: list[float], ranks: int) -> dict:
    """The grid of ``ranks`` with the smallest imbalance (ties: the most bricks along z,
    the plan's own ``1 1 N`` first)."""
    ranked = sorted(grids(ranks), key=lambda g: (g[2], g[1]), reverse=True)
    reports = [grid_report(x, box, g) for g in ranked]
    return min(reports, key=lambda r: round(r["imbalance"], 6))


def decomposition_table(x: np.ndarray, box: list[float], rank_counts: list[int]) -> list[dict]:
    """Per rank count: the plan's ``1 1 N`` against the best grid, from positions alone."""
    rows = []
    for ranks in rank_counts:
        slab = grid_report(x, box, (1, 1, ranks))
        best = best_grid(x, box, ranks)
        rows.append(
            {
                "ranks": ranks,
                "particles": len(x),
                "particles_per_rank": len(x) / ranks,
                "slab": slab,
                "best": best,
                "best_over_slab_speed": slab["imbalance"] / best["imbalance"],
            }
        )
    return rows
