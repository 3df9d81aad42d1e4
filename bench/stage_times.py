"""Benchmark 4: wall time per stage of a study, from Snakemake's ``benchmark:`` files.

Sums ``results/{study}/benchmarks/**/*.tsv`` (one file per job: ``s``, ``max_rss``
(MB), ``cpu_time``, ...) by stage (the first folder under ``benchmarks/``, or the
file name for top-level files) into ``results/{study}/benchmarks.tsv``. Jobs
without a ``benchmark:`` directive (small tables, logs) are not counted.
Run it after a study: ``.venv/bin/python bench/stage_times.py --study default``.

Each case's ``run.json`` adds a row of its own: the wall time of every segment it ran
against what ``snakemake -n`` predicted for its revolutions (``cost``). A benchmark file
counts only the invocation that finished a job; a killed and resumed simulation's
``run.json`` counts every segment.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from common import ROOT, row, write_result

COLUMNS = ("stage", "jobs", "wall_time_s", "cpu_time_s", "max_rss_mb")


def read_job(path: Path) -> dict[str, float]:
    """Mean over the repeats of one benchmark file (Snakemake writes one row per repeat)."""
    with open(path) as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    if not rows:
        raise ValueError(f"{path}: no benchmark row")

    def mean(key: str) -> float:
        vals = [float(r[key]) for r in rows if r.get(key) not in (None, "", "NA", "-")]
        return sum(vals) / len(vals) if vals else 0.0

    return {"s": mean("s"), "cpu_time": mean("cpu_time"), "max_rss": mean("max_rss")}


def stage_table(results: Path) -> list[dict]:
    """One row per stage plus ``total``: jobs, summed wall and CPU time, largest RSS."""
    bench = results / "benchmarks"
    stages: dict[str, dict] = {}
    for path in sorted(bench.rglob("*.tsv")):
        rel = path.relative_to(bench)
        stage = rel.parts[0] if len(rel.parts) > 1 else path.stem
        job = read_job(path)
        s = stages.setdefault(stage, dict.fromkeys(COLUMNS[1:], 0.0))
        s["jobs"] += 1
        s["wall_time_s"] += job["s"]
        s["cpu_time_s"] += job["cpu_time"]
        s["max_rss_mb"] = max(s["max_rss_mb"], job["max_rss"])
    out = [
        {"stage": k, **v} for k, v in sorted(stages.items(), key=lambda kv: -kv[1]["wall_time_s"])
    ]
    if out:
        out.append(
            {
                "stage": "total",
                "jobs": sum(r["jobs"] for r in out),
                "wall_time_s": sum(r["wall_time_s"] for r in out),
                "cpu_time_s": sum(r["cpu_time_s"] for r in out),
                "max_rss_mb": max(r["max_rss_mb"] for r in out),
            }
        )
    return out


#: How far a case's measured wall time may lie from its prediction (issue 20, item 4).
PREDICTION_TOLERANCE = 0.3


def case_cost_rows(results: Path, study: str) -> list[dict]:
    """One row per simulated case: its segments' wall time (``run.json`` ``cost``) over
    the wall time ``snakemake -n`` predicts for the revolutions it ran."""
    rows = []
    for path in sorted((results / "sim").glob("*/run.json")):
        cost = json.loads(path.read_text()).get("cost")
        ratio = cost and cost["measured_over_predicted"]["wall_time"]
        if ratio is None:  # no cost recorded, or no revolution run to compare
            continue
        measured, predicted = cost["measured"], cost["predicted"]
        rows.append(
            row(
                f"study {study}",
                f"simulate {path.parent.name}, every segment ({cost['revolutions']:.2f} rev)",
                measured["wall_time"],
                "s",
                "predicted (snakemake -n)",
                predicted["wall_time"],
                target=f"within {PREDICTION_TOLERANCE:.0%}",
                met=abs(ratio - 1.0) <= PREDICTION_TOLERANCE,
                note=(
                    f"{ratio - 1.0:+.0%} off the prediction; particles "
                    f"{measured['particles']} of {predicted['particles']:.0f} predicted; "
                    f"{measured['particle_steps_per_second']:.3g} of "
                    f"{predicted['particle_steps_per_second']:.3g} particle-steps/s"
                ),
            )
        )
    return rows


def write_table(table: list[dict], path: Path) -> None:
    lines = ["\t".join(COLUMNS)]
    for r in table:
        lines.append(
            "\t".join([r["stage"], str(int(r["jobs"]))] + [f"{r[k]:.2f}" for k in COLUMNS[2:]])
        )
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def run(study: str, results_root: Path, out: Path) -> None:
    results = results_root / study
    table = stage_table(results) if (results / "benchmarks").is_dir() else []
    complete = (results / "properties.tsv").exists()
    if table:
        write_table(table, results / "benchmarks.tsv")
    total = table[-1]["wall_time_s"] if table else None
    rows = [
        row(
            f"study {study}",
            f"{r['stage']} ({int(r['jobs'])} jobs)",
            r["wall_time_s"],
            "s",
            "sum of all stages" if r["stage"] != "total" else "",
            total if r["stage"] != "total" else None,
            note=f"CPU {r['cpu_time_s']:.0f} s, max RSS {r['max_rss_mb']:.0f} MB",
        )
        for r in table
    ]
    rows += case_cost_rows(results, study)
    if not table:
        rows.append(
            row(
                f"study {study}",
                "no benchmark files yet",
                None,
                "",
                note=f"run the study first: {results}/benchmarks/ is empty or missing",
            )
        )
    setup = {
        "study": study,
        "complete": complete,
        "source": f"{results}/benchmarks/**/*.tsv -> {results}/benchmarks.tsv",
        "note": "wall times of jobs summed per stage (jobs may have run in parallel)"
        + ("" if complete else "; the study is not complete (no properties.tsv)"),
    }
    write_result(out, "stages", f"End to end: stage wall times of study {study}", setup, rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="default")
    ap.add_argument("--results", type=Path, default=ROOT / "results")
    ap.add_argument("--quick", action="store_true", help="same as without (it only reads files)")
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/stages.json")
    args = ap.parse_args()
    run(args.study, args.results, args.out)


if __name__ == "__main__":
    main()
