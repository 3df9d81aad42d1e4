"""Smoke check of the benchmarks: ``bench/run_all.py --quick`` writes a BENCHMARKS-like file.

No timing assertions: speed is measured by the benchmarks themselves, not by tests.
"""

from __future__ import annotations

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
    failed = text[text.find("## Benchmarks that failed") :] if "that failed" in text else ""
    for name in ("solver", "pipeline", "stage_times"):
        assert f"### {name}\n" not in failed, failed
    assert "| tortuosity factor" in text or "| time ours tol 1e-8" in text
    table = (tmp_path / "results/default/benchmarks.tsv").read_text().splitlines()
    assert table[0].split("\t")[:3] == ["stage", "jobs", "wall_time_s"]
    rows = {line.split("\t")[0]: line.split("\t") for line in table[1:]}
    assert rows["simulate"][1] == "2" and float(rows["simulate"][2]) == 150.0
    assert float(rows["total"][2]) == 157.8
