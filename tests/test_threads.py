"""BLAS threads are chosen by the software (docs/threads.md).

A run of either solver uses the policy's one thread (or the ``threads`` argument, or
``CROSSCHECK_THREADS``) while it runs and restores the caller's setting afterwards; a bad
override is one line and exit 2 at the CLI; pool workers use one thread each, in a forked
worker (inherited libraries lowered) and in a spawned one (environment set before numpy
loads); and the thread count leaves the results unchanged to round-off.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import scipy.linalg  # noqa: F401 - loads scipy's own OpenBLAS too, so both are checked
from threadpoolctl import threadpool_info, threadpool_limits

import bie_solver
import bie_solver.threads
import fem_reference
import fem_reference.threads
from comparison.adapters import run_fem
from comparison.cli import main
from comparison.executor import WORKER_ENV, init_worker, make_executor

MODULES = (fem_reference.threads, bie_solver.threads)
ERRORS = {
    fem_reference.threads: fem_reference.InputError,
    bie_solver.threads: bie_solver.InputError,
}
needs_two_cores = pytest.mark.skipif(
    fem_reference.threads.max_threads() < 2, reason="needs 2 usable cores to tell 1 from 2"
)


def blas_threads() -> set[int]:
    """Thread counts of every BLAS library loaded in this process."""
    return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}


def probe(_=None) -> tuple[set[int], str | None]:
    """What a worker sees: its BLAS thread counts and the solvers' override variable."""
    return blas_threads(), os.environ.get("CROSSCHECK_THREADS")


@pytest.fixture(autouse=True)
def _no_override(monkeypatch):
    monkeypatch.delenv("CROSSCHECK_THREADS", raising=False)


# ------------------------------------------------------------------ policy and override
@pytest.mark.parametrize("mod", MODULES)
def test_resolve_policy_argument_environment(mod, monkeypatch):
    assert mod.resolve() == mod.DEFAULT_THREADS == 1
    monkeypatch.setenv("CROSSCHECK_THREADS", "0")
    assert mod.resolve() == 0
    assert mod.resolve(1) == 1  # the argument wins over the environment
    monkeypatch.setenv("CROSSCHECK_THREADS", " ")
    assert mod.resolve() == 1  # empty: the policy


@pytest.mark.parametrize("mod", MODULES)
@pytest.mark.parametrize("bad", [-1, 10_000, 1.5, "2", True, None])
def test_bad_override_names_field_and_range(mod, bad, monkeypatch):
    hi = mod.max_threads()
    if bad is None:  # a bad environment value
        monkeypatch.setenv("CROSSCHECK_THREADS", "two")
        field = "CROSSCHECK_THREADS (environment)"
    else:
        field = "threads"
    with pytest.raises(ERRORS[mod]) as err:
        mod.resolve(bad)
    msg = str(err.value)
    assert msg.startswith(f"{field} must be an integer in 0..{hi}") and "\n" not in msg


# ------------------------------------------------------------------ inside a run
def _fem(**kw):
    seen: list[set[int]] = []
    run = run_fem(
        0.3,
        a0=5.0,
        level=0,
        temperature_radii=[0.0],
        progress=lambda *_: seen.append(blas_threads()),
        **kw,
    )
    return run, seen


@pytest.fixture(scope="module")
def fem_runs():
    """Level-0 FE runs with a caller at 2 threads: default, threads=2, threads=0."""
    if fem_reference.threads.max_threads() < 2:
        pytest.skip("needs 2 usable cores")
    out = {}
    with threadpool_limits(limits=2, user_api="blas"):
        for name, kw in (("default", {}), ("two", {"threads": 2}), ("off", {"threads": 0})):
            run, seen = _fem(**kw)
            out[name] = (run, seen, blas_threads())
    return out


@needs_two_cores
def test_fem_run_applies_the_policy_and_restores(fem_runs):
    for name, inside in (("default", {1}), ("two", {2}), ("off", {2})):
        run, seen, after = fem_runs[name]
        assert seen and all(s == inside for s in seen), (name, seen)
        assert after == {2}, name  # the caller's setting is back
    assert [fem_runs[n][0].data["stats"]["blas_threads"] for n in ("default", "two", "off")] == [
        1,
        2,
        0,
    ]


@needs_two_cores
def test_fem_results_do_not_depend_on_threads(fem_runs):
    ref = fem_runs["default"][0].data
    for name in ("two", "off"):
        d = fem_runs[name][0].data
        for key in ("a", "delta0", "T_center"):
            np.testing.assert_allclose(d[key], ref[key], rtol=1e-10, atol=0, err_msg=key)


@needs_two_cores
def test_bie_run_applies_the_policy_and_override(monkeypatch):
    out = {}
    with threadpool_limits(limits=2, user_api="blas"):
        for name, kw, env in (
            ("default", {}, None),
            ("env", {}, "2"),
            ("arg", {"threads": 1}, "2"),
        ):
            if env is not None:
                monkeypatch.setenv("CROSSCHECK_THREADS", env)
            seen: list[set[int]] = []
            res = bie_solver.solve(
                5.0,
                0.3,
                temperature_radii=(0.0,),
                progress=lambda *_: seen.append(blas_threads()),
                **kw,
            )
            out[name] = (res, seen)
            assert blas_threads() == {2}, name
    assert all(s == {1} for s in out["default"][1]) and out["default"][1]
    assert all(s == {2} for s in out["env"][1]) and out["env"][1]
    assert all(s == {1} for s in out["arg"][1])  # the argument wins over the environment
    ref = out["default"][0]
    for name in ("env", "arg"):
        np.testing.assert_allclose(out[name][0].a, ref.a, rtol=1e-10, atol=0)
        np.testing.assert_allclose(
            out[name][0].temperature[0.0], ref.temperature[0.0], rtol=1e-10, atol=0
        )


# ------------------------------------------------------------------ workers
@needs_two_cores
def test_pool_workers_use_one_thread(monkeypatch):
    monkeypatch.setenv("CROSSCHECK_THREADS", "2")  # a user's setting for single runs
    with threadpool_limits(limits=2, user_api="blas"):  # what a forked worker inherits
        with make_executor("pool", workers=2) as ex:
            outs = list(ex.run(probe, range(4)))
        assert blas_threads() == {2}  # the caller is left alone
    assert all(o.ok for o in outs)
    assert all(o.value == ({1}, "1") for o in outs), [o.value for o in outs]


@needs_two_cores
def test_spawned_worker_sets_the_environment_before_numpy(monkeypatch):
    # without OPENBLAS_NUM_THREADS inherited, numpy in a spawned worker would start with
    # one thread per core; init_worker must set it before the task module imports numpy
    for name in WORKER_ENV:
        monkeypatch.delenv(name, raising=False)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx, initializer=init_worker) as pool:
        threads, env = pool.submit(probe).result(timeout=120)
    assert threads == {1} and env == "1"


# ------------------------------------------------------------------ CLI
@pytest.mark.parametrize("command", ["fem", "bie"])
def test_cli_bad_threads_option_is_one_line_exit_2(command, capsys):
    hi = fem_reference.threads.max_threads()
    with pytest.raises(SystemExit) as ex:
        main([command, "--t-end", "0.1", "--threads", str(hi + 1)])
    assert ex.value.code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--threads" in err and f"[0, {hi}]" in err


@pytest.mark.parametrize("command", ["fem", "bie"])
def test_cli_bad_environment_is_one_line_exit_2(command, capsys, monkeypatch):
    monkeypatch.setenv("CROSSCHECK_THREADS", "-3")
    extra = ["--level", "0"] if command == "fem" else ["--dt", "0.05"]
    assert main([command, "--t-end", "0.1", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert err.startswith(f"crosscheck {command}: error: CROSSCHECK_THREADS (environment)")
    assert f"0..{fem_reference.threads.max_threads()}" in err
