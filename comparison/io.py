"""Files the harness writes: one atomic write, one numpy-to-JSON conversion, and the checks
of output paths that run before any solve.

* :func:`atomic_write` writes through a temporary file in the target's own folder (so that
  :func:`os.replace` is a rename inside one file system, atomic on POSIX and Windows) and
  creates it with mode ``0o666``, which the kernel reduces by the user's umask: a reader
  who may read the rest of an output folder may read ``results.json`` too
  (:func:`tempfile.mkstemp` would create it ``0o600``). A writer killed mid-way leaves at
  most a ``.<name>.<hex>.tmp`` file, which :func:`clean_temporaries` removes.
* :func:`jsonable` turns numpy arrays and scalars, tuples and non-string keys into JSON
  values; :func:`write_json` is the two together.
* :func:`check_output_file` and :func:`check_output_dir` reject a path that cannot be
  written (an existing directory where a file is asked for, a regular file on the way, a
  folder the user may not write) with one line naming the option, before anything runs.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
from pathlib import Path
from typing import Any

import numpy as np

from comparison.errors import SceneError

__all__ = [
    "TEMP_SUFFIX",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "clean_temporaries",
    "jsonable",
    "write_json",
]

#: suffix of the temporary files of :func:`atomic_write` (``.<name>.<16 hex>.tmp``)
TEMP_SUFFIX = ".tmp"


def atomic_write(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically: readers see the old file or the new one.

    Parameters
    ----------
    path : path
        Target file; its folder must exist.
    data : str or bytes
        The whole content (str is encoded as UTF-8).

    Returns
    -------
    Path
        ``path``; its mode is ``0o666`` reduced by the umask, as for ``open(path, "w")``.
    """
    path = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    tmp = path.parent / f".{path.name}.{secrets.token_hex(8)}{TEMP_SUFFIX}"
    # O_EXCL: never write into a file someone else created under the same name
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())  # the rename must not overtake the data after a crash
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def clean_temporaries(folder: str | os.PathLike) -> int:
    """Remove what a killed :func:`atomic_write` left in ``folder``; returns the count."""
    removed = 0
    for tmp in Path(folder).glob(f".*{TEMP_SUFFIX}"):
        with contextlib.suppress(OSError):
            tmp.unlink()
            removed += 1
    return removed


def jsonable(obj: Any, *, nonfinite: str = "keep") -> Any:
    """``obj`` with numpy arrays/scalars as Python values, tuples as lists, keys as str.

    Parameters
    ----------
    obj : any
        Dicts, lists, tuples, numpy arrays and scalars, numbers, strings, None; anything
        else is returned as it is (``json`` then names it if it cannot be written).
    nonfinite : {"keep", "text"}
        ``"keep"``: NaN and infinities stay floats (``json`` writes ``NaN``/``Infinity``,
        which Python reads back); ``"text"``: their repr (``"nan"``, ``"inf"``,
        ``"-inf"``), for readers that accept strict JSON only.

    Returns
    -------
    any
        A value ``json.dumps`` accepts (``allow_nan=False`` too with ``"text"``).
    """
    if nonfinite not in ("keep", "text"):
        raise ValueError(f"nonfinite must be 'keep' or 'text', got {nonfinite!r}")
    return _convert(obj, nonfinite == "text")


def _convert(obj: Any, as_text: bool) -> Any:
    if isinstance(obj, dict):
        return {str(k): _convert(v, as_text) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_convert(v, as_text) for v in obj]
    if isinstance(obj, (np.ndarray, np.generic)):
        return _convert(obj.tolist(), as_text)
    if as_text and isinstance(obj, float) and not math.isfinite(obj):
        return repr(obj)
    return obj


def write_json(
    path: str | os.PathLike, obj: Any, *, indent: int | None = 1, nonfinite: str = "keep"
) -> Path:
    """:func:`jsonable` ``obj`` and :func:`atomic_write` it; serialised before the file
    is touched, so a value JSON cannot hold leaves an existing file as it was."""
    text = json.dumps(
        jsonable(obj, nonfinite=nonfinite), indent=indent, allow_nan=nonfinite == "keep"
    )
    return atomic_write(path, text)


# ------------------------------------------------------------------- output path checks
def check_output_file(path: str | os.PathLike, option: str) -> Path:
    """A file path the command may write (its folders are created later), else SceneError.

    Parameters
    ----------
    path : path
        Where the command will write a file.
    option : str
        The option that gave it (``"--json"``), named in the message.

    Raises
    ------
    SceneError
        ``path`` is an existing directory, a component on the way is not a directory, or
        the folder that would receive it is not writable.
    """
    path = Path(path)
    if path.is_dir():
        raise SceneError(f"{option}: {path} is a directory; give a file name")
    if path.exists() and not path.is_file():
        raise SceneError(f"{option}: {path} exists and is not a regular file")
    _check_parents(path.parent, option)
    return path


def check_output_dir(path: str | os.PathLike, option: str) -> Path:
    """A folder the command may create or write into, else SceneError (see
    :func:`check_output_file`; here an existing non-directory is the error)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise SceneError(f"{option}: {path} exists and is not a directory")
    _check_parents(path, option)
    return path


def _check_parents(folder: Path, option: str) -> None:
    """The nearest existing folder of ``folder`` (itself or an ancestor) must be a
    directory the user can create files in."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        if existing.is_symlink():  # a dangling link: mkdir would fail on it
            raise SceneError(f"{option}: {existing} is a broken symbolic link")
        existing = existing.parent
    if not existing.is_dir():
        raise SceneError(f"{option}: {existing} exists and is not a directory")
    if not _can_create_in(existing):
        raise SceneError(
            f"{option}: cannot write into {existing} (permission denied or read-only file system)"
        )


def _can_create_in(folder: Path) -> bool:
    # os.access says yes to root on any folder that is not on a read-only mount, and
    # knows nothing of ACLs: create (and remove) a file to know
    probe = folder / f".crosscheck-probe.{secrets.token_hex(8)}{TEMP_SUFFIX}"
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except OSError:
        return False
    with contextlib.suppress(OSError):
        os.unlink(probe)
    return True
