"""The one time loop of :mod:`bie_solver`: drive a stepper, collect the series.

A stepper (the fast scheme's :class:`~bie_solver.fast.FastStepper`) follows the contract
of scipy's ``OdeSolver``:

* it is constructed from validated inputs and holds the initial level (``n = 0``);
* ``step()`` advances one time level and returns nothing; afterwards ``level`` is the
  accepted level (``region``, ``a``, ``b``, ``d0``, ``pressure(r)``), ``t`` its time and
  ``events`` the topology events located inside that step;
* ``temperature(radii)`` is ``T(r, t) / T0`` at the current level;
* ``stats()`` returns the cost counters and checks.

:func:`run` owns everything else: the output arrays, pressure snapshots, temperatures,
events and the progress callback ``progress(step, t, a)``.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from .result import Result


def _snapshot(level, n_r: int = 401):
    """``(r, p)`` of a level on ``n_r`` points over ``[0, a]``."""
    rr = np.linspace(0.0, level.a, n_r)
    return rr, level.pressure(rr)


def run(stepper, method: str, a0: float, nsteps: int, dt: float, pressure_times=(),
        temperature_radii=(), progress: Callable | None = None) -> Result:
    """Advance ``stepper`` by ``nsteps`` levels of width ``dt`` and build the Result."""
    t0 = time.perf_counter()
    t = np.linspace(0.0, nsteps * dt, nsteps + 1)
    a, b, d0 = np.zeros(nsteps + 1), np.zeros(nsteps + 1), np.zeros(nsteps + 1)
    radii = tuple(float(x) for x in temperature_radii)
    temps = {r: np.zeros(nsteps + 1) for r in radii}
    snaps_at = {tp: int(round(tp / dt)) for tp in pressure_times}
    pressure: dict = {}
    regions = []
    events: list = []

    def record(n):
        lev = stepper.level
        a[n], b[n], d0[n] = lev.a, lev.b, lev.d0
        regions.append(lev.region)
        for tp, k in snaps_at.items():
            if k == n:
                pressure[tp] = _snapshot(lev)

    record(0)
    for n in range(1, nsteps + 1):
        stepper.step()
        record(n)
        events.extend(stepper.events)
        if radii:
            Tn = stepper.temperature(np.array(radii))
            for i, rr in enumerate(radii):
                temps[rr][n] = Tn[i]
        if progress is not None:
            progress(n, t[n], stepper.level.a)
    stats = {"wall_s": time.perf_counter() - t0, "steps": nsteps, "dt": dt}
    stats.update(stepper.stats())
    stats["events"] = [(float(te), kind, float(r)) for te, kind, r in events]
    return Result(method=method, a0=a0, t=t, a=a, b=b, delta0=d0, temperature=temps,
                  pressure=pressure, stats=stats, regions=regions)
