"""Invariance check of the default preset's reductions against the study's (paper preset).

A cohesive AM/BC plug is pushed by a piston at the case-C screw flight-tip speed
through a converging die into the filament, once at each preset's reduction
(same plug, same physical times); the filament-section metrics of the study
(porosity, BC-BC coordination number, AM-AM RDF peak) must agree within 10 %.
The logic is ``cathode_dem.invariance``; this script parses arguments, writes the
JSON and prints a Markdown table (for docs/model.md) to stdout. Progress goes to
stderr.

    python bench/invariance.py [--quick] [--out results/invariance/invariance.json]
        [--cohesion low] [--workdir results/invariance/work] [--tip-diameter 177e-6]
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from cathode_dem import invariance  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--quick", action="store_true", help="a ~1000-particle plug and a short stroke (~2 min)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="result JSON (default results/invariance/invariance[_quick].json)",
    )
    parser.add_argument("--cohesion", default="low", help="cohesion set of config (low, high)")
    parser.add_argument(
        "--workdir",
        type=Path,
        default=ROOT / "results" / "invariance" / "work",
        help="run folders (decks, meshes, logs, dumps)",
    )
    parser.add_argument(
        "--tip-diameter",
        type=float,
        default=None,
        help="screw flight-tip diameter for the piston speed (m); default: the modelled "
        "screws' largest tip diameter from config and the lab geometry",
    )
    parser.add_argument(
        "--root", type=Path, default=ROOT, help="repository with config/ (default: this one)"
    )
    args = parser.parse_args(argv)
    mode = "quick" if args.quick else "full"
    out = args.out or ROOT / "results" / "invariance" / (
        "invariance_quick.json" if args.quick else "invariance.json"
    )
    command = "python bench/invariance.py " + " ".join(
        shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)
    )
    result = invariance.run_check(
        root=args.root,
        mode=mode,
        cohesion=args.cohesion,
        workdir=args.workdir,
        out=out,
        tip_diameter=args.tip_diameter,
        command=command.strip(),
    )
    print(invariance.markdown_table(result))
    print(f"[invariance] written {out} ({result['wall_time_s']:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
