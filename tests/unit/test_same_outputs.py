"""tests/same_outputs.py finds every changed result and ignores only wall-clock records."""

from __future__ import annotations

import json
import shutil

import h5py
import matplotlib.pyplot as plt
import numpy as np
import pytest

from tests.same_outputs import compare_trees


def _write_tree(root):
    (root / "sim" / "C").mkdir(parents=True)
    (root / "logs").mkdir()
    with h5py.File(root / "sim" / "C" / "snapshots.h5", "w") as handle:
        handle.create_dataset("x", data=np.arange(6.0).reshape(2, 3))
        handle.attrs["case"] = "C"
    record = {"porosity": 0.41, "wall_time": 12.5, "series": [{"step": 1, "wall_time": 1.0}]}
    (root / "sim" / "C" / "run.json").write_text(json.dumps(record))
    (root / "runs.tsv").write_text("Case\tWall time (s)\tInside\nC\t10.2\t4199\n")
    (root / "mesh.stl").write_text("solid s\nendsolid s\n")
    (root / "logs" / "C.log").write_text("took 3 s\n")
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    fig.savefig(root / "fig.png", dpi=50)
    plt.close(fig)


@pytest.fixture
def trees(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _write_tree(a)
    shutil.copytree(a, b)
    return a, b


def test_identical_trees_compare_equal(trees):
    assert compare_trees(*trees) == []


def test_wall_clock_records_are_ignored(trees):
    a, b = trees
    record = json.loads((b / "sim/C/run.json").read_text())
    record["wall_time"], record["series"][0]["wall_time"] = 99.0, 7.0
    (b / "sim/C/run.json").write_text(json.dumps(record))
    (b / "runs.tsv").write_text("Case\tWall time (s)\tInside\nC\t77.0\t4199\n")
    (b / "logs" / "C.log").write_text("took 9 s\n")
    assert compare_trees(a, b) == []


def _change_h5(b):
    with h5py.File(b / "sim/C/snapshots.h5", "r+") as handle:
        handle["x"][0, 0] = np.nextafter(0.0, 1.0)


def _change_json(b):
    (b / "sim/C/run.json").write_text(json.dumps({"porosity": 0.4100001, "wall_time": 12.5}))


def _change_png(b):
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [1, 0])
    fig.savefig(b / "fig.png", dpi=50)
    plt.close(fig)


CHANGES = {
    "sim/C/snapshots.h5": _change_h5,
    "sim/C/run.json": _change_json,
    "runs.tsv": lambda b: (b / "runs.tsv").write_text("Case\tWall time (s)\tInside\nC\t1\t4198\n"),
    "mesh.stl": lambda b: (b / "mesh.stl").write_text("solid t\nendsolid t\n"),
    "fig.png": _change_png,
    "new.json": lambda b: (b / "new.json").write_text("{}"),
}


@pytest.mark.parametrize("name", sorted(CHANGES))
def test_any_changed_result_is_reported(trees, name):
    a, b = trees
    CHANGES[name](b)
    problems = compare_trees(a, b)
    assert len(problems) == 1 and name in problems[0], problems
