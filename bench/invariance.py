"""Invariance check of the default preset's reductions against the study's (paper preset).

A cohesive AM/BC plug is pushed by a piston at the case-C screw flight-tip speed
through a converging die into the filament, once at each preset's reduction
(same plug, same physical times); the filament-section metrics of the study
(porosity, BC-BC coordination number, AM-AM RDF peak) must agree within 10 %.
The comparison check with several packings per reduction runs as workflow targets
(``snakemake --cores 2 invariance``, README "The reduction check").
The logic is the subpackage ``cathode_dem.invariance``; this script parses arguments,
writes the JSON and prints a Markdown table (for docs/model.md) to stdout. Progress goes to
stderr.

    python bench/invariance.py [--quick] [--out results/invariance/invariance.json]
        [--cohesion low] [--workdir results/invariance/work] [--tip-diameter 177e-6]
        [--overlay proposal.yaml ...]
    python bench/invariance.py --divisor 1e5 --divisor 1e4 [--reference FILE]

``--divisor D`` (repeatable) runs the stiffness sweep instead: the default's
reduction with its stiffness divisor replaced by D (CED and gravity scaled alike, so
only inertia changes), each against the paper run and plug of a finished full check
(``--reference``, default results/invariance/invariance[_high].json), written to
results/invariance/sweep_<cohesion>.json.

``--overlay FILE`` (repeatable, applied in order) deep-merges a YAML file into both
presets' configs, after config.yaml and paper.yaml, so a proposed value (say a
``cohesion:`` set) is checked at both reductions without editing config/. Without
``--out``/``--workdir`` its results go to names carrying the cohesion set and the
file's stem (``invariance_high_overlay-ced.json``, ``work_high_overlay-ced/``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from cathode_dem.invariance import check, report  # noqa: E402
from common import add_preset_options, read_overlays  # noqa: E402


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
    parser.add_argument(
        "--workdir",
        type=Path,
        default=None,
        help="run folders (decks, meshes, logs, dumps); default results/invariance/work"
        " (work_<overlay stems> with --overlay)",
    )
    parser.add_argument(
        "--tip-diameter",
        type=float,
        default=None,
        help="screw flight-tip diameter for the piston speed (m); default: the modelled "
        "screws' largest tip diameter from config and the lab geometry",
    )
    add_preset_options(parser, "YAML deep-merged into both presets' configs (repeatable, in order)")
    parser.add_argument(
        "--divisor",
        type=float,
        action="append",
        default=[],
        metavar="D",
        help="stiffness sweep: the default's reduction at divisor D (repeatable)",
    )
    parser.add_argument(
        "--reference",
        type=Path,
        default=None,
        help="finished full check whose plug and paper run the sweep reuses",
    )
    args = parser.parse_args(argv)
    command = "python bench/invariance.py " + " ".join(
        shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv)
    )
    if args.divisor:
        return sweep(args, command.strip())
    mode = "quick" if args.quick else "full"
    overlay, tag = read_overlays(args.overlay)
    # overlay results never take the plain names (invariance[_quick].json, work/)
    if tag:
        tag = f"_{args.cohesion}{tag}"
    out = args.out or ROOT / "results" / "invariance" / (
        f"invariance{'_quick' if args.quick else ''}{tag}.json"
    )
    workdir = (
        args.workdir
        if args.workdir is not None
        else ROOT / "results" / "invariance" / (f"work{tag}")
    )
    result = check.run_check(
        root=args.root,
        mode=mode,
        cohesion=args.cohesion,
        workdir=workdir,
        out=out,
        tip_diameter=args.tip_diameter,
        command=command.strip(),
        overlay=overlay,
    )
    print(report.markdown_table(result))
    print(f"[invariance] written {out} ({result['wall_time_s']:.0f} s)", file=sys.stderr)
    return 0


def sweep(args: argparse.Namespace, command: str) -> int:
    """The stiffness sweep against a finished full check (``--divisor``)."""
    suffix = "" if args.cohesion == "low" else f"_{args.cohesion}"
    reference_path = args.reference or ROOT / "results" / "invariance" / f"invariance{suffix}.json"
    if not reference_path.is_file():
        raise SystemExit(
            f"--reference {reference_path}: not found; run `python bench/invariance.py"
            f"{'' if args.cohesion == 'low' else ' --cohesion ' + args.cohesion}` first"
        )
    reference = json.loads(reference_path.read_text())
    if reference.get("cohesion") != args.cohesion or "runs" not in reference:
        raise SystemExit(
            f"--reference {reference_path}: not a check at cohesion {args.cohesion} "
            f"(found {reference.get('cohesion')}); pass --cohesion to match it"
        )
    out = args.out or ROOT / "results" / "invariance" / f"sweep_{args.cohesion}.json"
    workdir = args.workdir or ROOT / "results" / "invariance" / f"work_sweep_{args.cohesion}"
    try:
        result = check.run_sweep(
            args.root, args.divisor, reference, workdir, out=out, command=command
        )
    except ValueError as err:
        raise SystemExit(f"--reference {reference_path}: {err}") from None
    print(report.sweep_table(result))
    print(f"[invariance] written {out} ({result['wall_time_s']:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
