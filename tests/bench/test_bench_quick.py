"""Smoke check of the benchmarks: ``bench/run_all.py --quick`` writes a BENCHMARKS-like file.

No timing assertions: speed is measured by the benchmarks themselves, not by tests.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BENCH_TSV = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def test_quick_run_writes_tables(tmp_path: Path) -> None:
    bench = tmp_path / "results/default/benchmarks"
    (bench / "simulate").mkdir(parents=True)
    (bench / "geometry.tsv").write_text(BENCH_TSV + "7.8\t0:00:07\t82.7\t0\t0\t0\t0\t0\t90\t7.5\n")
    for case, s in (("A", 100.0), ("C", 50.0)):
        (bench / "simulate" / f"{case}.tsv").write_text(
            BENCH_TSV + f"{s}\t0:01:40\t300\t0\t0\t0\t0\t0\t95\t{s}\n"
        )
    for case, measured, predicted in (("A", 5000.0, 7400.0), ("C", 7423.0, 7395.0)):
        (tmp_path / f"results/default/sim/{case}").mkdir(parents=True)
        cost = {
            "predicted": {
                "particles": 61949.1,
                "wall_time": predicted,
                "particle_steps_per_second": 1.4e6,
            },
            "measured": {
                "particles": 54686,
                "wall_time": measured,
                "particle_steps_per_second": 1.15e6,
            },
            "measured_over_predicted": {"wall_time": measured / predicted},
            "revolutions": 4.0,
        }
        (tmp_path / f"results/default/sim/{case}/run.json").write_text(json.dumps({"cost": cost}))
    out = tmp_path / "BENCHMARKS.md"
    cmd = [
        sys.executable,
        str(ROOT / "bench/run_all.py"),
        "--quick",
        "--output",
        str(out),
        "--workdir",
        str(tmp_path / "out"),
        "--results",
        str(tmp_path / "results"),
    ]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = out.read_text()
    assert text.startswith("# Benchmarks")
    assert "quick mode" in text and "Machine:" in text and "cores" in text
    for title in ("Property solver vs open peers", "Pipeline overhead", "End to end"):
        assert f"## {title}" in text, title
    if shutil.which("liggghts"):
        assert "## DEM stage overhead" in text
        assert "## Neighbour skin and atom sorting" in text
    failed = text[text.find("## Benchmarks that failed") :] if "that failed" in text else ""
    for name in ("solver", "pipeline", "stage_times"):
        assert f"### {name}\n" not in failed, failed
    assert "| tortuosity factor" in text or "| time ours tol 1e-8" in text
    for who in ("pyamg SA", "pyamg RS"):  # our multigrid vs pyamg's in the same CG
        assert f"| CG tol 1e-6 set-up + solve, ours vs {who} |" in text, who
    assert "| keep our multigrid: better pyamg's set-up + solve / ours |" in text
    # each case's segments against its prediction: A 0.68 (missed), C 1.004 (met)
    assert "| simulate A, every segment (4.00 rev) | 5000 | s | predicted (snakemake -n)" in text
    assert "| 0.6757 | within 30% | **no** | -32% off the prediction; particles 54686" in text
    assert "| 1.004 | within 30% | yes | +0% off the prediction" in text
    table = (tmp_path / "results/default/benchmarks.tsv").read_text().splitlines()
    assert table[0].split("\t")[:3] == ["stage", "jobs", "wall_time_s"]
    rows = {line.split("\t")[0]: line.split("\t") for line in table[1:]}
    assert rows["simulate"][1] == "2" and float(rows["simulate"][2]) == 150.0
    assert float(rows["total"][2]) == 157.8


def test_subset_rerun_keeps_the_other_sections(tmp_path: Path) -> None:
    """``--only solver`` replaces the solver's section and keeps the others in place."""
    old = tmp_path / "BENCHMARKS.md"
    old.write_text(
        "# Benchmarks\n\nold header\n\n## Property solver vs open peers\n\nold solver\n\n"
        "## DEM stage overhead\n\nold dem rows\n\n## Benchmarks that failed\n\nold failure\n"
    )
    work = tmp_path / "out"
    work.mkdir()
    result = {"name": "solver", "title": "Property solver vs open peers", "measured": "now"}
    keys = ("baseline", "baseline_value", "ratio", "target", "met", "note")
    rows = [
        {"case": "c", "figure": "new solver row", "value": 1.0, "unit": "s"} | dict.fromkeys(keys)
    ]
    (work / "solver.json").write_text(json.dumps(result | {"setup": {}, "rows": rows}))
    cmd = [sys.executable, str(ROOT / "bench/run_all.py"), "--only", "solver", "--reuse"]
    cmd += ["--output", str(old), "--workdir", str(work)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = old.read_text()
    assert "old solver" not in text and "| new solver row |" in text
    assert "## DEM stage overhead\n\nold dem rows\n" in text
    assert text.index("## Property solver") < text.index("## DEM stage overhead")
    assert "old failure" not in text and "old header" not in text
    assert "kept from the previous file" in text
