"""The one time loop of :mod:`bie_solver`: drive a stepper, collect the series.

A stepper (the fast scheme's :class:`~bie_solver.fast_stepper.FastStepper`, the paper scheme's
:class:`~bie_solver.paper.PaperStepper`) follows the contract of scipy's ``OdeSolver``:

* it is constructed from validated inputs and holds the initial level (``n = 0``);
* ``step()`` advances one time level and returns nothing; afterwards ``level`` is the
  accepted level (``region``, ``a``, ``b``, ``d0``, ``pressure(r)``), ``t`` its time and
  ``events`` the topology events located inside that step;
* ``temperature(radii)`` is ``T(r, t) / T0`` at the current level; :func:`run` passes the
  radii the stepper was constructed with (the paper stepper evaluates its current-interval
  term inside ``step()``, before the step joins the history, and accepts only those);
* ``stats()`` returns the cost counters and checks;
* optionally ``snapshot(tp)``: the ``(r, p)`` pair to store for the pressure time ``tp``
  at the current level.  A scheme whose pressure is not a smooth function (the paper's
  piecewise-constant rings, stored at the ring midpoints) provides it; without it,
  ``pressure(r)`` is sampled on 401 points of ``[0, a]``.

:func:`run` owns everything else: the time grid (uniform, ``t_end`` exactly at the last
level when given), the output arrays, pressure snapshots (at the level nearest each
requested time, ties to the earlier level, in ascending time), temperatures, events and
the progress callback ``progress(step, t, a)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .result import Result


def _snapshot(level, n_r: int = 401):
    """``(r, p)`` of a level on ``n_r`` points over ``[0, a]``."""
    rr = np.linspace(0.0, level.a, n_r)
    return rr, level.pressure(rr)


def run(
    stepper,
    method: str,
    a0: float,
    nsteps: int,
    dt: float,
    pressure_times=(),
    temperature_radii=(),
    progress: Callable | None = None,
    t_end: float | None = None,
) -> Result:
    """Advance ``stepper`` by ``nsteps`` levels of width ``dt`` and build the Result.

    Parameters
    ----------
    stepper : object
        A stepper following the contract of the module docstring, at level 0.
    method : str
        Registry name stored in the Result.
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr``.
    nsteps : int
        Number of time levels after level 0.
    dt : float
        Step [a_cr^2 / k].
    pressure_times : sequence of float
        Times [a_cr^2 / k] at which ``(r, p)`` is stored (the nearest level).
    temperature_radii : sequence of float
        Radii [a_cr] at which ``T / T0`` is recorded at every level.
    progress : callable or None
        ``progress(step, t, a)`` after every step.
    t_end : float or None
        Last time [a_cr^2 / k]; None: ``nsteps * dt``.  A scheme whose step is
        ``t_end / nsteps`` passes it so that the grid ends at ``t_end`` to the last bit.

    Returns
    -------
    Result
    """
    t0 = time.perf_counter()
    t = np.linspace(0.0, nsteps * dt if t_end is None else t_end, nsteps + 1)
    a, b, d0 = np.zeros(nsteps + 1), np.zeros(nsteps + 1), np.zeros(nsteps + 1)
    radii = tuple(float(x) for x in temperature_radii)
    temps = {r: np.zeros(nsteps + 1) for r in radii}
    # nearest level by distance (argmin: ties to the earlier level, times past the end to
    # the last level), in ascending time so the stored dict is ordered
    snaps_at = {
        tp: int(np.argmin(np.abs(t - tp))) for tp in sorted({float(x) for x in pressure_times})
    }
    snapshot = getattr(stepper, "snapshot", None)
    pressure: dict = {}
    regions = []
    events: list = []

    def record(n):
        lev = stepper.level
        a[n], b[n], d0[n] = lev.a, lev.b, lev.d0
        regions.append(lev.region)
        for tp, k in snaps_at.items():
            if k == n:
                pressure[tp] = snapshot(tp) if snapshot is not None else _snapshot(lev)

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
    return Result(
        method=method,
        a0=a0,
        t=t,
        a=a,
        b=b,
        delta0=d0,
        temperature=temps,
        pressure=pressure,
        stats=stats,
        regions=regions,
    )
