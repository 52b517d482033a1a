"""Stress: the fast scheme follows the contact region through every topology change.

The grid of the contact-region issue is a0 from 0.3 to 50 (20 values) times dt from 0.005
to 0.1 and the default (7 values), t_end = 15, which benchmarks/bie_topology_sweep.py runs
and prints: 36 min on 2 cores (all 140 runs took 4 347 s of run time, measured
2026-12-18; a dt = 0.005 run is 3000 steps: a0 = 40 took 385 s, a0 = 30 306 s).  CI runs the subset
below (every topology, the default step and its neighbours, about 10 minutes).  Criteria
(the same as benchmarks/bie_topology_sweep.py prints):
no SolverError; p >= 0 (to 1e-6 of the Hertz scale) and gap >= 0 (to twice the
contact equation's residual between collocation points, the noise level of the gap) at
every level; load equilibrium to 1e-10; the same event sequence for neighbouring step
sizes, each event time within two steps.  And a(t) converges at second order in dt
through the events (a0 = 15 and 20).
"""

from __future__ import annotations

import importlib.util
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import bie_solver
from comparison.executor import init_worker

_SPEC = importlib.util.spec_from_file_location(
    "bie_topology_sweep", Path(__file__).parents[1] / "benchmarks" / "bie_topology_sweep.py"
)
sweep = importlib.util.module_from_spec(_SPEC)
# registered before it runs, so the process pool can pickle its functions by name
sys.modules[_SPEC.name] = sweep
_SPEC.loader.exec_module(sweep)


#: the CI subset: disks (0.3-7), the annulus window (10-13), disk + ring and annulus (15),
#: two annuli (20); the default step with neighbours on both sides and the coarsest
CI_A0S = (0.3, 1, 3, 7, 10, 11, 12, 13, 15, 20)
CI_DTS = (None, 0.01, 0.03, 0.1)


@pytest.fixture(scope="module")
def grid_results():
    return sweep.sweep(CI_A0S, CI_DTS, jobs=min(2, os.cpu_count() or 1))


@pytest.mark.slow
def test_no_solver_error_and_admissible_levels(grid_results):
    failed = [(r["a0"], r["dt"], r["error"]) for r in grid_results if not r["ok"]]
    assert not failed, failed
    for r in grid_results:
        where = (r["a0"], r["dt"])
        assert r["min_pressure_ok"] and r["min_gap_ok"], where
        assert r["equilibrium_error"] <= 1e-10, where
        assert r["unresolved_levels"] <= 3, where  # a few steps after a separation


@pytest.mark.slow
def test_event_times_agree_between_neighbouring_steps(grid_results):
    bad = []
    for a0 in CI_A0S:
        runs = [r for r in grid_results if r["a0"] == a0]
        bad += [p for p in sweep.compare_events(runs) if not p["ok"]]
    assert not bad, bad


def _observed_order(a0: float, t_end: float) -> tuple[float, float]:
    """Order of a(t) from dt = 0.04, 0.02, 0.01: max relative difference of successive
    runs on the coarse levels, and the same away from a jump of a (the outer interval
    vanishing moves a to the next interval's edge; a level next to the jump measures
    where each run put the event, not the error of a)."""
    dts = (0.04, 0.02, 0.01)
    with ProcessPoolExecutor(2, initializer=init_worker) as pool:
        res = list(pool.map(_run, [a0] * 3, [t_end] * 3, dts))
    errs, errs_away = [], []
    for c, f in zip(res[:-1], res[1:]):
        d = np.abs(c.a - f.a[::2]) / c.a
        jump = np.zeros(c.t.size, bool)
        for e in c.stats["events"] + f.stats["events"]:
            if e[1] == "interval-vanishes":
                jump |= np.abs(c.t - e[0]) <= 2 * c.stats["dt"] + 1e-12
        errs.append(d.max())
        errs_away.append(d[~jump].max())
    return float(np.log2(errs[0] / errs[1])), float(np.log2(errs_away[0] / errs_away[1]))


def _run(a0, t_end, dt):
    return bie_solver.solve(a0, t_end, dt=dt)  # one BLAS thread (docs/threads.md)


@pytest.mark.slow
@pytest.mark.parametrize("a0", [15.0, 20.0])
def test_second_order_in_dt_through_the_events(a0):
    """Measured: a0 = 20: 2.42 (max), 2.03 away from the outer interval vanishing."""
    p_max, p_away = _observed_order(a0, 12.0)
    assert 1.7 <= p_away <= 2.6, (p_max, p_away)


@pytest.fixture(scope="module")
def a0_12_fine():
    return bie_solver.solve(a0=12.0, t_end=4.8, dt=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("dt", [0.02, 0.03])
def test_separation_and_vanishing_in_one_step(dt, a0_12_fine):
    """a0 = 12: near t = 4.44 a ring separates next to the axis and the small disk it
    leaves inside vanishes 0.027 later (at dt = 0.01 both are resolved).  At dt = 0.03 both
    fall in one step: the disk-plus-ring start has no root at the end of the step.  At
    dt = 0.02 the disk lives one level, and the next step's disk-plus-ring root is spurious
    (the hole closes to 0.01 and the disk grows threefold), so the widened hole falls back
    to it.  Either way the step must solve the net topology, the annulus, and record the
    centre opening inside the step, where the fine run puts it."""
    res = bie_solver.solve(a0=12.0, t_end=4.8, dt=dt)
    opens = [e[0] for e in res.stats["events"] if e[1] == "centre-opens"]
    assert len(opens) == 1, res.stats["events"]
    assert res.regions[-1][0][0] > 0  # an annulus at t = 4.8
    assert res.stats["equilibrium_error"] <= 1e-10
    fine = [e[0] for e in a0_12_fine.stats["events"] if e[1] == "centre-opens"]
    assert len(fine) == 1 and abs(fine[0] - opens[0]) <= 2 * dt, (a0_12_fine.stats["events"], opens)


@pytest.mark.parametrize("dt", [None, 0.01])
def test_inner_disk_left_by_a_separation_vanishes_in_the_next_step(dt):
    """a0 = 11.86 (a bisection probe of the regime map, between the grid's 11 and 12): a
    ring separates at r ~ 0.87, t = 4.383, and the disk it leaves inside vanishes in the
    next step.  The disk-plus-ring start of that step (inner edge predicted at 0.39) meets
    a pressure violation in the disk, and the widened start does not converge: the step
    must take the young disk to vanish (``tr.newborn_interval`` with ``YOUNG_LEVELS``)
    instead of failing, as it did at the default step and at 0.01.  At dt = 0.005
    (3000 steps, not run here) the disk vanishes at t = 4.3985."""
    res = bie_solver.solve(a0=11.86, t_end=4.6, dt=dt)
    ev = res.stats["events"]
    assert [e[1] for e in ev] == ["ring-separates", "centre-opens", "interval-vanishes"], ev
    assert 4.375 <= ev[0][0] <= 4.39 and 4.385 <= ev[1][0] <= 4.405, ev
    assert res.regions[-1][0][0] > 0  # an annulus at t = 4.6
    assert res.stats["equilibrium_error"] <= 1e-10


@pytest.mark.slow
def test_centre_opening_wider_than_its_asymptotic_start():
    """a0 = 20, dt = 0.005, rings = 28 (a reference run of the FE comparison): the centre
    of a disk with a ring outside opens at t = 7.5287 in a pressure so flat (-1e-5 over
    r < 0.03) that the hole is 0.134 one step later, 4.0 times its start from the penny
    asymptotics.  The edge search from that start did not converge and the step raised;
    it must restart from the widened hole (``fast_events.wider_starts``).  Neighbours:
    dt = 0.005 with the default 20 rings opens at 7.5287, dt = 0.01 with 28 at 7.5284."""
    res = bie_solver.solve(a0=20.0, t_end=7.6, dt=0.005, rings=28)
    ev = [(e[0], e[1]) for e in res.stats["events"]]
    assert [k for _, k in ev] == ["ring-separates", "centre-opens"], ev
    assert ev[1][0] == pytest.approx(7.5287, abs=5e-4), ev
    after = int(np.searchsorted(res.t, ev[1][0]))  # the first level with the hole
    assert 0.1 < res.regions[after][0][0] < 0.2 and len(res.regions[after]) == 2
    assert all(len(reg) == 2 and reg[0][0] > 0 for reg in res.regions[after:])
    assert res.stats["equilibrium_error"] <= 1e-10


@pytest.mark.slow
def test_closing_hole_at_a0_50_needs_and_gets_a_larger_basis():
    """a0 = 50, dt = 0.05: at t = 13.55 a hole of width 0.13 between a disk of radius 23.4
    and a ring out to 25.4 is closing.  With 40 functions each topology violates the other's
    contact conditions by 1.2e-3 and 2.6e-3 of the pressure scale (the step cycles); the
    default run solves that step again with 48 and the hole merges at the next step.  The
    same run with rings=40 given explicitly keeps its basis and fails there."""
    res = bie_solver.solve(a0=50.0, t_end=13.7, dt=0.05)
    assert res.stats["ring_increases"] == [[pytest.approx(13.55), 48]], res.stats["events"]
    assert res.stats["rings"] == 48
    merges = [e for e in res.stats["events"] if e[1] == "merge" and 13.55 < e[0] <= 13.6]
    assert len(merges) == 1, res.stats["events"]
    assert res.stats["equilibrium_error"] <= 1e-10
    with pytest.raises(bie_solver.SolverError, match="cycles at t = 13.55"):
        bie_solver.solve(a0=50.0, t_end=13.6, dt=0.05, rings=40)
