"""File input and output: atomic writers, and readers that name a damaged file.

Every writer creates a temporary file in the destination folder and renames it
onto the final name only after the content is complete and flushed, so a crash
never leaves a truncated file that looks complete. The temporary file is
created with mode 0666 less the umask, like any file a program creates, so the
results are as readable as the user's umask (or the folder's default ACL) says.

The readers here (and those of ``snapshots`` and ``section``) turn content they
cannot read (a truncated HDF5 file, JSON that does not parse) into a
:class:`DamagedFileError` naming the file; ``check_file`` tests a file of any
kind a job reads (HDF5, JSON, YAML, TSV, STL) without using its content.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import re
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


class DamagedFileError(ValueError):
    """A file exists but does not read as what it should be (truncated, corrupt)."""

    def __init__(self, path: str | os.PathLike[str], problem: str):
        self.path = Path(path)
        self.problem = " ".join(str(problem).split())  # one line, whatever the library said
        super().__init__(f"{self.path}: {self.problem}")

    def __reduce__(self) -> tuple:
        return type(self), (self.path, self.problem)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp_path = _new_file(final)
    try:
        yield tmp_path
        with open(tmp_path, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, final)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def _new_file(final: Path) -> Path:
    """Create an empty, new temporary file beside ``final``, mode 0666 less the umask.

    (``tempfile.mkstemp`` would make it 0600 whatever the umask; the writers open
    the file in place, so its mode carries over to the final name.)
    """
    while True:
        tmp = final.parent / f".{final.name}.{secrets.token_hex(4)}.part"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return tmp
        except FileExistsError:
            continue


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented JSON, atomically (numpy scalars and arrays allowed)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, default=_json_default, allow_nan=True) + "\n")


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file (DamagedFileError if it does not parse)."""
    try:
        return json.loads(Path(path).read_text())
    except ValueError as err:  # JSONDecodeError, UnicodeDecodeError
        raise DamagedFileError(path, f"not valid JSON ({err})") from err


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


@contextlib.contextmanager
def open_hdf5(path: str | os.PathLike[str]) -> Iterator[Any]:
    """Open an HDF5 file for reading (an ``h5py.File``).

    A file HDF5 cannot open, or data it cannot read inside the block (a chunk
    that does not decompress), raises DamagedFileError; a missing file stays
    FileNotFoundError.
    """
    import h5py

    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise
    except OSError as err:
        raise DamagedFileError(path, f"not a readable HDF5 file ({err})") from err
    with f:
        try:
            yield f
        except OSError as err:
            raise DamagedFileError(path, f"unreadable HDF5 data ({err})") from err


def check_file(path: str | os.PathLike[str], deep: bool = False) -> None:
    """Raise DamagedFileError unless ``path`` reads as its kind (chosen by suffix).

    HDF5: opens and every object's metadata reads (with ``deep``, every dataset's
    data too); JSON and YAML: parse; TSV: a header and rows of its width, ending
    in a newline; ASCII STL: whole facets from ``solid`` to ``endsolid``. Files
    of other kinds are not checked.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".h5", ".hdf5"):
        _check_hdf5(path, deep)
    elif suffix == ".json":
        read_json(path)
    elif suffix in _TEXT_CHECKS:
        try:
            text = path.read_text()
        except UnicodeDecodeError as err:
            raise DamagedFileError(path, f"not a text file ({err})") from err
        _TEXT_CHECKS[suffix](path, text)


def _check_hdf5(path: Path, deep: bool) -> None:
    import h5py

    def visit(name: str, obj: Any) -> None:
        dict(obj.attrs)
        if deep and isinstance(obj, h5py.Dataset):
            try:
                obj[()]
            except OSError as err:
                raise DamagedFileError(path, f"unreadable data in /{name} ({err})") from err

    with open_hdf5(path) as f:
        try:
            dict(f.attrs)
            f.visititems(visit)
        except DamagedFileError:
            raise
        except (RuntimeError, KeyError, ValueError) as err:  # h5py's other words for "corrupt"
            raise DamagedFileError(path, f"unreadable HDF5 object ({err})") from err


def _check_yaml(path: Path, text: str) -> None:
    import yaml

    try:
        yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise DamagedFileError(path, f"not valid YAML ({err})") from err


def _check_tsv(path: Path, text: str) -> None:
    if not text.strip():
        raise DamagedFileError(path, "empty table")
    if not text.endswith("\n"):
        raise DamagedFileError(path, "the last row is cut off (no final newline)")
    rows = list(csv.reader(text.splitlines(), delimiter="\t"))
    width = len(rows[0])
    for number, row in enumerate(rows[1:], start=2):
        if row and len(row) != width:
            raise DamagedFileError(path, f"row {number} has {len(row)} fields, the header {width}")


_FACET = re.compile(r"^\s*facet\s", re.MULTILINE)
_END_FACET = re.compile(r"^\s*endfacet\s*$", re.MULTILINE)


def _check_stl(path: Path, text: str) -> None:
    # a cut-off file, not every line: LIGGGHTS names a garbled facet itself
    lines = text.strip().splitlines()
    if not lines or not lines[0].startswith("solid"):
        raise DamagedFileError(path, "not an ASCII STL (no 'solid' line)")
    if not lines[-1].strip().startswith("endsolid"):
        raise DamagedFileError(path, "ASCII STL cut off before 'endsolid'")
    facets, ends = len(_FACET.findall(text)), len(_END_FACET.findall(text))
    if facets == 0 or ends != facets:
        raise DamagedFileError(path, f"ASCII STL with {facets} facets and {ends} facet ends")


_TEXT_CHECKS = {".yaml": _check_yaml, ".yml": _check_yaml, ".tsv": _check_tsv, ".stl": _check_stl}
