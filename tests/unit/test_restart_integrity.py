"""Restart files are checked when written and before they are read; a bad one is set aside.

The files here are synthetic but laid out as LIGGGHTS 3.8 writes them (header
fields, then data the check skips, then one chunk of atom records per MPI
rank); the integration tests read real ones.
"""

import logging
import struct

import numpy as np
import pytest
from cathode_dem.io import read_json, write_json
from cathode_dem.simulate import restarts, runcontrol


def _restart_bytes(atoms_per_rank=(3, 2), header_atoms=None) -> bytes:
    def text(flag, value):
        raw = value.encode() + b"\0"
        return struct.pack("<ii", flag, len(raw)) + raw

    def integer(flag, value):
        return struct.pack("<ii", flag, value)

    header = b"".join(
        [
            text(0, "Version LIGGGHTS-PUBLIC 3.8.0"),
            integer(1, 4),
            integer(2, 4),
            integer(3, 8),
            text(4, "si"),
            struct.pack("<iq", 5, 2508),  # NTIMESTEP, a bigint
            integer(6, 3),
            integer(7, len(atoms_per_rank)),  # NPROCS
            text(22, "granular"),
            struct.pack("<iq", 23, sum(atoms_per_rank) if header_atoms is None else header_atoms),
            struct.pack("<id", 37, -1.0e-4),  # BOXLO_0, a double
            struct.pack("<i", -1),
        ]
    )
    skipped = b"\x07" * 37  # groups, force field and fixes
    chunks = b""
    for rank, atoms in enumerate(atoms_per_rank):
        values: list[float] = []
        for atom in range(atoms):
            length = 5 + (atom + rank) % 3  # records differ in length (fix data)
            values += [float(length)] + [0.25 * atom] * (length - 1)
        chunks += struct.pack("<i", len(values)) + np.array(values, dtype="<f8").tobytes()
    return header + skipped + chunks


@pytest.mark.parametrize("ranks", [(3,), (3, 2), (4, 0, 1)])
def test_a_complete_restart_passes(tmp_path, ranks):
    path = tmp_path / "r.restart"
    path.write_bytes(_restart_bytes(ranks))
    assert restarts.restart_defect(path) is None


def test_a_restart_cut_anywhere_fails(tmp_path):
    data = _restart_bytes((3, 2))
    path = tmp_path / "r.restart"
    for cut in range(len(data)):
        path.write_bytes(data[:cut])
        assert restarts.restart_defect(path) is not None, f"cut at byte {cut} passed"


def test_a_restart_missing_atoms_of_its_header_fails(tmp_path):
    path = tmp_path / "r.restart"
    path.write_bytes(_restart_bytes((3, 2), header_atoms=6))
    assert "6 atoms" in restarts.restart_defect(path)
    assert restarts.restart_defect(tmp_path / "none") == "missing"


# -- resuming: the newest intact restart is used, damaged ones are set aside --------


@pytest.fixture
def case(tmp_path):
    """A prepared work folder with three recorded segments, as a killed run leaves it."""
    geometry = tmp_path / "geometry"
    geometry.mkdir()
    for name in ("barrel", "outlet"):
        (geometry / f"{name}.stl").write_text(f"solid {name}\nendsolid {name}\n")
    plan = {"case": "C", "wall_meshes": ["barrel"], "prefill": None, "mpi_ranks": 1}
    run = runcontrol.CaseRun(plan, "# deck\n", geometry, tmp_path / "work", [])
    progress = run.prepare()
    for index in range(3):
        name = f"restart/segment_{index:05d}.restart"
        (run.workdir / name).write_bytes(_restart_bytes((3 + index,)))
        size, digest = restarts.file_digest(run.workdir / name)
        progress["segments"].append(
            {"index": index, "restart": name, "restart_bytes": size, "restart_sha256": digest}
        )
    (run.workdir / progress["segments"][0]["restart"]).unlink()  # only two are kept
    write_json(run.progress_path, progress)
    return run


def _restart_of(run, index):
    return run.workdir / f"restart/segment_{index:05d}.restart"


def test_an_intact_run_resumes_after_its_last_segment(case, caplog):
    with caplog.at_level(logging.INFO):
        progress = case.prepare()
    assert [s["index"] for s in progress["segments"]] == [0, 1, 2]
    assert "resuming after segment 2" in caplog.text


def test_a_truncated_last_restart_is_set_aside_and_the_run_resumes_before_it(case, caplog):
    last = _restart_of(case, 2)
    last.write_bytes(last.read_bytes()[:-100])
    with caplog.at_level(logging.INFO):
        progress = case.prepare()
    assert [s["index"] for s in progress["segments"]] == [0, 1]
    assert read_json(case.progress_path)["segments"] == progress["segments"]
    assert not last.exists()
    aside = list((case.workdir / runcontrol.SET_ASIDE).iterdir())
    assert [p.name.split(".restart")[0] for p in aside] == ["segment_00002"]
    assert "restart file" in caplog.text and "segment 2 is" in caplog.text
    assert "set aside as" in caplog.text
    assert "resuming from segment 1" in caplog.text
    assert "deck or meshes changed" not in caplog.text


def test_a_changed_restart_of_the_same_size_is_caught_by_its_checksum(case, caplog):
    last = _restart_of(case, 2)
    data = bytearray(last.read_bytes())
    data[-3] ^= 0xFF  # still a complete file: only the checksum tells
    last.write_bytes(bytes(data))
    with caplog.at_level(logging.WARNING):
        progress = case.prepare()
    assert len(progress["segments"]) == 2
    assert "SHA-256 differs" in caplog.text


def test_a_deleted_last_restart_resumes_before_it_not_from_zero(case, caplog):
    _restart_of(case, 2).unlink()
    with caplog.at_level(logging.INFO):
        progress = case.prepare()
    assert len(progress["segments"]) == 2
    assert "segment 2 is missing" in caplog.text
    assert "deck or meshes changed" not in caplog.text


def test_no_intact_restart_left_starts_from_the_beginning_and_says_so(case, caplog):
    for index in (1, 2):
        _restart_of(case, index).write_bytes(b"")
    with caplog.at_level(logging.INFO):
        progress = case.prepare()
    assert progress["segments"] == []
    assert "no intact restart file left" in caplog.text
    assert len(list((case.workdir / runcontrol.SET_ASIDE).iterdir())) == 2


def test_records_without_a_checksum_are_checked_for_completeness(case, caplog):
    progress = read_json(case.progress_path)
    for record in progress["segments"]:
        del record["restart_bytes"], record["restart_sha256"]
    write_json(case.progress_path, progress)
    assert len(case.prepare()["segments"]) == 3
    last = _restart_of(case, 2)
    last.write_bytes(last.read_bytes()[:-8])
    with caplog.at_level(logging.WARNING):
        assert len(case.prepare()["segments"]) == 2
    assert "incomplete" in caplog.text


def test_unfinished_segment_files_are_removed_on_resume(case):
    part = case.workdir / "restart/.segment_00003.restart.part"
    part.write_bytes(b"half")
    case.prepare()
    assert not part.exists()


def test_the_fingerprint_ignores_the_rank_count_and_nothing_else(tmp_path):
    """A restart is read on any rank count, so a case resumes on other ranks; any other
    change of the deck or of a mesh starts it over."""
    (tmp_path / "barrel.stl").write_text("solid barrel\nendsolid barrel\n")
    deck = "atom_modify map array\nprocessors 1 1 1\nneighbor 2.5e-06 bin\n"
    same = restarts.fingerprint(deck, tmp_path)
    assert restarts.fingerprint(deck.replace("1 1 1", "1 1 2"), tmp_path) == same
    assert restarts.fingerprint(deck.replace("2.5e-06", "5e-06"), tmp_path) != same
    (tmp_path / "barrel.stl").write_text("solid barrel\n\nendsolid barrel\n")
    assert restarts.fingerprint(deck, tmp_path) != same


def test_the_restart_liggghts_forces_when_stopped_is_deleted(case):
    forced = case.workdir / "restart_forced_liggghts_54520.data"
    forced.write_bytes(_restart_bytes((3,)))
    progress = case.prepare()
    assert not forced.exists()
    assert len(progress["segments"]) == 3 and _restart_of(case, 2).exists()  # resumed as before
