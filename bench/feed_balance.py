"""Where a case's feed goes: the particles above the cut plane, in barrel and die, in the tube.

Reads a case's work folder (its segment dumps and ``progress.json``, finished or still
running) and prints a Markdown table for docs/model.md, per block of segments: the
particles fed and the particles out (``progress.json``), the change of the particles
in the feed layer above the screws' cut plane, in barrel and die (cut plane to outlet)
and in the filament tube (below the outlet), and how many particles crossed the cut
plane downwards and upwards between the previous block's last dump and this block's
(by particle id; a particle that crosses twice counts once). The first block is the
reference the others are counted from. A fed particle that does not reach the
screws stays in the layer, and paste the screws push back out of their channels
crosses the cut plane upwards. A second table gives, at each block's end, what the
paste is made of where: the AM particles and the AM share of the solid volume in the
layer, along the screws (cut plane to die top), in the die cone and in the tube
(where a powder fed at the formulation accumulates).

    python bench/feed_balance.py results/default/sim/C [--every 5]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from cathode_dem.simulate import runplan, snapshots  # noqa: E402
from cathode_dem.vocabulary import ATOM_TYPES  # noqa: E402
from common import case_records  # noqa: E402

ZONES = ("layer", "barrel and die", "tube")
#: The zones of the composition table: barrel and die split at the die's top.
COMPOSITION_ZONES = ("layer", "screws", "die cone", "tube")


def zone_of(z: np.ndarray, z_cut: float, *lower: float) -> np.ndarray:
    """0 above the cut plane, then one more for each of the ``lower`` planes (given top
    down) that a particle is below: (z_cut, z_outlet) gives the layer, barrel and die, tube."""
    zone = (z <= z_cut).astype(int)
    for plane in lower:
        zone += z < plane
    return zone


def zone_counts(dump: dict, z_cut: float, z_outlet: float) -> list[int]:
    zone = zone_of(dump["x"][:, 2], z_cut, z_outlet)
    return [int((zone == k).sum()) for k in range(len(ZONES))]


def composition(dump: dict, z_cut: float, z_die_top: float, z_outlet: float) -> list[tuple]:
    """Per composition zone: (AM particles, AM share of the solid volume or None)."""
    zone = zone_of(dump["x"][:, 2], z_cut, z_die_top, z_outlet)
    volume = dump["radius"] ** 3
    am = dump["type"] == ATOM_TYPES["AM"]
    out = []
    for k in range(len(COMPOSITION_ZONES)):
        inside = zone == k
        total = float(volume[inside].sum())
        share = float(volume[inside & am].sum()) / total if total > 0 else None
        out.append((int((inside & am).sum()), share))
    return out


def crossings(before: dict, after: dict, z_cut: float) -> tuple[int, int]:
    """Particles present in both dumps that went from above to below z_cut, and back."""
    _, ia, ib = np.intersect1d(before["id"], after["id"], return_indices=True)
    z0, z1 = before["x"][ia, 2], after["x"][ib, 2]
    return int(((z0 > z_cut) & (z1 <= z_cut)).sum()), int(((z0 <= z_cut) & (z1 > z_cut)).sum())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case_dir", type=Path, help="results/<study>/sim/<case>")
    parser.add_argument("--every", type=int, default=5, help="segments per row")
    args = parser.parse_args(argv)

    plan, work, segments, geometry = case_records(args.case_dir)
    z_cut, z_outlet = geometry["scaled"]["z_throat_bottom"], geometry["scaled"]["z_outlet"]
    print(f"{args.case_dir}: {len(segments)} segments; cut plane at {z_cut * 1e6:.1f} um\n")
    print(
        "| revolutions | fed (AM, BC) | out | change: layer | barrel and die | tube "
        "| cut plane crossed down, up | at the end: layer, barrel and die, tube |"
    )
    print("|---|---|---|---|---|---|---|---|")
    previous = None
    rows = []
    for start in range(0, len(segments), args.every):
        block = segments[start : start + args.every]
        dump = snapshots.read_dump(work / block[-1]["dump"])
        counts = zone_counts(dump, z_cut, z_outlet)
        rev1 = runplan.revolutions(plan, block[-1]["step_end"])
        rows.append((rev1, composition(dump, z_cut, geometry["scaled"]["z_die_top"], z_outlet)))
        if previous is not None:
            fed = [sum(s["count_in"][t] for s in block) for t in ("AM", "BC")]
            out = sum(sum(s["count_out"].values()) for s in block)
            change = [c - p for c, p in zip(counts, previous["counts"], strict=True)]
            down, up = crossings(previous["dump"], dump, z_cut)
            rev0 = runplan.revolutions(plan, block[0]["step_start"])
            print(
                f"| {rev0:.1f}-{rev1:.1f} | {fed[0]}, {fed[1]} | {out} | "
                + " | ".join(f"{c:+d}" for c in change)
                + f" | {down}, {up} | {', '.join(str(c) for c in counts)} |"
            )
        previous = {"dump": dump, "counts": counts}
    print(
        "\n| revolutions | "
        + " | ".join(f"{z}: AM, AM volume share" for z in COMPOSITION_ZONES)
        + " |"
    )
    print("|---|" + "---|" * len(COMPOSITION_ZONES))
    for rev, zones in rows:
        cells = [f"{n}, {'-' if share is None else f'{share:.3f}'}" for n, share in zones]
        print(f"| {rev:.1f} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
