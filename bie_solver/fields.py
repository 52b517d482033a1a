"""Surface fields of the fast scheme on a radial grid: p, T, u_z and the gap over r.

:class:`~bie_solver.result.Result` keeps only what was asked for (``T`` at a few radii,
``p`` at a few times). A field view (VTK, :mod:`bie_solver.vtk`) needs every field on one
radial grid at a few levels, and two of them, ``u_z`` and the gap, live only inside the
stepper (the thermal displacement is a Hankel-space sum over the stored levels, not a
function of the surface temperature). :func:`solve_with_fields`
therefore runs the fast scheme through the package's one time loop
(:func:`bie_solver.stepping.run`) with a recorder around the stepper that evaluates the
fields at the two levels around each asked time, while they are current, and interpolates
linearly in time between them (the scheme's own representation of the pressure between
levels, and what ``fem_reference`` does for its snapshots, so both solvers' files hold the
asked times exactly). The run is the same as :func:`bie_solver.solve`'s with
``method="fast"``: same defaults, same grids (radial grid inside ``1.5 a0``, the radius
the scheme's quadrature panels are sized for), so the Result it returns equals that of
``solve`` with the same arguments (``tests/test_bie_vtk.py`` checks it).

Dimensionless units (docs/formulation.md, "Scales"): r in ``a_cr``, t in ``k t / a_cr^2``,
p in ``P / a_cr^2``, T in ``T0``, and ``u_z`` and the gap in ``Delta(0)`` (the Hertz
approach, the unit of ``Result.delta0``). ``u_z`` is the normal displacement of the
surface into the body (elastic indentation minus thermal bulge), the sign of the FE's
``u_z`` (z into the body); the gap is ``u_z - Delta + r^2 / (2R)``, zero in the contact and
positive outside.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import MAX_STEPS, METHODS, _check_entries, _check_positive, checks, stepping
from . import threads as blas_threads
from .errors import InputError
from .result import Result

if TYPE_CHECKING:
    from .fast import FastStepper

#: names of the fields and their dimensionless units
UNITS: dict[str, str] = {
    "r": "a_cr",
    "t": "k t / a_cr^2",
    "p": "P / a_cr^2",
    "T": "T0",
    "u_z": "Delta(0)",
    "gap": "Delta(0)",
}
#: default radial grid: points over [0, R_MAX_FACTOR a0]
DEFAULT_POINTS = 301
R_MAX_FACTOR = 1.5


@dataclass
class SurfaceFields:
    """Surface fields at a few levels, on one radial grid (dimensionless, see module).

    Attributes
    ----------
    a0 : float
        Hertz radius ``a(0) / a_cr``.
    r : ndarray, shape (n,)
        Radii [a_cr], ascending, from 0.
    t : ndarray, shape (m,)
        The asked times [k t / a_cr^2], ascending (the fields interpolated linearly in time
        between the two levels around each).
    p, T, u_z, gap : ndarray, shape (m, n)
        Pressure [P / a_cr^2], temperature [T0], surface displacement into the body and
        gap [Delta(0)] at each time (rows) and radius (columns).
    regions : list of tuple
        Contact region ``((r_in, r_out), ...)`` [a_cr] of the level nearest each time.
    """

    a0: float
    r: np.ndarray
    t: np.ndarray
    p: np.ndarray
    T: np.ndarray
    u_z: np.ndarray
    gap: np.ndarray
    regions: list = field(default_factory=list)
    units: dict = field(default_factory=lambda: dict(UNITS))

    NAMES = ("p", "T", "u_z", "gap")

    def at(self, i: int) -> dict[str, np.ndarray]:
        """The four fields of level ``i`` as ``{name: (n,) array}``."""
        return {k: getattr(self, k)[i] for k in self.NAMES}


def radial_grid(a0: float, n: int = DEFAULT_POINTS) -> np.ndarray:
    """``n`` uniform radii over ``[0, 1.5 a0]`` [a_cr]: the Hertz contact and a margin."""
    return np.linspace(0.0, R_MAX_FACTOR * float(a0), int(n))


def _fast():
    """The fast scheme's module, imported when a run needs it, as bie_solver imports every
    scheme (:data:`bie_solver.METHODS`), so that a broken scheme breaks only its own runs
    and not the commands that merely import this module."""
    return importlib.import_module(METHODS["fast"].split(":")[0])


def level_fields(stepper: FastStepper, r: np.ndarray) -> dict[str, np.ndarray]:
    """p, T, u_z and gap of the stepper's current level at radii ``r`` (units: module).

    At ``t = 0`` no heat has entered yet: T and the thermal displacement are zero by
    definition (the lag-0 weights of the history sums describe heating during a step).
    """
    lev, n, hist, a0 = stepper.level, stepper.n, stepper.hist, stepper.a0
    p = np.where((r >= 0) & (r <= lev.a), lev.pressure(r), 0.0)
    heated = stepper.thermal and n > 0
    T = hist.temperature(n, r) if heated else np.zeros(r.size)
    ut = hist.displacement(r, n) if heated else np.zeros(r.size)
    # the contact equation's unit is (1 - nu) P / (mu a_cr) = (8 a0 / 3) Delta(0)
    to_delta0 = 8.0 * a0 / 3.0
    elastic = importlib.import_module("bie_solver.fast_checks").elastic_displacement
    uz = elastic(lev, r) - ut
    gap = uz - 3.0 / (8.0 * a0) * (lev.d0 - r**2 / (2.0 * a0**2))
    return {"p": p, "T": T, "u_z": to_delta0 * uz, "gap": to_delta0 * gap}


class _Recorder:
    """A stepper wrapper (the contract of :mod:`bie_solver.stepping`) that evaluates the
    surface fields after each step whose level is one of ``levels``."""

    def __init__(self, stepper, levels: set[int], r: np.ndarray):
        self._s, self._levels, self._r = stepper, levels, r
        self.rows: dict[int, dict] = {}
        self.region_at: dict[int, tuple] = {}
        self._record()

    def _record(self) -> None:
        n = self._s.n
        if n in self._levels:
            self.rows[n] = level_fields(self._s, self._r)
            self.region_at[n] = self._s.level.region

    def step(self) -> None:
        self._s.step()
        self._record()

    def __getattr__(self, name):  # level, t, events, temperature, stats: the stepper's
        return getattr(self._s, name)


def _check(a0, t_end, times, r) -> tuple[np.ndarray, np.ndarray]:
    _check_positive("a0", a0)
    _check_positive("t_end", t_end)
    tt = np.unique(np.asarray(times, float))
    if tt.size == 0 or not np.all(np.isfinite(tt)) or tt.min() < 0 or tt.max() > t_end:
        raise InputError(f"field times must be a non-empty list in [0, t_end={t_end:g}]")
    rr = np.atleast_1d(np.asarray(r, float))
    if rr.size < 2 or not np.all(np.isfinite(rr)) or rr.min() < 0 or np.any(np.diff(rr) <= 0):
        raise InputError("field radii must be at least two ascending finite numbers >= 0")
    if rr.max() > R_MAX_FACTOR * a0 * (1 + 1e-12):
        raise InputError(
            f"field radii must lie in [0, {R_MAX_FACTOR:g} a0 = {R_MAX_FACTOR * a0:g}] "
            "(the range the scheme's quadrature is sized for)"
        )
    return tt, rr


def _fast_stepper(a0: float, t_end: float, dt, rings, radii: tuple, thermal: bool):
    """The stepper of :func:`bie_solver.fast.solve_fast` for these arguments (its own
    ``make_stepper``), with the temperature tables on; returns ``(stepper, nsteps, dt)``."""
    if dt is not None and math.ceil(t_end / float(dt) - 1e-9) > MAX_STEPS:
        raise InputError(f"dt={dt!r} asks for more than {MAX_STEPS} steps on t_end={t_end!r}")
    # the fields need the temperature tables (radius 0 turns them on), and the near grid
    # must keep resolving the field radii while it follows the shrinking region
    return _fast().make_stepper(
        a0, t_end, dt, rings, radii or (0.0,), thermal, resolve_radius=R_MAX_FACTOR * a0
    )


def solve_with_fields(
    a0: float,
    t_end: float,
    times: Sequence[float],
    r: Sequence[float] | None = None,
    dt: float | None = None,
    rings: int | None = None,
    pressure_times: Sequence[float] = (),
    temperature_radii: Sequence[float] = (),
    thermal: bool = True,
    progress: Callable | None = None,
    threads: int | None = None,
) -> tuple[Result, SurfaceFields]:
    """Run the fast scheme and keep the surface fields at ``times``.

    Parameters
    ----------
    a0, t_end, dt, rings, pressure_times, temperature_radii, thermal, progress, threads
        As for :func:`bie_solver.solve` (``method="fast"``).
    times : sequence of float
        Times [k t / a_cr^2] in ``[0, t_end]`` of the field snapshots (distinct).
    r : sequence of float, optional
        Ascending radii [a_cr] in ``[0, 1.5 a0]``; default :func:`radial_grid`.

    Returns
    -------
    (Result, SurfaceFields)
    """
    tt, rr = _check(a0, t_end, times, radial_grid(a0) if r is None else r)
    _check_positive("dt", dt, allow_none=True)
    _check_positive("rings", rings, allow_none=True, integer=True, minimum=2)
    _check_entries("pressure_times", pressure_times, 0.0, float(t_end))
    _check_entries("temperature_radii", temperature_radii, 0.0, math.inf)
    n_threads = blas_threads.resolve(threads)
    radii = tuple(float(x) for x in temperature_radii)
    with blas_threads.limited(n_threads):
        stepper, nsteps, dt = _fast_stepper(float(a0), float(t_end), dt, rings, radii, thermal)
        brackets = [_bracket(float(x), dt, nsteps) for x in tt]
        rec = _Recorder(stepper, {n for lo, hi, _ in brackets for n in (lo, hi)}, rr)
        res = stepping.run(rec, "fast", float(a0), nsteps, dt, pressure_times, radii, progress)
    checks.warn_if_ill_conditioned(res.stats, "fast", checks.CONDITION_BOUND)
    res.stats["blas_threads"] = n_threads
    rows = [
        {k: (1 - w) * rec.rows[lo][k] + w * rec.rows[hi][k] for k in SurfaceFields.NAMES}
        for lo, hi, w in brackets
    ]
    sf = SurfaceFields(
        float(a0),
        rr,
        tt,
        *(np.array([row[k] for row in rows]) for k in SurfaceFields.NAMES),
        regions=[rec.region_at[lo if w < 0.5 else hi] for lo, hi, w in brackets],
    )
    return res, sf


def _bracket(t: float, dt: float, nsteps: int) -> tuple[int, int, float]:
    """Levels ``lo <= hi`` around time ``t`` and the weight of ``hi``; a time on a level
    (to 1e-9 of a step) is that level alone."""
    k = t / dt
    if abs(k - round(k)) < 1e-9:
        n = min(int(round(k)), nsteps)
        return n, n, 0.0
    lo = min(int(math.floor(k)), nsteps - 1)
    return lo, lo + 1, k - lo
