"""A packed initial state of the extruder, laid out the way the case feeds it.

An empty extruder spends its first revolutions filling the screw channels before
any paste reaches the die (docs/model.md, "Where a case's time goes"). Starting
from the channels already filled skips that transient: the modelled free volume
(barrel and die, less the screws at their starting angle) is packed at a solid
fraction close to the feed's, with the powders where the case's feeding puts them:

- ``premix`` (A): AM and BC mixed at random, in the formulation's volume fractions;
- ``sequential`` (B): bands along the screw axis, one screw pitch per feeding cycle
  (the advance of one revolution), BC over the cycle's BC share, AM over the rest;
- ``side_by_side`` (C-E): each powder on the side of its inlet, AM at the share of
  the space its feed rate fills (its volume fraction over BC's), BC filling its side.

The packing is a jittered cubic lattice of AM-diameter cells: each cell holds one AM
sphere or the BC spheres of its sub-cells (an integer number of BC diameters per AM
diameter). Spacing and jitter follow from the solid fraction asked for, so no two
spheres overlap; a sphere is kept only if it lies inside the barrel and die and
outside the screws by at least a twentieth of its radius (signed distances to the
meshes). The die and filament tube below are the extrudate's and start empty.
LIGGGHTS reads the state as a data file (``read_data``) at a fresh start.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from cathode_dem.io import atomic_path
from cathode_dem.vocabulary import ATOM_TYPES

#: Clearance of a packed sphere from every wall, in its own radius.
WALL_CLEARANCE = 0.05
#: The meshes that bound the packed volume from outside and from inside.
BOUNDING_MESHES = ("barrel", "die")
SCREW_MESHES = ("screw_left", "screw_right")


def lattice(
    lo: np.ndarray, hi: np.ndarray, d_am: float, d_bc: float, solid_fraction: float, rng
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cell centres of the jittered lattice in the box [lo, hi], and its sub-cell offsets.

    Returns (AM centres of every cell, BC offsets from a cell centre, the jitter scale).
    A cubic lattice of touching spheres has a solid fraction of pi/6; ``solid_fraction``
    sets the spacing ``d (pi / (6 phi))^(1/3)`` and the jitter uses half the gap.
    """
    if not 0.0 < solid_fraction < math.pi / 6.0:
        raise ValueError(f"a cubic lattice packs at most pi/6; asked {solid_fraction}")
    per_edge = round(d_am / d_bc)
    if not math.isclose(per_edge * d_bc, d_am, rel_tol=1e-6):
        raise ValueError(f"AM diameter {d_am} is not a whole number of BC diameters {d_bc}")
    spacing = d_am * (math.pi / (6.0 * solid_fraction)) ** (1.0 / 3.0)
    axes = [np.arange(lo[k] + spacing / 2, hi[k] - spacing / 2, spacing) for k in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    sub = spacing / per_edge
    ticks = (np.arange(per_edge) - (per_edge - 1) / 2.0) * sub
    offsets = np.stack(np.meshgrid(ticks, ticks, ticks, indexing="ij"), axis=-1).reshape(-1, 3)
    jitter = 0.5 * (spacing - d_am) / 2.0  # each of two neighbours moves at most this
    rng.shuffle(centres)
    return centres, offsets, jitter


def cell_types(centres: np.ndarray, layout: dict, am_volume_fraction: float, rng) -> np.ndarray:
    """Per cell: 1 AM, 2 BC, 0 empty, by the case's feeding (see module docstring)."""
    n = len(centres)
    strategy = layout["feeding"]
    if strategy == "premix":
        return np.where(rng.random(n) < am_volume_fraction, 1, 2)
    if strategy == "sequential":
        phase = np.mod((centres[:, 2] - layout["z_reference"]) / layout["band_period"], 1.0)
        return np.where(phase < layout["bc_share"], 2, 1)
    if strategy == "side_by_side":
        on_am_side = np.sign(centres[:, 0]) == np.sign(layout["am_side_x"])
        am_occupancy = am_volume_fraction / (1.0 - am_volume_fraction)
        am = on_am_side & (rng.random(n) < am_occupancy)
        return np.where(on_am_side, np.where(am, 1, 0), 2)
    raise ValueError(f"no packed layout for feeding {strategy!r}")


def _signed_distance(points: np.ndarray, mesh_files: list[Path]) -> np.ndarray:
    """Signed distance of points to the union of meshes (positive on the normals' side)."""
    import pyvista as pv

    surface = pv.merge([pv.read(str(f)) for f in mesh_files])
    return np.asarray(pv.PolyData(points).compute_implicit_distance(surface)["implicit_distance"])


def packed_state(mesh_dir: Path, prefill: dict, materials: dict, seed: int) -> dict:
    """Positions, types, diameters and densities of the packed initial state.

    ``prefill`` is the plan's ``prefill`` (region ``extruder``: its solid fraction,
    layout and the box of the modelled free volume); ``materials`` the plan's.
    """
    rng = np.random.default_rng(seed)
    d = materials["diameter"]
    lo, hi = np.asarray(prefill["box"][0::2]), np.asarray(prefill["box"][1::2])
    centres, offsets, jitter = lattice(lo, hi, d["AM"], d["BC"], prefill["volume_fraction"], rng)
    kinds = cell_types(centres, prefill["layout"], prefill["am_volume_fraction"], rng)
    am = centres[kinds == 1]
    bc = (centres[kinds == 2][:, None, :] + offsets[None, :, :]).reshape(-1, 3)
    x = np.vstack([am, bc])
    x += (
        rng.uniform(-jitter, jitter, size=x.shape)
        * (np.r_[np.ones(len(am)), np.full(len(bc), d["BC"] / d["AM"])][:, None])
    )
    types = np.r_[np.full(len(am), ATOM_TYPES["AM"]), np.full(len(bc), ATOM_TYPES["BC"])]
    radius = np.where(types == ATOM_TYPES["AM"], d["AM"] / 2.0, d["BC"] / 2.0)
    clearance = (1.0 + WALL_CLEARANCE) * radius
    inside = _signed_distance(x, [mesh_dir / f"{m}.stl" for m in BOUNDING_MESHES]) > clearance
    x, types, radius, clearance = x[inside], types[inside], radius[inside], clearance[inside]
    outside = _signed_distance(x, [mesh_dir / f"{m}.stl" for m in SCREW_MESHES]) > clearance
    x, types, radius = x[outside], types[outside], radius[outside]
    density = np.where(
        types == ATOM_TYPES["AM"], materials["density"]["AM"], materials["density"]["BC"]
    )
    return {"x": x, "type": types, "radius": radius, "density": density}


def write_data_file(path: str | os.PathLike[str], state: dict, box: list[float], note: str) -> None:
    """The state as a LIGGGHTS data file (atom style granular), written atomically."""
    n = len(state["x"])
    lines = [
        f"LIGGGHTS data file: {note}",
        "",
        f"{n} atoms",
        f"{len(ATOM_TYPES)} atom types",
        "",
        f"{float(box[0])!r} {float(box[1])!r} xlo xhi",
        f"{float(box[2])!r} {float(box[3])!r} ylo yhi",
        f"{float(box[4])!r} {float(box[5])!r} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    # atom-ID atom-type diameter density x y z
    rows = zip(
        state["type"].tolist(),
        (2.0 * state["radius"]).tolist(),
        state["density"].tolist(),
        state["x"].tolist(),
        strict=True,
    )
    lines += [
        f"{k + 1} {t} {d!r} {rho!r} {x!r} {y!r} {z!r}"
        for k, (t, d, rho, (x, y, z)) in enumerate(rows)
    ]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")


def summary(state: dict, free_volume: float) -> dict:
    """Particles of each type, and the solid and AM volume fractions of the packed volume.

    Fewer AM than the layout asks sit near the walls: a whole AM cell does not fit the
    narrow gaps where BC sub-cells still do.
    """
    volume = 4.0 / 3.0 * math.pi * state["radius"] ** 3
    am = state["type"] == ATOM_TYPES["AM"]
    total = float(volume.sum())
    return {
        "particles": {"AM": int(am.sum()), "BC": int((~am).sum())},
        "solid_fraction": total / free_volume,
        "am_volume_fraction": float(volume[am].sum()) / total if total > 0 else None,
    }


def write_for_plan(plan: dict, mesh_dir: Path, path: str | os.PathLike[str]) -> dict | None:
    """Pack and write the plan's initial state if it asks for one; return its ``summary``.

    None when the plan's start is not a packed extruder. The seed is the plan's, so the
    same plan gives the same state.
    """
    prefill = plan["prefill"]
    if prefill is None or prefill["region"] != "extruder":
        return None
    state = packed_state(mesh_dir, prefill, plan["materials"], plan["seeds"]["AM"][3])
    note = f"case {plan['case']} packed as it is fed ({prefill['layout']['feeding']})"
    write_data_file(path, state, plan["box"], note)
    return summary(state, plan["free_volume"])
