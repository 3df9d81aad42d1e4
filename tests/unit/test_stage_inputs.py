"""Damaged inputs are named in one line with the rule that rebuilds them (issue 14, item 3).

The file checks of ``io`` on every kind of input, the one-line report of
``stage.describe_damage``, and the producer table ``stage.PRODUCERS`` against
the workflow's own DAG. tests/integration/test_damaged_inputs.py damages real
files of a finished study and runs the jobs.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from cathode_dem import io, stage
from cathode_dem.config import preset_configs
from cathode_dem.geometry.stl import stl_text
from cathode_dem.simulate import snapshots

from tests.conftest import ROOT, corrupt_hdf5_chunk, snapshot_record
from tests.integration.conftest import SNAKEMAKE, copy_workflow


def _cut(path, keep: float = 0.5) -> None:
    """Truncate a file to a fraction of its size, as a full disk or a killed copy leaves it."""
    size = path.stat().st_size
    with open(path, "r+b") as fh:
        fh.truncate(int(size * keep))


def _write(kind: str, path) -> None:
    if kind == "h5":
        snap = snapshot_record(50, seed=1)
        snapshots.write_snapshots(path, [snap, snap], {"case": "C"})
    elif kind == "json":
        io.write_json(path, {"a": list(range(50)), "b": {"c": 1.5}})
    elif kind == "yaml":
        path.write_text(yaml.safe_dump({"a": {"b": [1, 2, 3]}, "c": "text " * 20}))
    elif kind == "tsv":
        io.write_text(path, "case\tx\ty\n" + "".join(f"C{i}\t{i}\t{2 * i}\n" for i in range(9)))
    elif kind == "stl":
        vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
        io.write_text(path, stl_text("part", vertices, np.array([[0, 1, 2], [0, 1, 3], [1, 2, 3]])))


@pytest.mark.parametrize("kind", ["h5", "json", "yaml", "tsv", "stl"])
def test_check_file_passes_a_good_file_and_names_a_truncated_one(tmp_path, kind):
    path = tmp_path / f"file.{kind}"
    _write(kind, path)
    io.check_file(path, deep=True)
    _cut(path, 0.6 if kind != "yaml" else 0.33)
    with pytest.raises(io.DamagedFileError) as err:
        io.check_file(path)
    assert err.value.path == path and "\n" not in str(err.value)
    assert str(path) in str(err.value)


def test_a_corrupt_hdf5_chunk_is_found_by_the_deep_check_and_by_reading(tmp_path):

    path = tmp_path / "snapshots.h5"
    snapshots.write_snapshots(path, [snapshot_record(2000, seed=1)], {"case": "C"})
    corrupt_hdf5_chunk(path, "snapshots/000000/x")
    io.check_file(path)  # the structure is intact
    with pytest.raises(io.DamagedFileError, match=r"\.h5: unreadable data in /snapshots/000000/x"):
        io.check_file(path, deep=True)
    with pytest.raises(io.DamagedFileError, match="unreadable HDF5 data"):
        snapshots.read_snapshot(path, -1)


def test_readers_raise_damaged_file_error(tmp_path):
    h5 = tmp_path / "s.h5"
    snapshots.write_snapshots(h5, [snapshot_record(50, seed=1)], {"case": "C"})
    _cut(h5)
    for read in (snapshots.snapshot_count, snapshots.read_snapshot):
        with pytest.raises(io.DamagedFileError, match="not a readable HDF5 file"):
            read(h5)
    js = tmp_path / "a.json"
    js.write_text('{"a": [1, 2')
    with pytest.raises(io.DamagedFileError, match="not valid JSON"):
        io.read_json(js)
    with pytest.raises(FileNotFoundError):  # missing is not damaged
        snapshots.read_snapshot(tmp_path / "missing.h5")


def test_a_cut_off_dump_is_damaged(tmp_path):
    rows = "".join(f"{i} 1 0 0 0 0 0 0 1e-6\n" for i in range(1, 11))
    text = (
        "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n10\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id type x y z vx vy vz radius\n" + rows
    )
    dump = tmp_path / "segment_00000.dump"
    dump.write_text(text)
    assert len(snapshots.read_dump(dump)["id"]) == 10
    for keep in (len(text) - 40, len(text) - 7, 30):
        dump.write_text(text[:keep])
        with pytest.raises(io.DamagedFileError, match="segment_00000.dump"):
            snapshots.read_dump(dump)


@pytest.fixture
def smoke_config(monkeypatch) -> dict:
    monkeypatch.chdir(ROOT)
    return preset_configs(ROOT)["smoke"]


def test_describe_damage_names_file_rule_and_rebuild_command(smoke_config):
    err = io.DamagedFileError("results/smoke/sim/C/snapshots.h5", "not a readable HDF5 file\n(x)")
    line = stage.describe_damage(err, smoke_config)
    assert "\n" not in line
    assert line.startswith("damaged input results/smoke/sim/C/snapshots.h5: not a readable")
    assert "rule simulate makes it" in line
    assert line.endswith(
        "`snakemake --cores 2 --configfile config/smoke.yaml "
        "--forcerun results/smoke/sim/C/snapshots.h5`"
    )


def test_describe_damage_of_meshes_work_files_and_sources(smoke_config):
    def line(path: str) -> str:
        return stage.describe_damage(io.DamagedFileError(path, "bad"), smoke_config)

    assert "rule geometry makes it" in line("results/smoke/geometry/die.stl")
    assert "--forcerun results/smoke/geometry/geometry.json`" in line(
        "results/smoke/geometry/die.stl"
    )
    work = line("results/smoke/sim/E/work/dumps/segment_00003.dump")
    assert "rule simulate makes it" in work
    assert "`rm -rf results/smoke/sim/E/work && snakemake --cores 2" in work
    assert "--forcerun results/smoke/sim/E/run.json`" in work
    assert "no rule makes it: restore it (e.g. `git checkout -- config/cases.tsv`)" in line(
        "config/cases.tsv"
    )
    # the reduction check's files lie beside the studies' folders, whatever the preset
    plug = line("results/invariance/quick/plugs/low/seed1/plug.dump")
    assert "rule invariance_plug makes it" in plug
    assert "--forcerun results/invariance/quick/plugs/low/seed1/plug.json`" in plug
    run = line("results/invariance/full/runs/high/default/c/seed2/result.json")
    assert "rule invariance_run makes it" in run


def test_describe_damage_of_a_config_that_is_no_preset(smoke_config):
    config = json.loads(json.dumps(smoke_config))
    config["simulation"]["max_revolutions"] = 8.0
    err = io.DamagedFileError("results/smoke/properties/C.json", "x")
    line = stage.describe_damage(err, config)
    assert "`snakemake --cores 2 --forcerun results/smoke/properties/C.json`" in line
    assert line.endswith("and this run's --configfile options")


def test_describe_damage_of_the_default_preset(monkeypatch):
    monkeypatch.chdir(ROOT)
    config = preset_configs(ROOT)["default"]
    err = io.DamagedFileError("results/default/section/C.h5", "x")
    assert stage.describe_damage(err, config).endswith(
        "rule section makes it: rebuild it with "
        "`snakemake --cores 2 --forcerun results/default/section/C.h5`"
    )


def test_job_inputs_bring_the_meshes_of_the_geometry(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    geometry = tmp_path / "results/s/geometry"
    geometry.mkdir(parents=True)
    for name in ("geometry.json", "barrel.stl", "die.stl"):
        (geometry / name).write_text("{}")
    inputs = stage.job_inputs(["results/s/geometry/geometry.json"], {"study": {"name": "s"}})
    assert [p.name for p in inputs] == ["geometry.json", "barrel.stl", "die.stl"]


def _dag_jobs(repo, *args: str) -> list[tuple[str, list[str], list[str]]]:
    """(rule, inputs, outputs) of every job of a forced dry run."""
    proc = subprocess.run(
        [str(SNAKEMAKE), "-n", "--forceall", "--nolock", *args],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", proc.stdout):
        head = re.match(r"(?:local)?rule (\w+):", block)
        if not head:
            continue
        fields = dict(re.findall(r"^    (input|output): (.*)$", block, flags=re.MULTILINE))
        jobs.append(
            (head[1], fields.get("input", "").split(", "), fields.get("output", "").split(", "))
        )
    return jobs


def test_producers_agree_with_the_workflow_dag(tmp_path):
    """Every results file a job reads maps to the rule the DAG makes it with."""
    repo = copy_workflow(tmp_path)
    overlay = tmp_path / "sweep.yaml"
    overlay.write_text("sweeps: [{base: C, parameter: rpm, values: [100]}]\n")
    config = {"study": {"name": "default"}}
    targets = ("all", "invariance_quick")  # the study and the reduction check
    jobs = _dag_jobs(repo, "--configfile", str(overlay), "--", *targets)
    made_by = {out: rule for rule, _, outputs in jobs for out in outputs if out}
    assert {"simulate", "section", "movies", "sweep_trend", "invariance_run"} <= set(
        made_by.values()
    )
    # the target rules only collect files; every other job runs a stage script
    read = {i for r, ins, _ in jobs if r not in targets for i in ins if i.startswith("results/")}
    assert read, "no job reads a results file?"
    for path in sorted(read):
        found = stage.producer_of(path, config)
        assert found is not None, f"{path} is read by a job but has no producer"
        assert found[0].rule == made_by[path], path
    for path, rule in made_by.items():
        found = stage.producer_of(path, config)
        assert found is None or found[0].rule == rule, (path, rule)
    for producer in stage.PRODUCERS:  # no entry is stale
        matches = [p for p in made_by if producer.match(p.split("/", 2)[2]) is not None]
        if producer.target:  # an undeclared file: its target is the rule's output
            example = {"case": "C", "protocol": "quick", "cohesion": "low", "seed": "0"}
            target = f"{producer.root or 'results/default'}/{producer.target.format(**example)}"
            assert made_by.get(target) == producer.rule, producer
        else:
            assert matches, f"{producer.pattern} matches no output of the workflow"
    shutil.rmtree(repo / ".snakemake", ignore_errors=True)


def _job(tmp_path, inputs: list, rule: str = "fig3_mixing") -> SimpleNamespace:
    """What a rule script gets as ``snakemake``, as far as stage.run uses it."""
    return SimpleNamespace(
        rule=rule,
        input=[str(p) for p in inputs],
        log=[str(tmp_path / "job.log")],
        config={"study": {"name": "s", "preset": "none"}},
    )


def _corrupt_store(tmp_path):

    path = tmp_path / "results/s/sim/C/snapshots.h5"
    snapshots.write_snapshots(path, [snapshot_record(2000, seed=1)], {"case": "C"})
    corrupt_hdf5_chunk(path, "snapshots/000000/x")
    return path


def test_run_reports_a_damaged_input_before_main_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "results/s/properties/C.json"
    path.parent.mkdir(parents=True)
    path.write_text('{"porosity": 0.')
    ran = []
    with pytest.raises(SystemExit) as stop:
        stage.run(_job(tmp_path, [path], "properties_table"), ran.append)
    assert stop.value.code == 1 and ran == []
    (line,) = (tmp_path / "job.log").read_text().splitlines()
    assert "[properties_table] damaged input results/s/properties/C.json: not valid JSON" in line
    assert "rule properties makes it" in line and line in capsys.readouterr().err


def test_run_finds_the_damaged_input_behind_a_raw_read_error(tmp_path, monkeypatch, capsys):
    """Code reading HDF5 itself (plotting) fails with h5py's OSError; the deep check names it."""
    import h5py

    monkeypatch.chdir(tmp_path)
    path = _corrupt_store(tmp_path)

    def main(smk):
        with h5py.File(smk.input[0]) as f:
            f["snapshots/000000/x"][()]

    with pytest.raises(SystemExit):
        stage.run(_job(tmp_path, [path]), main)
    (line,) = (tmp_path / "job.log").read_text().splitlines()
    assert "damaged input results/s/sim/C/snapshots.h5: unreadable data in /snapshots/000000/x" in (
        line
    )
    assert "rule simulate makes it" in line and "Traceback" not in capsys.readouterr().err


def test_run_keeps_the_traceback_of_a_bug(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "results/s/properties/C.json"
    path.parent.mkdir(parents=True)
    path.write_text('{"porosity": 0.5}\n')

    def main(smk):
        return io.read_json(smk.input[0])["tortuosity"]

    with pytest.raises(KeyError):
        stage.run(_job(tmp_path, [path], "properties_table"), main)
