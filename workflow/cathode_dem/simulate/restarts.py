"""Restart files that can be trusted: written under a temporary name, checked, then published.

LIGGGHTS writes a restart file with no end marker, so a file cut short (disk full,
a killed writer) reads as a restart until ``read_restart`` fails on it. A restart
is therefore checked complete when it is written (its per-rank atom chunks must
hold the header's atom count), its size and SHA-256 are recorded, and it is
checked against that record before it is read. Restarts of a different deck or
mesh set are never read (``fingerprint``).
"""

from __future__ import annotations

import hashlib
import os
import struct
from collections.abc import Iterator
from pathlib import Path

import numpy as np

# Header fields of a LIGGGHTS (LAMMPS 2013) restart file: flag -> value type, from
# write_restart.cpp. Characters are (int length, bytes); all others are ints, except
# the box, special-bond factors and tilts (doubles).
_RESTART_TEXT_FLAGS = {0, 4, 22}  # VERSION, UNITS, ATOM_STYLE
_RESTART_BIGINT_FLAGS = {5, 23, 25, 28, 31, 34}  # NTIMESTEP, NATOMS, NBONDS, ...
_RESTART_DOUBLE_FLAGS = range(37, 52)
_RESTART_NATOMS, _RESTART_NPROCS, _RESTART_BIGINT_SIZE = 23, 7, 3
#: Restart files a segmented run keeps: the one to resume from and its predecessor.
RESTARTS_KEPT = 2


def file_digest(path: Path) -> tuple[int, str]:
    """(size in bytes, SHA-256 hex digest) of a file, read in 1 MiB blocks."""
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        while block := fh.read(1 << 20):
            h.update(block)
            size += len(block)
    return size, h.hexdigest()


def fingerprint(deck_text: str, mesh_dir: Path) -> str:
    """Hash of the deck and meshes: restart files are only valid for the same pair.

    The ``processors`` line is left out: a LIGGGHTS restart holds no decomposition and
    is read on any rank count, so a case may resume on other ranks than it began on.
    """
    kept = [ln for ln in deck_text.splitlines() if not ln.startswith("processors ")]
    h = hashlib.sha256("\n".join(kept).encode())
    for mesh in sorted(mesh_dir.glob("*.stl")):
        h.update(mesh.name.encode())
        h.update(mesh.read_bytes())
    return h.hexdigest()


def _restart_header(data: bytes) -> tuple[dict[int, object], int]:
    """Header fields of a restart file and the offset just past them."""
    fields: dict[int, object] = {}
    pos, bigint = 0, 8
    while True:
        (flag,) = struct.unpack_from("<i", data, pos)
        pos += 4
        if flag == -1:
            return fields, pos
        if flag in _RESTART_TEXT_FLAGS:
            (n,) = struct.unpack_from("<i", data, pos)
            value: object = data[pos + 4 : pos + 4 + n].rstrip(b"\0").decode(errors="replace")
            pos += 4 + n
            if flag == 22 and value == "hybrid":  # sub-styles follow: count, then strings
                (k,) = struct.unpack_from("<i", data, pos)
                pos += 4
                for _ in range(k):
                    pos += 4 + struct.unpack_from("<i", data, pos)[0]
        elif flag in _RESTART_BIGINT_FLAGS:
            value = int.from_bytes(data[pos : pos + bigint], "little", signed=True)
            pos += bigint
        elif flag in _RESTART_DOUBLE_FLAGS:
            (value,) = struct.unpack_from("<d", data, pos)
            pos += 8
        elif 0 < flag < 37:
            (value,) = struct.unpack_from("<i", data, pos)
            pos += 4
            if flag == _RESTART_BIGINT_SIZE:
                bigint = int(value)
        else:
            raise ValueError(f"unknown header field {flag} at byte {pos - 4}")
        fields[flag] = value


def _atoms_in_chunk(data: bytes, start: int, n: int) -> int | None:
    """Atoms in a chunk of ``n`` doubles at ``start`` (None: the records do not tile it).

    Every atom's record begins with its own length in doubles.
    """
    values = np.frombuffer(data, dtype="<f8", count=n, offset=start)
    i = atoms = 0
    while i < n:
        m = values[i]
        if not (1 <= m <= n - i) or m != int(m):
            return None
        i += int(m)
        atoms += 1
    return atoms


def _chunk_candidates(data: bytes, end: int, lo: int) -> Iterator[int]:
    """Offsets p >= lo, nearest to ``end`` first, whose int n starts n doubles ending at ``end``."""
    last = end - 4  # where the int of an empty chunk would be
    if last < lo:
        return
    ints = np.frombuffer(data, dtype="<i4", offset=last % 4, count=(end - last % 4) // 4)
    backwards = ints[(last - last % 4) // 4 :: -2][: (last - lo) // 8 + 1]  # p = last - 8 n
    block = 1 << 20  # bounded memory for restart files of any size
    for first in range(0, len(backwards), block):
        values = backwards[first : first + block]
        hits = np.flatnonzero(values == np.arange(first, first + len(values))) + first
        yield from (int(last - 8 * n) for n in hits)


def _chunks_hold(data: bytes, end: int, lo: int, chunks: int, atoms: int) -> bool:
    """Can ``chunks`` per-process chunks end exactly at ``end`` and hold ``atoms`` atoms?"""
    if chunks == 0:
        return atoms == 0
    for p in _chunk_candidates(data, end, lo):
        found = _atoms_in_chunk(data, p + 4, (end - p - 4) // 8)
        if (
            found is not None
            and found <= atoms
            and _chunks_hold(data, p, lo, chunks - 1, atoms - found)
        ):
            return True
    return False


def restart_defect(path: Path) -> str | None:
    """Why a LIGGGHTS restart file is not complete, or None if it is.

    A restart ends with one chunk per MPI rank (an int n, then n doubles of atom
    records, each beginning with its own length); their atoms must add up to
    the header's atom count. A file cut short anywhere fails this check.
    """
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        return "missing"
    if not data:
        return "empty"
    try:
        fields, end_of_header = _restart_header(data)
        natoms, nprocs = fields[_RESTART_NATOMS], fields[_RESTART_NPROCS]
    except (struct.error, ValueError, KeyError) as err:
        return f"its header is unreadable ({err})"
    if not _chunks_hold(data, len(data), end_of_header, int(nprocs), int(natoms)):
        return f"incomplete: its atom data do not hold the {natoms} atoms of its header"
    return None


def recorded_restart_defect(workdir: Path, record: dict) -> str | None:
    """Why a segment's restart file differs from what was recorded when it was written.

    Records written before sizes and checksums were kept are checked for
    completeness instead.
    """
    path = Path(workdir) / record["restart"]
    if not path.exists():
        return "missing"
    if "restart_sha256" not in record:
        return restart_defect(path)
    size, digest = file_digest(path)
    if size != record["restart_bytes"]:
        return f"{size} bytes, {record['restart_bytes']} when it was written"
    if digest != record["restart_sha256"]:
        return "changed since it was written (SHA-256 differs)"
    return None


def part_name(name: str) -> str:
    """The temporary name LIGGGHTS writes ``name`` under (hidden, beside it)."""
    path = Path(name)
    return str(path.with_name(f".{path.name}.part"))


def clear_parts(workdir: Path, subdirs: tuple[str, ...]) -> None:
    """Create ``subdirs`` of ``workdir`` and delete the temporary files (``part_name``) a
    segment that never ended left in them."""
    for sub in subdirs:
        (Path(workdir) / sub).mkdir(parents=True, exist_ok=True)
        for part in (Path(workdir) / sub).glob(".*.part"):
            part.unlink()


def prune(workdir: Path, records: list[dict]) -> None:
    """Delete the restart files of all but the newest ``RESTARTS_KEPT`` segment records."""
    for old in records[:-RESTARTS_KEPT]:
        (Path(workdir) / old["restart"]).unlink(missing_ok=True)


def publish(workdir: Path, part: str, final: str) -> tuple[int, str]:
    """Flush a finished segment file to disk and rename it onto its final name.

    Returns its size and SHA-256, for the segment's record.
    """
    src = workdir / part
    with open(src, "rb") as fh:
        os.fsync(fh.fileno())
    size, digest = file_digest(src)
    os.replace(src, workdir / final)
    return size, digest
