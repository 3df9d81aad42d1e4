"""bench/feed_balance.py: zones and cut-plane crossings on two hand-made dumps."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import feed_balance  # noqa: E402


def _dump(ids: list[int], z: list[float]) -> dict:
    x = np.zeros((len(ids), 3))
    x[:, 2] = z
    return {"id": np.array(ids), "x": x}


def test_zones_and_crossings() -> None:
    z_cut, z_outlet = 1.0, 0.0
    before = _dump([1, 2, 3, 4], [2.0, 0.5, 0.5, -0.5])  # layer, barrel, barrel, tube
    after = _dump([2, 3, 4, 5], [1.5, 0.2, -0.8, 1.8])  # 1 left, 2 pushed up, 5 fed
    assert feed_balance.zone_counts(before, z_cut, z_outlet) == [1, 2, 1]
    assert feed_balance.zone_counts(after, z_cut, z_outlet) == [2, 1, 1]
    assert feed_balance.crossings(before, after, z_cut) == (0, 1)
    assert feed_balance.crossings(after, before, z_cut) == (1, 0)


def test_composition_by_zone() -> None:
    # z: layer above 3, screws 2-3, die cone 0-2, tube below 0; AM radius 2, BC 1
    dump = _dump([1, 2, 3, 4, 5, 6], [4.0, 2.5, 2.5, 1.0, 1.0, -1.0])
    dump["type"] = np.array([2, 1, 2, 2, 2, 1])
    dump["radius"] = np.array([1.0, 2.0, 1.0, 1.0, 1.0, 2.0])
    zones = feed_balance.composition(dump, 3.0, 2.0, 0.0)
    assert zones == [(0, 0.0), (1, 8.0 / 9.0), (0, 0.0), (1, 1.0)]
    empty = feed_balance.composition(
        _dump([1], [4.0]) | {"type": np.array([2]), "radius": np.ones(1)}, 3.0, 2.0, 0.0
    )
    assert empty[1] == (0, None)
