"""Benchmark 3: Snakemake overhead of a 100-case sweep (``-n`` and a no-op rerun).

In a temporary copy of the tracked files (``git ls-files``), the default preset
plus ``sweeps: [{base: C, parameter: rpm, values: [101..200]}]``: 105 cases.
``snakemake -n`` is timed from the empty results folder. For the no-op rerun
every output must exist: geometry and case matrix are run for real, each case's
plan.json and deck (read by resource functions at DAG time) are written by the
deck rule's own functions (``build_plan``, ``render_deck``) in-process, every other
output listed by ``snakemake --summary`` is created empty and ``snakemake --touch``
records them; the timed rerun (``snakemake --cores 2``) must report nothing to do.
That measures the DAG and up-to-date checking, not any job's work.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml
from common import ROOT, median, row, timed, versions, write_result

TARGET_SECONDS = 5.0
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def copy_repo(dest: Path) -> None:
    files = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split("\0")
    for name in filter(None, files):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [SNAKEMAKE, *args, "--cores", "2", "--configfile", "sweep.yaml"]
    res = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stderr[-3000:]}")
    return res


def fake_outputs(workdir: Path, config: dict) -> None:
    """Real geometry, case matrix, plans and decks; every other output empty; then --touch."""
    from cathode_dem.io import read_json, write_json, write_text
    from cathode_dem.simulate.deck import render_deck
    from cathode_dem.simulate.runplan import build_plan
    from cathode_dem.startup import validate

    snakemake(workdir, "results/default/geometry/geometry.json", "results/default/cases.tsv")
    results = workdir / "results/default"
    geometry = read_json(results / "geometry/geometry.json")
    deck_config = {k: v for k, v in config.items() if k not in ("figures", "properties")}
    for case in validate(config, workdir):
        plan = build_plan(deck_config, case, geometry)
        write_json(results / f"sim/{case['case']}/plan.json", plan)
        write_text(results / f"sim/{case['case']}/deck.liggghts", render_deck(plan))
    summary = snakemake(workdir, "--summary").stdout.splitlines()[1:]
    for line in summary:
        path = workdir / line.split("\t")[0]
        if path.name == "vtk":
            path.mkdir(parents=True, exist_ok=True)
        elif not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch()
    snakemake(workdir, "--touch")


def run(quick: bool, repeats: int, n_values: int, out: Path) -> None:
    values = list(range(101, 101 + n_values))
    with tempfile.TemporaryDirectory(prefix="bench_pipeline_") as tmpdir:
        work = Path(tmpdir)
        copy_repo(work)
        sweep = {"sweeps": [{"base": "C", "parameter": "rpm", "values": values}]}
        (work / "sweep.yaml").write_text(yaml.safe_dump(sweep))
        config = yaml.safe_load((work / "config/config.yaml").read_text()) | sweep
        dry = [timed(lambda: snakemake(work, "-n"))[0] for _ in range(repeats)]
        jobs = snakemake(work, "-n").stdout.count("\nrule ")
        fake_outputs(work, config)
        noop, last = [], None
        for _ in range(repeats):
            t, last = timed(lambda: snakemake(work))
            noop.append(t)
        nothing = "Nothing to be done" in last.stderr + last.stdout
    rows = []
    for name, times, note in (
        ("snakemake -n (empty results)", dry, f"{jobs} jobs in the DAG"),
        (
            "no-op rerun (all outputs up to date)",
            noop,
            "reported 'Nothing to be done'" if nothing else "WARNING: jobs were scheduled",
        ),
    ):
        t = median(times)
        ok = t <= TARGET_SECONDS and (nothing or "-n" in name)
        rows.append(
            row(
                f"sweep of {n_values} rpm values ({n_values + 5} cases)",
                name,
                t,
                "s",
                "target",
                TARGET_SECONDS,
                f"<= {TARGET_SECONDS:g} s",
                ok,
                f"{note}; median of {repeats}"
                + ("" if t <= TARGET_SECONDS else f"; missed by {t - TARGET_SECONDS:.1f} s"),
            )
        )
    setup = {
        "sweep": f"base C, rpm {values[0]}..{values[-1]}",
        "repeats": repeats,
        "method": __doc__.split("\n\n", 1)[1].replace("\n", " "),
        "versions": versions(["snakemake"]),
    }
    write_result(out, "pipeline", "Pipeline overhead", setup, rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a 5-value sweep, once")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--values", type=int, default=100)
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/pipeline.json")
    args = ap.parse_args()
    run(args.quick, 1 if args.quick else args.repeats, 5 if args.quick else args.values, args.out)


if __name__ == "__main__":
    main()
