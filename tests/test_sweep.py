"""Resumable sweeps: keys, atomic records, interrupted sweeps resumed without loss."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

from comparison.executor import SerialExecutor
from comparison.sweep import Store, canonical, code_version, run_key, run_sweep

CALLS: list = []
FAIL: set = set()


def square(p):
    CALLS.append(p["x"])
    if p["x"] in FAIL:
        raise RuntimeError(f"synthetic failure at x={p['x']}")
    return {"y": p["x"] ** 2, "series": [p["x"]] * 3}


def interrupting(p):
    CALLS.append(p["x"])
    if p["x"] in FAIL:
        raise KeyboardInterrupt
    return p["x"] + 100


def test_key_is_canonical_and_sensitive():
    a = run_key("t", {"a0": 5, "dt": 0.1, "opts": (1, 2)}, "v1")
    assert a == run_key("t", {"opts": [1.0, 2.0], "dt": 0.1, "a0": 5.0}, "v1")
    assert a != run_key("t", {"a0": 5, "dt": 0.1, "opts": (1, 2)}, "v2")  # code version
    assert a != run_key("u", {"a0": 5, "dt": 0.1, "opts": (1, 2)}, "v1")  # task
    assert a != run_key("t", {"a0": 5, "dt": 0.1000001, "opts": (1, 2)}, "v1")
    assert canonical({"flag": True}) != canonical({"flag": 1})


def test_code_version_tracks_solver_sources(tmp_path):
    v = code_version()
    assert v == code_version() and "+" in v
    extra = tmp_path / "solver_extra.py"
    extra.write_text("x = 1\n")
    v1 = code_version(extra_files=[extra])
    extra.write_text("x = 2\n")
    assert code_version(extra_files=[extra]) != v1 != v


def test_failed_task_is_recorded_and_resumed(tmp_path):
    CALLS.clear()
    FAIL.clear()
    FAIL.add(2)
    params = [{"x": i} for i in range(5)]
    rep = run_sweep(square, params, tmp_path, code="test")
    assert rep.failed == [2] and "synthetic failure" in rep.errors[2]
    assert sorted(rep.ran) == [0, 1, 3, 4] and not rep.complete
    assert rep.results[3]["y"] == 9 and rep.results[2] is None
    store = Store(tmp_path)
    assert len(store.keys()) == 4 and len(store.failures()) == 1
    # the failure is fixed; a rerun computes only the missing run and loses nothing
    FAIL.clear()
    CALLS.clear()
    rep2 = run_sweep(square, params, tmp_path, code="test")
    assert CALLS == [2]
    assert rep2.complete and sorted(rep2.skipped) == [0, 1, 3, 4] and rep2.ran == [2]
    assert [r["y"] for r in rep2.results] == [0, 1, 4, 9, 16]
    assert store.failures() == []
    # a third run does nothing at all
    CALLS.clear()
    rep3 = run_sweep(square, params, tmp_path, code="test")
    assert CALLS == [] and len(rep3.skipped) == 5
    # a new code version is a new set of runs
    rep4 = run_sweep(square, params, tmp_path, code="test-2")
    assert sorted(CALLS) == list(range(5)) and len(rep4.ran) == 5


def test_keyboard_interrupt_keeps_finished_runs(tmp_path):
    CALLS.clear()
    FAIL.clear()
    FAIL.add(3)
    params = [{"x": i} for i in range(6)]
    with pytest.raises(KeyboardInterrupt):
        run_sweep(interrupting, params, tmp_path, SerialExecutor(), code="c")
    assert CALLS == [0, 1, 2, 3]
    assert len(Store(tmp_path).keys()) == 3
    FAIL.clear()
    CALLS.clear()
    rep = run_sweep(interrupting, params, tmp_path, SerialExecutor(), code="c")
    assert CALLS == [3, 4, 5] and rep.results == [100, 101, 102, 103, 104, 105]


def test_duplicate_specs_run_once(tmp_path):
    CALLS.clear()
    FAIL.clear()
    rep = run_sweep(square, [{"x": 7}, {"x": 7.0}, {"x": 8}], tmp_path, code="c")
    assert sorted(CALLS) == [7, 8] and rep.results[1]["y"] == 49


def test_records_are_complete_json_and_temporaries_are_ignored(tmp_path):
    store = Store(tmp_path)
    (store.runs / ".tmp-deadbeef.json").write_text('{"key": "trunc')  # killed, old name
    (store.runs / ".k.json.0123456789abcdef.tmp").write_text('{"ke')  # killed, io's name
    key = run_key("t", {"x": 1}, "c")
    (store.runs / f"{key}.json").write_text('{"key": "' + key + '", "resu')  # corrupt
    CALLS.clear()
    FAIL.clear()
    rep = run_sweep(square, [{"x": 1}], tmp_path, code="c", task="t")
    assert rep.ran == [0] and CALLS == [1]  # the corrupt record was rerun
    rec = json.loads((store.runs / f"{key}.json").read_text())
    assert rec["result"]["y"] == 1 and rec["code"] == "c" and rec["params"] == {"x": 1.0}
    assert [p.name for p in store.runs.iterdir()] == [f"{key}.json"]  # cleaned on opening


DRIVER = """
import os, signal, sys
sys.path.insert(0, {here!r})
from comparison.executor import SerialExecutor
from comparison.sweep import run_sweep

LOG = {log!r}
KILL_AT = int(os.environ.get("KILL_AT", "-1"))


def task(p):
    with open(LOG, "a") as fh:
        fh.write(f"{{p['x']}}\\n")
    if p["x"] == KILL_AT:
        os.kill(os.getpid(), signal.SIGKILL)     # the whole sweep dies, no cleanup
    return {{"x": p["x"], "y": 3 * p["x"]}}


if __name__ == "__main__":
    rep = run_sweep(task, [{{"x": i}} for i in range(6)], sys.argv[1], SerialExecutor(),
                    code="kill-test", task="driver:task")
    print(rep.summary())
"""


def test_killed_sweep_resumes_without_loss(tmp_path):
    log = tmp_path / "calls.log"
    script = tmp_path / "driver.py"
    script.write_text(textwrap.dedent(DRIVER.format(here=os.getcwd(), log=str(log))))
    store_dir = tmp_path / "store"
    env = dict(os.environ, KILL_AT="3")
    p1 = subprocess.run(
        [sys.executable, str(script), str(store_dir)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p1.returncode == -9, p1.stderr
    assert log.read_text().split() == ["0", "1", "2", "3"]
    assert len(Store(store_dir).keys()) == 3  # exactly the runs that finished
    env["KILL_AT"] = "-1"
    p2 = subprocess.run(
        [sys.executable, str(script), str(store_dir)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p2.returncode == 0, p2.stderr
    assert "3 already done, 3 run now, 0 failed" in p2.stdout
    assert log.read_text().split() == ["0", "1", "2", "3", "3", "4", "5"]
    recs = [json.loads(p.read_text()) for p in Store(store_dir).runs.glob("*.json")]
    assert sorted(r["result"]["y"] for r in recs) == [0, 3, 6, 9, 12, 15]


def test_store_lists_code_versions_newest_first(tmp_path):
    run_sweep(square, [{"x": 1}], tmp_path, code="old")
    import time

    time.sleep(1.1)  # "finished" has one-second resolution
    run_sweep(square, [{"x": 2}], tmp_path, code="new")
    assert Store(tmp_path).code_versions() == ["new", "old"]
