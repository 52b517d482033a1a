"""One executor interface: serial, local process pool and Dask LocalCluster give one answer."""

import pytest

from comparison.executor import Outcome, make_executor
from comparison.sweep import Store, run_sweep


def cube(p):
    if p["x"] < 0:
        raise ValueError("negative x")
    return {"x": p["x"], "y": p["x"] ** 3}


PARAMS = [{"x": i} for i in range(6)]
EXPECTED = [i**3 for i in range(6)]


def _collect(ex):
    with ex:
        outs = list(ex.run(cube, PARAMS + [{"x": -1}]))
    assert all(isinstance(o, Outcome) for o in outs)
    by_index = {o.index: o for o in outs}
    assert sorted(by_index) == list(range(7))
    assert [by_index[i].value["y"] for i in range(6)] == EXPECTED
    bad = by_index[6]
    assert not bad.ok and bad.error == "ValueError: negative x" and "cube" in bad.traceback
    return outs


def test_serial():
    outs = _collect(make_executor("serial"))
    assert [o.index for o in outs] == list(range(7))  # in order


def test_process_pool():
    _collect(make_executor("pool", workers=2))


def test_dask_local_cluster_sweep(tmp_path):
    pytest.importorskip("distributed")
    # threads in this process: light, but the real distributed scheduler and futures
    ex = make_executor("dask", dask_local=1, processes=False)
    _collect(ex)
    rep = run_sweep(
        cube,
        PARAMS,
        tmp_path / "dask",
        make_executor("dask", dask_local=1, processes=False),
        code="x",
    )
    assert rep.complete and [r["y"] for r in rep.results] == EXPECTED
    # the same sweep through the pool finds everything done
    rep2 = run_sweep(cube, PARAMS, tmp_path / "dask", make_executor("pool", workers=2), code="x")
    assert len(rep2.skipped) == 6 and rep2.ran == []
    assert len(Store(tmp_path / "dask").keys()) == 6


def test_pool_sweep_matches_serial(tmp_path):
    a = run_sweep(cube, PARAMS, tmp_path / "a", make_executor("serial"), code="x")
    b = run_sweep(cube, PARAMS, tmp_path / "b", make_executor("pool", workers=2), code="x")
    assert a.results == b.results and a.keys == b.keys


def test_make_executor_validation():
    assert make_executor().name == "pool"
    assert make_executor(dask_local=2).name == "dask"
    with pytest.raises(ValueError):
        make_executor("cluster")
    with pytest.raises(ValueError):
        make_executor("dask")
    with pytest.raises(ValueError):
        make_executor("pool", workers=0)


def dies(p):
    import os
    import signal

    if p["x"] == 1:
        os.kill(os.getpid(), signal.SIGKILL)  # the worker process dies mid-task
    return p["x"]


def test_pool_survives_a_dead_worker(tmp_path):
    ex = make_executor("pool", workers=1)
    rep = run_sweep(dies, [{"x": 0}, {"x": 1}], tmp_path, ex, code="x")
    assert 1 in rep.failed and "worker lost" in rep.errors[1]
    assert Store(tmp_path).failures()
