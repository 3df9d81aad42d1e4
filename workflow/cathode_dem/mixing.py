"""Mixing and filling of the extruder contents, snapshot by snapshot.

Per snapshot: particles inside, fill fraction (particle volume above the
outlet over the extruder's free volume) and the Lacey mixing index; at the
final snapshot the partial RDFs AM-AM, AM-BC, BC-BC. The RDF's finite-domain
correction needs the domain the particles occupy: it is taken as the union of
cubic cells holding particles, and the reference points are uniform in it.
"""

from __future__ import annotations

import numpy as np

from cathode_dem import structure

AM, BC = 1, 2


def occupied_cells(x: np.ndarray, cell: float) -> tuple[np.ndarray, set[tuple[int, int, int]]]:
    """Origin and set of integer cells of size ``cell`` that hold at least one centre."""
    origin = x.min(axis=0)
    keys = np.floor((x - origin) / cell).astype(np.int64)
    return origin, set(map(tuple, np.unique(keys, axis=0)))


def occupied_domain_points(x: np.ndarray, cell: float, n: int, seed: int) -> np.ndarray:
    """``n`` points uniform in the union of occupied cells (the RDF reference set)."""
    origin, cells = occupied_cells(x, cell)
    keys = np.array(sorted(cells), dtype=np.int64)
    rng = np.random.default_rng(seed)
    pick = keys[rng.integers(0, len(keys), n)]
    return origin + (pick + rng.random((n, 3))) * cell


def snapshot_metrics(snap: dict, outlet_z: float, free_volume: float, cell: float) -> dict:
    """Fill level and Lacey index of one snapshot (particles above the outlet plane)."""
    x, types, radius = snap["x"], snap["type"], snap["radius"]
    inside = x[:, 2] > outlet_z
    volume = float(np.sum(4.0 / 3.0 * np.pi * radius[inside] ** 3))
    metrics = {
        "index": int(snap.get("index", 0)),
        "time": float(snap["time"]),
        "particles_inside": int(len(x)),
        "n_am": int(np.sum(types == AM)),
        "n_bc": int(np.sum(types == BC)),
        "fill_fraction": volume / free_volume,
        "mixing_index": None,
    }
    if inside.sum() >= 10 and 0 < np.sum(types[inside] == AM) < inside.sum():
        lacey = structure.lacey_index(x[inside], types[inside], cell)
        metrics["mixing_index"] = float(lacey["lacey_index"])
    return metrics


def final_rdfs(snap: dict, am_diameter: float, n_bins: int, seed: int) -> dict:
    """Partial RDFs of the final snapshot up to three AM diameters."""
    x, types = snap["x"], snap["type"]
    r_edges = np.linspace(0.05 * am_diameter, 3.0 * am_diameter, n_bins + 1)
    n_ref = min(100000, max(20000, 2 * len(x)))
    reference = occupied_domain_points(x, am_diameter, n_ref, seed)
    rdf = structure.partial_rdfs(x, types, r_edges, reference, reference_centres=n_ref // 10)
    return {
        "time": float(snap["time"]),
        "r": rdf["r"].tolist(),
        **{k: _clean(v) for k, v in rdf["g"].items()},
        "stderr": {k: _clean(v) for k, v in rdf["g_stderr"].items()},
        "domain": f"union of occupied cubic cells of {am_diameter:g} m",
    }


def _clean(values: np.ndarray) -> list[float | None]:
    return [None if not np.isfinite(v) else float(v) for v in values]
