"""comparison.io: the atomic write honours the umask and leaves nothing half-written, the
JSON conversion, and the output-path checks that run before any solve."""

from __future__ import annotations

import json
import math
import os
import stat

import numpy as np
import pytest

from comparison.errors import SceneError
from comparison.io import (
    atomic_write,
    check_output_dir,
    check_output_file,
    clean_temporaries,
    jsonable,
    write_json,
)


@pytest.fixture
def umask027():
    old = os.umask(0o027)
    try:
        yield 0o027
    finally:
        os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077, 0o002])
def test_atomic_write_gets_the_mode_open_would_give(tmp_path, mask):
    old = os.umask(mask)
    try:
        atomic_write(tmp_path / "a.txt", "x")
        with open(tmp_path / "b.txt", "w") as fh:
            fh.write("x")
    finally:
        os.umask(old)
    assert mode(tmp_path / "a.txt") == 0o666 & ~mask == mode(tmp_path / "b.txt")


def test_atomic_write_replaces_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "r.json"
    atomic_write(p, "old")
    atomic_write(p, b"new bytes")
    assert p.read_bytes() == b"new bytes"
    assert [f.name for f in tmp_path.iterdir()] == ["r.json"]


def test_write_json_keeps_the_old_file_when_the_value_cannot_be_written(tmp_path):
    p = tmp_path / "x.json"
    write_json(p, {"a": 1})
    with pytest.raises(TypeError):
        write_json(p, {"a": object()})
    assert json.loads(p.read_text()) == {"a": 1}
    assert [f.name for f in tmp_path.iterdir()] == ["x.json"]


def test_a_failed_write_removes_its_temporary(tmp_path, monkeypatch):
    def boom(src, dst):
        raise OSError("disk gone")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk gone"):
        atomic_write(tmp_path / "y.txt", "data")
    assert list(tmp_path.iterdir()) == []


def test_clean_temporaries_removes_what_a_killed_writer_left(tmp_path):
    (tmp_path / ".r.json.0123456789abcdef.tmp").write_text("{trunc")
    (tmp_path / "keep.json").write_text("{}")
    assert clean_temporaries(tmp_path) == 1
    assert [f.name for f in tmp_path.iterdir()] == ["keep.json"]


def test_jsonable_numpy_tuples_keys_and_nonfinite():
    obj = {
        1.5: np.arange(3),
        "s": (np.float64(2.5), np.int64(3), np.bool_(True)),
        "n": [math.nan, np.array([math.inf, 1.0])],
        "none": None,
    }
    out = jsonable(obj)
    assert out == {
        "1.5": [0, 1, 2],
        "s": [2.5, 3, True],
        "n": [out["n"][0], [math.inf, 1.0]],
        "none": None,
    }
    assert math.isnan(out["n"][0]) and type(out["s"][1]) is int and type(out["s"][2]) is bool
    strict = jsonable(obj, nonfinite="text")
    assert strict["n"] == ["nan", ["inf", 1.0]]
    json.dumps(strict, allow_nan=False)  # strict JSON: no NaN literal left
    with pytest.raises(ValueError, match="nonfinite"):
        jsonable(obj, nonfinite="drop")


def test_write_json_keeps_nan_readable_by_python(tmp_path):
    p = write_json(tmp_path / "n.json", {"v": np.array([np.nan, 1.0])})
    v = json.loads(p.read_text())["v"]
    assert math.isnan(v[0]) and v[1] == 1.0


# ------------------------------------------------------------------------ path checks
def test_output_file_checks(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    assert check_output_file(tmp_path / "new" / "deeper" / "o.json", "--json")
    assert check_output_file(f, "--json") == f  # overwriting a file is fine
    with pytest.raises(SceneError, match=r"^--json: .* is a directory"):
        check_output_file(tmp_path, "--json")
    with pytest.raises(SceneError, match=r"^--json: .*file exists and is not a directory"):
        check_output_file(f / "x.json", "--json")
    with pytest.raises(SceneError, match=r"not a directory"):
        check_output_file(f / "a" / "b" / "x.json", "--json")
    assert list(tmp_path.iterdir()) == [f]  # the checks wrote nothing


def test_output_dir_checks(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    assert check_output_dir(tmp_path / "a" / "b", "--out") == tmp_path / "a" / "b"
    assert check_output_dir(tmp_path, "--out") == tmp_path
    for bad in (f, f / "sub", f / "sub" / "deeper"):
        with pytest.raises(SceneError, match=r"^--out: .* exists and is not a directory"):
            check_output_dir(bad, "--out")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    with pytest.raises(SceneError, match="broken symbolic link"):
        check_output_dir(tmp_path / "dangling" / "x", "--vtk")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling", "file"]


@pytest.mark.skipif(
    os.geteuid() == 0,
    reason="root writes into read-only folders; "
    "tests/test_cli_outputs.py checks this as an unprivileged user",
)
def test_unwritable_folder_is_rejected(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(SceneError, match=r"^--json: cannot write into .*ro"):
            check_output_file(ro / "sub" / "o.json", "--json")
        with pytest.raises(SceneError, match="cannot write into"):
            check_output_dir(ro, "--out")
    finally:
        ro.chmod(0o755)
