"""Show that a change leaves the study's outputs as they were: run it before and after.

    python tests/same_outputs.py --base REV         # smoke study at REV and here, compared
    python tests/same_outputs.py --compare A B      # two existing results/<study> folders

``--base`` checks REV out into a temporary worktree, runs the smoke study there with
that revision's package first on ``PYTHONPATH``, runs it again in this checkout and
compares the two ``results/smoke`` trees file by file. Same seed and rank count give
the same bits, so the comparison is exact: numbers in HDF5, JSON and tables, pixels
of figures, bytes of meshes, dumps, restarts and VTK files. Only what records the run
rather than the study is left out: wall-clock times, logs, benchmarks, lock files.
Exit status 0 when nothing differs, 1 with one line per difference otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: Folders and files that record how a run went (timings, hosts), not what it computed.
SKIPPED_PARTS = {"logs", "benchmarks", ".snakemake"}
SKIPPED_NAMES = {".lock", ".snakemake_timestamp"}
SKIPPED_SUFFIXES = {".log", ".screen"}
#: JSON keys and table columns whose values are wall-clock measurements.
VOLATILE_KEYS = {
    "wall_time",
    "particle_steps_per_second",
    "Wall time (s)",
    "Particle steps per s",
}
#: Renderings of a table with wall-clock columns; its TSV is compared without them.
VOLATILE_RENDERINGS = {"tables/runs.md", "tables/runs.html"}
PDF_DATE = re.compile(rb"/CreationDate \(D:[^)]*\)")


def _compared_files(root: Path) -> set[Path]:
    files = set()
    for path in root.rglob("*"):
        rel = path.relative_to(root)
        if path.is_dir() or SKIPPED_PARTS & set(rel.parts[:-1]):
            continue
        if rel.name in SKIPPED_NAMES or path.suffix in SKIPPED_SUFFIXES:
            continue
        if rel.as_posix() in VOLATILE_RENDERINGS:
            continue
        files.add(rel)
    return files


def _without_volatile(value):
    if isinstance(value, dict):
        return {k: _without_volatile(v) for k, v in value.items() if k not in VOLATILE_KEYS}
    if isinstance(value, list):
        return [_without_volatile(v) for v in value]
    return value


def _table_without_volatile(text: str) -> list[list[str]]:
    rows = [line.split("\t") for line in text.splitlines()]
    if not rows:
        return rows
    keep = [i for i, name in enumerate(rows[0]) if name not in VOLATILE_KEYS]
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def _h5_items(path: Path) -> dict[str, object]:
    items: dict[str, object] = {}
    with h5py.File(path, "r") as handle:

        def visit(name, obj):
            for key, value in obj.attrs.items():
                if key not in VOLATILE_KEYS:
                    items[f"{name}@{key}"] = np.asarray(value)
            if isinstance(obj, h5py.Dataset):
                items[name] = obj[()]

        for key, value in handle.attrs.items():
            if key not in VOLATILE_KEYS:
                items[f"/@{key}"] = np.asarray(value)
        handle.visititems(visit)
    return items


def _same_array(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def compare_file(a: Path, b: Path) -> str | None:
    """Why two files of the same name differ, or None when they hold the same result."""
    suffix = a.suffix
    if suffix == ".h5":
        items_a, items_b = _h5_items(a), _h5_items(b)
        if items_a.keys() != items_b.keys():
            return f"HDF5 members differ: {sorted(items_a.keys() ^ items_b.keys())[:5]}"
        bad = [k for k in items_a if not _same_array(items_a[k], items_b[k])]
        return f"HDF5 values differ in {bad[:5]}" if bad else None
    if suffix == ".json":
        ja = _without_volatile(json.loads(a.read_text()))
        jb = _without_volatile(json.loads(b.read_text()))
        return None if ja == jb else "JSON content differs"
    if suffix == ".tsv":
        same = _table_without_volatile(a.read_text()) == _table_without_volatile(b.read_text())
        return None if same else "table differs"
    if suffix == ".png":
        import matplotlib.image as mpimg

        same = a.read_bytes() == b.read_bytes() or _same_array(mpimg.imread(a), mpimg.imread(b))
        return None if same else "pixels differ"
    if suffix == ".pdf":
        same = PDF_DATE.sub(b"", a.read_bytes()) == PDF_DATE.sub(b"", b.read_bytes())
        return None if same else "PDF differs"
    return None if a.read_bytes() == b.read_bytes() else "bytes differ"


def compare_trees(a: Path, b: Path) -> list[str]:
    """One line per file that is missing on one side or holds a different result."""
    files_a, files_b = _compared_files(a), _compared_files(b)
    problems = [f"only in {a}: {rel}" for rel in sorted(files_a - files_b)]
    problems += [f"only in {b}: {rel}" for rel in sorted(files_b - files_a)]
    for rel in sorted(files_a & files_b):
        why = compare_file(a / rel, b / rel)
        if why:
            problems.append(f"{rel}: {why}")
    return problems


def _run_smoke(checkout: Path, package: Path) -> Path:
    env = dict(os.environ, PYTHONPATH=str(package))
    cmd = [sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", "config/smoke.yaml"]
    print(f"running the smoke study in {checkout} with the package at {package}", flush=True)
    done = subprocess.run(cmd, cwd=checkout, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"the smoke study failed in {checkout}:\n{done.stderr[-5000:]}")
    return checkout / "results" / "smoke"


def _git(*args: str, cwd: Path = ROOT) -> str:
    done = subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True, text=True)
    return done.stdout


def _copy_checkout(dest: Path) -> None:
    """This checkout's files as they are now (tracked and new, not ignored), edits included."""
    for name in _git("ls-files", "--cached", "--others", "--exclude-standard").splitlines():
        source = ROOT / name
        if source.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / name)


def run_and_compare(base: str) -> list[str]:
    """Run the smoke study at ``base`` and on a copy of this checkout, and compare."""
    with tempfile.TemporaryDirectory(prefix="same-outputs-") as tmp:
        before_tree, after_tree = Path(tmp) / "base", Path(tmp) / "here"
        _git("worktree", "add", "--detach", str(before_tree), base)
        try:
            before = _run_smoke(before_tree, before_tree / "workflow")
            _copy_checkout(after_tree)
            after = _run_smoke(after_tree, after_tree / "workflow")
            return compare_trees(before, after)
        finally:
            _git("worktree", "remove", "--force", str(before_tree))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--base", metavar="REV", help="git revision to compare this checkout with")
    group.add_argument("--compare", nargs=2, metavar=("A", "B"), type=Path)
    args = parser.parse_args(argv)
    problems = run_and_compare(args.base) if args.base else compare_trees(*args.compare)
    for line in problems:
        print(line)
    print("same outputs" if not problems else f"{len(problems)} difference(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
