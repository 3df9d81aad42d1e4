"""The segments of a check run: where they are cut, what a resumed run continues after,
and one run's record from its segments'."""

from __future__ import annotations

from pathlib import Path

import pytest
from cathode_dem.invariance import segments
from cathode_dem.io import write_json
from cathode_dem.simulate import restarts

PHASES = [("relaxation", 25, 0.0), ("stroke", 40, -1e-3)]


def test_segments_cut_each_phase_at_the_same_absolute_steps() -> None:
    plan = segments.plan_segments(PHASES, 10)
    assert [(s.phase, s.start, s.end) for s in plan] == [
        ("relaxation", 0, 10),
        ("relaxation", 10, 20),
        ("relaxation", 20, 25),
        ("stroke", 25, 30),
        ("stroke", 30, 40),
        ("stroke", 40, 50),
        ("stroke", 50, 60),
        ("stroke", 60, 65),
    ]
    assert [s.index for s in plan] == list(range(8)) and {s.count for s in plan} == {8}
    assert [s.dumps for s in plan if s.dumps] == [
        ["dumps/relaxation.dump"],
        ["dumps/stroke.dump", "dumps/final.dump"],
    ]
    assert plan[0].restart_in is None and plan[3].restart_in == plan[2].restart_out
    assert {s.velocity for s in plan if s.phase == "stroke"} == {-1e-3}
    whole = segments.plan_segments(PHASES, None)
    assert [(s.start, s.end) for s in whole] == [(0, 25), (25, 65)]
    with pytest.raises(ValueError, match="segment_steps 0"):
        segments.plan_segments(PHASES, 0)


def _folder(tmp_path: Path) -> Path:
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "piston.stl").write_text("solid piston\nendsolid piston\n")
    (tmp_path / "plug.data").write_text("plug\n")
    return tmp_path


def _record(work: Path, index: int, payload: bytes) -> dict:
    name = segments.restart_name(index)
    (work / name).parent.mkdir(exist_ok=True)
    (work / name).write_bytes(payload)
    size, digest = restarts.file_digest(work / name)
    return {"index": index, "restart": name, "restart_bytes": size, "restart_sha256": digest}


def test_a_run_resumes_after_its_newest_intact_restart_and_starts_over_on_other_decks(
    tmp_path,
) -> None:
    work = _folder(tmp_path)
    fp = segments.fingerprint(["deck 0", "deck 1", "deck 2"], work)
    done = [_record(work, k, bytes([k]) * 64) for k in range(3)]
    write_json(work / segments.PROGRESS_FILE, {"fingerprint": fp, "segments": done})
    (work / segments.restart_name(2)).write_bytes(b"cut")  # damaged after it was recorded
    assert [r["index"] for r in segments.resume_point(work, fp)] == [0, 1]
    other = segments.fingerprint(["deck 0", "deck 1", "another deck 2"], work)
    assert other != fp
    (work / "dumps").mkdir(exist_ok=True)
    (work / "dumps" / "final.dump").write_text("of the other run\n")
    assert segments.resume_point(work, other) == []
    assert not (work / segments.PROGRESS_FILE).exists()
    assert not list((work / "restart").iterdir()) and not list((work / "dumps").iterdir())
    (work / "plug.data").write_text("another plug\n")
    assert segments.fingerprint(["deck 0", "deck 1", "deck 2"], work) != fp


def test_a_damaged_progress_file_starts_the_run_over(tmp_path) -> None:
    work = _folder(tmp_path)
    (work / segments.PROGRESS_FILE).write_text('{"fingerprint": ')
    assert segments.resume_point(work, "fp") == []


def test_the_runs_record_sums_its_segments_and_drops_the_repeated_rows() -> None:
    def rows(*steps: int) -> list[dict]:
        return [{"Step": s, "Atoms": 100.0} for s in steps]

    done = [
        {"wall_time_s": 1.0, "cpu_time_s": 0.9, "thermo": rows(0, 5, 10), "warnings": ["w1"]},
        {"wall_time_s": 2.0, "cpu_time_s": 1.8, "thermo": rows(10, 15, 20), "warnings": []},
    ]
    run = segments.combined(done, 1)
    assert [r["Step"] for r in run["thermo"]] == [0, 5, 10, 15, 20]
    assert run["particle_steps"] == pytest.approx(100.0 * 20)
    assert (run["wall_time_s"], run["cpu_time_s"]) == pytest.approx((3.0, 2.7))
    assert run["warnings"] == ["w1"]
    assert run["segments"] == {"count": 2, "launched_by_this_call": 1}
