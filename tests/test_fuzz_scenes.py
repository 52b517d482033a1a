"""Fuzz the scene files through the CLI (issue 6, "Bad input").

Every shipped scene is parsed, corrupted in one place (wrong type, unknown key, missing
section or key, NaN/inf, negative, huge value) and written back; ``crosscheck run FILE``
must then exit with status 2 and exactly one line on stderr that names the file and the
key, with no traceback and no ``results.json``.  Every corruption is invalid by the
documented ranges of the scene format, so a corrupted scene must never reach a solver:
``run_scene`` is replaced by a tripwire that fails the test if it is called.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
import tempfile
import tomllib
from importlib import resources
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from comparison.cli import main

SCENE_FILES = sorted(
    e.name for e in resources.files("comparison.scenes").iterdir() if e.name.endswith(".toml")
)
SCENES = {
    n: tomllib.loads((resources.files("comparison.scenes") / n).read_text("utf-8"))
    for n in SCENE_FILES
}
UNKNOWN = "zzz_unknown_key"


def _si_scene() -> dict:
    """bie-only with the physics given in SI units ([material] + [loading], a0 = 5)."""
    from comparison.mapping import parameters_for_a0

    doc = json.loads(json.dumps(SCENES["bie-only.toml"]))
    del doc["physics"]
    si = parameters_for_a0(5.0)
    mat = ("E", "nu", "alpha", "conductivity", "diffusivity")
    doc = {
        "scene": {**doc["scene"], "name": "si-bie-only"},
        "material": {k: si[k] for k in mat},
        "loading": {k: si[k] for k in ("friction", "speed", "load", "radius")},
        **{k: v for k, v in doc.items() if k != "scene"},
    }
    return doc


SCENES["si-bie-only.toml"] = _si_scene()
SCENE_FILES.append("si-bie-only.toml")


# ------------------------------------------------------------------ a minimal TOML writer
def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dumps(doc: dict) -> str:
    """TOML text of ``doc`` (top-level scalars first, then one table per section)."""
    lines = [f"{k} = {_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for sec, tab in doc.items():
        if isinstance(tab, dict):
            lines.append(f"[{sec}]")
            lines += [f"{k} = {_value(v)}" for k, v in tab.items()]
    return "\n".join(lines) + "\n"


def test_writer_round_trips_every_shipped_scene():
    for name, doc in SCENES.items():
        assert tomllib.loads(dumps(doc)) == doc, name


# ------------------------------------------------------------------------ the corruptions
def leaves(doc: dict):
    """(path, label, value) of every scalar or array value; label as the loader names it."""
    out = []
    for sec, tab in doc.items():
        if not isinstance(tab, dict):
            continue
        for k, v in tab.items():
            if isinstance(v, dict):
                for k2, v2 in v.items():
                    out.append(((sec, k, k2), f"[{sec}.{k}].{k2}", v2))
            else:
                out.append(((sec, k), f"[{sec}].{k}", v))
    return out


def _set(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _wrong_types(v):
    """Values of another TOML type than ``v`` (an int where an integer is asked is kept out)."""
    if isinstance(v, bool):
        return [1, "yes", [True]]
    if isinstance(v, int):
        return [float(v) + 0.5, str(v), True, [v]]
    if isinstance(v, float):
        return [str(v), True, [v], {"x": v}]
    if isinstance(v, str):
        return [3, True, [v]]
    if isinstance(v, list):
        return [1.0, "0.5", {"x": 1.0}]
    raise TypeError(type(v))


def _numeric(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


@st.composite
def corruption(draw):
    """(scene file, corrupted doc, label the error must name)."""
    name = draw(st.sampled_from(SCENE_FILES))
    doc = json.loads(json.dumps(SCENES[name]))  # deep copy
    kind = draw(
        st.sampled_from(
            ["type", "unknown", "missing", "nonfinite", "negative", "huge", "section_type"]
        )
    )
    lv = leaves(doc)
    if kind == "type":
        path, label, v = draw(st.sampled_from(lv))
        _set(doc, path, draw(st.sampled_from(_wrong_types(v))))
    elif kind == "unknown":
        where = draw(
            st.sampled_from(
                ["top"]
                + [s for s in doc]
                + [f"solvers.{k}" for k, v in doc.get("solvers", {}).items() if isinstance(v, dict)]
            )
        )
        if where == "top":
            doc[UNKNOWN] = 1.0
            label = f"[top level].{UNKNOWN}"
        elif where.startswith("solvers."):
            doc["solvers"][where.split(".")[1]][UNKNOWN] = 1.0
            label = f"[{where}].{UNKNOWN}"
        else:
            doc[where][UNKNOWN] = 1.0
            label = f"[{where}].{UNKNOWN}"
    elif kind == "missing":
        phys = (
            ["physics", "physics.a0"]
            if "physics" in doc
            else [
                "material",
                "loading",
                "material.E",
                "material.nu",
                "loading.load",
                "loading.friction",
            ]
        )
        what = draw(st.sampled_from(phys + ["time", "time.t_end", "solvers"]))
        if "." in what:
            sec, key = what.split(".")
            del doc[sec][key]
            label = f"[{sec}].{key}"
        else:
            del doc[what]
            label = {"time": "[time].t_end"}.get(what, f"[{what}]")
    elif kind == "section_type":
        sec = draw(
            st.sampled_from(
                ["physics" if "physics" in doc else "material", "time", "solvers", "outputs"]
            )
        )
        if sec not in doc:
            doc[sec] = {}
        doc[sec] = draw(st.sampled_from([5.0, "x", [1.0]]))
        label = f"[{sec}]"
    else:
        # numeric leaves, and the elements of the number arrays
        num = [(p, lab, v) for p, lab, v in lv if _numeric(v)]
        for p, lab, v in lv:
            if isinstance(v, list):
                num += [(p + (i,), f"{lab}[{i}]", x) for i, x in enumerate(v) if _numeric(x)]
        path, label, v = draw(st.sampled_from(num))
        if kind == "nonfinite":
            new = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
        elif kind == "negative":
            new = -(abs(v) + 1) if isinstance(v, int) else -(abs(v) + 0.5)
        else:
            # above every documented upper bound (the largest is [material].E <= 1e13)
            new = 10**12 if isinstance(v, int) else draw(st.sampled_from([1e300, 1e20]))
        _set(doc, path, new)
    return name, doc, label


def _tripwire(*args, **kwargs):
    raise AssertionError("a corrupted scene reached run_scene (a solver would have run)")


def _run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        mock.patch("comparison.runner.run_scene", _tripwire),
    ):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def _assert_one_line(err: str, *needles: str):
    assert "Traceback" not in err, err
    assert err.endswith("\n") and err.count("\n") == 1, f"not exactly one line: {err!r}"
    for n in needles:
        assert n in err, f"{n!r} not named in {err!r}"


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=corruption())
def test_corrupted_scene_is_one_line_exit_2(case):
    name, doc, label = case
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        path.write_text(dumps(doc), encoding="utf-8")
        out = Path(tmp) / "out"
        rc, _, err = _run_cli(["run", str(path), "--out", str(out)])
        assert rc == 2, (label, err)
        _assert_one_line(err, str(path), label)
        assert not list(Path(tmp).rglob("results.json"))


@pytest.mark.parametrize(
    "text, needle",
    [
        ("[physics]\na0 = 5.0\n[time\nt_end = 1.0\n", "invalid TOML"),  # broken header
        ("[physics]\na0 = 5.0\na0 = 6.0\n", "invalid TOML"),  # duplicate key
        ('[physics]\na0 = "5.0\n', "invalid TOML"),  # open string
        ("", "[physics]"),  # empty file
    ],
)
def test_unparsable_scene_is_one_line_exit_2(tmp_path, text, needle):
    path = tmp_path / "broken.toml"
    path.write_text(text, encoding="utf-8")
    rc, _, err = _run_cli(["run", str(path), "--out", str(tmp_path / "out")])
    assert rc == 2
    _assert_one_line(err, str(path), needle)
    assert not list(tmp_path.rglob("results.json"))


def test_unreadable_scene_files_are_one_line_exit_2(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00\x81 = 1\n")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    for p in (binary, folder, tmp_path / "absent.toml"):
        rc, _, err = _run_cli(["run", str(p), "--out", str(tmp_path / "out")])
        assert rc == 2, (p, err)
        _assert_one_line(err, str(p))
    rc, _, err = _run_cli(["run", "no-such-shipped-scene", "--out", str(tmp_path / "out")])
    assert rc == 2
    _assert_one_line(err, "no-such-shipped-scene")


def test_second_scene_bad_means_nothing_runs(tmp_path):
    """All scenes are validated before the first one runs (no half-done multi-scene run)."""
    bad = tmp_path / "bad.toml"
    doc = json.loads(json.dumps(SCENES["bie-only.toml"]))
    doc["physics"]["a0"] = -1.0
    bad.write_text(dumps(doc), encoding="utf-8")
    rc, _, err = _run_cli(["run", "bie-only", str(bad), "--out", str(tmp_path / "out")])
    assert rc == 2
    _assert_one_line(err, str(bad), "[physics].a0")


def test_subprocess_corrupted_scene_no_traceback(tmp_path):
    doc = json.loads(json.dumps(SCENES["quick.toml"]))
    doc["time"]["t_end"] = math.nan
    path = tmp_path / "nan.toml"
    path.write_text(dumps(doc), encoding="utf-8")
    cp = subprocess.run(
        [sys.executable, "-m", "comparison.cli", "run", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert cp.returncode == 2, cp.stderr
    _assert_one_line(cp.stderr, str(path), "[time].t_end")
    assert not list(tmp_path.rglob("results.json"))


def _run_over_stale_results(tmp_path, doc) -> tuple[int, str]:
    """`crosscheck run` of the bie-only scene ``doc`` into a folder that already holds a
    complete-looking results.json; returns (exit status, stderr)."""
    path = tmp_path / "bie-only.toml"
    path.write_text(dumps(doc), encoding="utf-8")
    out = tmp_path / "out"
    stale = out / "bie-only" / "results.json"
    stale.parent.mkdir(parents=True)
    stale.write_text('{"complete": true}', encoding="utf-8")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(["run", str(path), "--out", str(out), "--quiet"])
    return rc, err.getvalue()


def test_failure_mid_run_leaves_no_results_json(tmp_path, monkeypatch):
    """A solver failure after the output folder exists: exit 3, one line, and the stale
    results.json of an earlier run is gone (nothing that looks complete is left)."""
    import bie_solver

    calls = []

    def failing_solve(*args, **kwargs):
        calls.append(kwargs)
        progress = kwargs.get("progress")
        if callable(progress):
            progress(1, 0.02, 5.0)
        raise bie_solver.SolverError("fast: provoked failure at t = 0.02")

    monkeypatch.setattr(bie_solver, "solve", failing_solve)
    doc = json.loads(json.dumps(SCENES["bie-only.toml"]))
    doc["time"]["t_end"] = 0.1
    doc["outputs"]["pressure_times"] = [0.1]
    rc, err = _run_over_stale_results(tmp_path, doc)
    assert calls, "the BIE solver was not called"
    assert rc == 3
    _assert_one_line(err, "provoked failure")
    assert not list(tmp_path.rglob("results.json"))


def test_real_solver_failure_mid_run_leaves_no_results_json(tmp_path):
    """The real fast scheme with a 4-function basis interpenetrates at t = 0.3 and stops
    with a SolverError: exit 3, one line naming it, no results.json (stale one removed)."""
    doc = json.loads(json.dumps(SCENES["bie-only.toml"]))
    doc["time"]["t_end"] = 1.0
    doc["solvers"]["bie"] = {"method": "fast", "rings": 4, "dt": 0.05}
    doc["outputs"]["pressure_times"] = [1.0]
    rc, err = _run_over_stale_results(tmp_path, doc)
    assert rc == 3, err
    _assert_one_line(err, "interpenetration")
    assert not list(tmp_path.rglob("results.json"))
