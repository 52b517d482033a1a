"""`crosscheck run A B ...` runs scenes in parallel through the executor interface."""

import json

from comparison.cli import main

SCENE = """
[scene]
name = "{name}"
description = "parallel run test"
[physics]
a0 = {a0}
[time]
t_end = 0.2
[solvers]
bie = {{ method = "fast", dt = 0.05, rings = 8 }}
hertz_shape = false
[outputs]
radius = true
pressure_times = []
temperature_radii = []
vtk = false
report = false
"""


def _scenes(tmp_path):
    paths = []
    for name, a0 in (("par-a", 3.0), ("par-b", 5.0)):
        p = tmp_path / f"{name}.toml"
        p.write_text(SCENE.format(name=name, a0=a0))
        paths.append(str(p))
    return paths


def _radius(out, name):
    res = json.loads((out / name / "results.json").read_text())
    return res["series"]["bie"]["a"]


def test_pool_equals_serial(tmp_path, capsys):
    paths = _scenes(tmp_path)
    assert main(["run", *paths, "--out", str(tmp_path / "pool"), "--jobs", "2", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "par-a" in text and "par-b" in text
    assert main(["run", *paths, "--out", str(tmp_path / "ser"), "--serial", "--quiet"]) == 0
    for name in ("par-a", "par-b"):
        assert _radius(tmp_path / "pool", name) == _radius(tmp_path / "ser", name)
    assert _radius(tmp_path / "pool", "par-a")[0] == 3.0


def test_failed_scene_in_a_parallel_run_is_exit_3(tmp_path, capsys):
    paths = _scenes(tmp_path)
    bad = tmp_path / "par-c.toml"
    # rings = 3 passes validation; the fast scheme then detects interpenetration at
    # t = 0.35 and stops with a SolverError (never a wrong result)
    bad.write_text(
        SCENE.format(name="par-c", a0=5.0)
        .replace("rings = 8", "rings = 3")
        .replace("t_end = 0.2", "t_end = 1.0")
    )
    code = main(["run", *paths, str(bad), "--out", str(tmp_path / "o"), "--jobs", "2", "--quiet"])
    out = capsys.readouterr().out
    assert code == 3
    assert "par-c: FAILED to run: SolverError: fast: interpenetration" in out
    assert not (tmp_path / "o" / "par-c" / "results.json").exists()
    assert (tmp_path / "o" / "par-a" / "results.json").is_file()
    assert (tmp_path / "o" / "par-b" / "results.json").is_file()


def test_dask_local_cluster_runs_scenes(tmp_path, capsys):
    import pytest

    pytest.importorskip("distributed")
    paths = _scenes(tmp_path)
    assert (
        main(["run", *paths, "--out", str(tmp_path / "dask"), "--dask-local", "1", "--quiet"]) == 0
    )
    assert _radius(tmp_path / "dask", "par-b")[0] == 5.0
