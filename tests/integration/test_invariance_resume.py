"""A check run killed mid-way resumes where it stopped and computes what an unbroken run
does (real LIGGGHTS, the test protocol's plug)."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from cathode_dem.config import preset_configs
from cathode_dem.invariance import check, configuration, running, segments
from cathode_dem.io import read_json

from tests.conftest import ROOT

pytestmark = pytest.mark.liggghts


class KilledError(Exception):
    """Stands for a kill: raised from the progress sink, it ends LIGGGHTS mid-segment."""


@pytest.fixture(scope="module")
def plug_and_settings(tmp_path_factory) -> tuple[dict, dict, configuration.Protocol, float, Path]:
    if shutil.which("liggghts") is None:
        pytest.skip("LIGGGHTS not installed")
    tmp = tmp_path_factory.mktemp("resume")
    configs = preset_configs(ROOT)
    protocol = configuration.resolved_protocol("test", configs["default"])
    speed = configuration.piston_speed(ROOT, configs["default"], "C")["value"]
    paper = configuration.run_settings(configs["paper"], "low", "paper")
    plug = running.prepare_plug(paper, protocol, speed, tmp / "plug", lambda line: None)
    default = configuration.run_settings(configs["default"], "low", "default")
    return plug, default, protocol, speed, tmp


def test_a_killed_run_resumes_after_its_last_segment_and_ends_as_an_unbroken_one(
    plug_and_settings,
) -> None:
    plug, settings, protocol, speed, tmp = plug_and_settings
    unbroken = check.run_one(settings, protocol, plug, speed, tmp / "unbroken", lambda line: None)
    count = unbroken["segments"]["count"]
    assert count >= 4  # the relaxation and a stroke cut in segments

    def kill_in_third_segment(line: str) -> None:
        if f"segment 3/{count}" in line:
            raise KilledError(line)

    with pytest.raises(KilledError):
        check.run_one(settings, protocol, plug, speed, tmp / "broken", kill_in_third_segment)
    work = tmp / "broken"
    assert not (work / "dumps" / "final.dump").exists()
    assert len(read_json(work / segments.PROGRESS_FILE)["segments"]) == 2
    lines: list[str] = []
    resumed = check.run_one(settings, protocol, plug, speed, work, lines.append)
    assert any("resuming after segment 2 of" in line for line in lines), lines[:5]
    assert not any("segment 1/" in line or "segment 2/" in line for line in lines)
    assert resumed["segments"] == {"count": count, "launched_by_this_call": count - 2}
    # the same restarts at the same steps: the same particles, bit for bit
    for name in ("relaxation.dump", "final.dump"):
        a = (tmp / "unbroken" / "dumps" / name).read_bytes()
        assert (work / "dumps" / name).read_bytes() == a, name
    assert resumed["metrics"] == unbroken["metrics"]
    rows = {name: thermo(tmp / name) for name in ("unbroken", "broken")}
    steps = [row["Step"] for row in rows["broken"]]
    assert steps == sorted(set(steps))  # a segment's first row (its restart's) is not repeated
    assert rows["broken"] == rows["unbroken"]
    assert sorted(p.name for p in (work / "restart").iterdir()) == [
        Path(segments.restart_name(k)).name for k in (count - 2, count - 1)
    ]


def thermo(workdir: Path) -> list[dict]:
    """A run's thermo rows from its segments' records, without the CPU time."""
    done = read_json(workdir / segments.PROGRESS_FILE)["segments"]
    return [
        {k: v for k, v in row.items() if k != "CPU"} for row in segments.combined(done, 0)["thermo"]
    ]


def test_the_piston_moves_on_across_segments_as_within_one(plug_and_settings) -> None:
    plug, settings, protocol, speed, tmp = plug_and_settings
    whole = replace(protocol, segment_rows=10**6)  # one launch per phase
    runs = {
        name: check.run_one(settings, p, plug, speed, tmp / name, lambda line: None)
        for name, p in (("cut", protocol), ("whole", whole))
    }
    assert runs["whole"]["segments"]["count"] == 2 < runs["cut"]["segments"]["count"]
    for run in runs.values():
        final = running.read_die_dump(Path(run["workdir"]) / "dumps" / "final.dump")
        top = float((final["x"][:, 2] + final["radius"]).max())
        # the plug's top under the piston's end height: the piston was not set back
        assert top <= run["z_piston"]["end"] + 0.1 * settings["materials"]["diameter"]["BC"]
    pressure = [runs[n]["piston"]["pressure"] for n in runs]
    assert pressure[0] == pytest.approx(pressure[1], rel=0.05)
