"""When the snapshots shown were taken: the times in ``snapshots.h5``, the one nearest a time."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np


def snapshot_times(path: str | os.PathLike[str]) -> np.ndarray:
    """Simulated time of every snapshot in a ``snapshots.h5`` store (attributes only)."""
    import h5py

    with h5py.File(path, "r") as f:
        group = f["snapshots"]
        return np.array([float(group[name].attrs["time"]) for name in sorted(group)])


def nearest_index(times: Sequence[float], time: float) -> int:
    """Index of the time closest to ``time``."""
    return int(np.argmin(np.abs(np.asarray(times, dtype=float) - float(time))))
