"""How a case's filament fills, and when each steady-state window would have stopped it.

Reads a case's work folder (its segment dumps and ``progress.json``, finished or still
running) and prints two Markdown tables for docs/model.md:

- per segment: screw revolutions, particles in the filament section (the pipeline's
  ``section.filament.extract_section``), its solid fraction, and the solid fraction in
  equal axial bins from the die exit down the tube; a solid fraction here is the
  volume of the spheres whose centres lie in the bin over the bin's volume (a cut
  sphere counts whole, so it reads a few per cent high against the voxel porosity
  of rule properties);
- per steady-state window length (segments): the first segment at which
  ``simulate.steady_state.filled_and_stationary`` says stop, replayed on the same
  segment records, so a shorter window can be checked against the state it would
  stop on.

    python bench/filament_profile.py results/default/sim/C [--bins 5] [--windows 4 6 8]
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from cathode_dem.section import filament  # noqa: E402
from cathode_dem.simulate import runplan, snapshots, steady_state  # noqa: E402
from common import case_records  # noqa: E402


def axial_profile(dump: dict, cylinder: dict, margin: float, bins: int) -> dict:
    """Section particles and solid fractions (whole section, axial bins) of one dump."""
    particles = {
        "ids": dump["id"],
        "types": dump["type"],
        "x": dump["x"],
        "v": dump["v"],
        "radius": dump["radius"],
    }
    sec = filament.extract_section(particles, cylinder, margin)
    lo, hi = sec["axial_range"]
    area = np.pi * cylinder["radius"] ** 2
    volume = 4.0 / 3.0 * np.pi * sec["radius"] ** 3
    s = filament.local_coordinates(sec["x"], cylinder)[:, 0]
    edges = np.linspace(lo, hi, bins + 1)
    per_bin = np.histogram(s, bins=edges, weights=volume)[0] / (area * np.diff(edges))
    return {
        "particles": int(sec["n_selected"]),
        "solid_fraction": float(volume.sum() / (area * (hi - lo))),
        "bins": per_bin.tolist(),
    }


def first_stops(segments: list[dict], plan: dict, windows: list[int]) -> dict[int, int | None]:
    """For each window length, the first segment index at which the run would have stopped."""
    out: dict[int, int | None] = {}
    for window in windows:
        trial = copy.deepcopy(plan)
        trial["steady_state"]["window_segments"] = window
        out[window] = next(
            (
                k
                for k in range(len(segments))
                if steady_state.filled_and_stationary(segments[: k + 1], trial)[0]
            ),
            None,
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case_dir", type=Path, help="results/<study>/sim/<case>")
    parser.add_argument("--bins", type=int, default=5, help="axial bins (from the die exit)")
    parser.add_argument("--windows", type=int, nargs="+", default=[4, 6, 8])
    parser.add_argument("--every", type=int, default=1, help="profile every k-th segment")
    args = parser.parse_args(argv)

    plan, work, segments, geometry = case_records(args.case_dir)
    config_margin = 1.0 * plan["materials"]["diameter"]["AM"]  # section.end_margin_diameters
    cylinder = geometry["filament"]
    print(f"{args.case_dir}: {len(segments)} segments\n")
    head = " | ".join(f"bin {k + 1}" for k in range(args.bins))
    print(f"| revolutions | particles in section | solid fraction | {head} | fill | outlet kg/s |")
    print("|" + "---|" * (args.bins + 5))
    for seg in segments[:: args.every]:
        dump = snapshots.read_dump(work / seg["dump"])
        prof = axial_profile(dump, cylinder, config_margin, args.bins)
        out = sum(seg["mass_out"].values()) / plan["segment_time"]
        bins = " | ".join(f"{b:.2f}" for b in prof["bins"])
        print(
            f"| {runplan.revolutions(plan, seg['step_end']):.1f} | {prof['particles']} | "
            f"{prof['solid_fraction']:.3f} | {bins} | {seg['fill_fraction']:.3f} | {out:.2e} |"
        )
    print("\n| window (segments) | would stop after segment | at revolutions |")
    print("|---|---|---|")
    for window, k in first_stops(segments, plan, args.windows).items():
        rev = "-" if k is None else f"{runplan.revolutions(plan, segments[k]['step_end']):.1f}"
        print(f"| {window} | {'never' if k is None else k + 1} | {rev} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
