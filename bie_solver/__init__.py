"""Integral-equation solver for axisymmetric contact with transient frictional heating.

Everything here is dimensionless (docs/formulation.md): lengths in ``a_cr``, time ``k t / a_cr^2``,
pressure ``P / a_cr^2``, temperature ``T0``, approach ``Delta(0)``.

``METHODS`` maps a method name to the import path (``"module:function"``) of its solver;
every solver has the signature of :func:`solve` without ``method`` and returns a
:class:`~bie_solver.result.Result`.  (``SCHEMES`` is the former name of the same dict.)
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable

from . import checks
from . import threads as blas_threads
from .errors import InputError, SolverError
from .result import Result

__all__ = [
    "METHODS",
    "SCHEMES",
    "InputError",
    "Result",
    "SolverError",
    "critical_eigenvalue",
    "hertz_shape",
    "solve",
    "steady_radius",
]

#: method name -> "module:function" (imported lazily so a broken scheme cannot break the others)
METHODS: dict[str, str] = {
    "paper": "bie_solver.paper:solve_paper",
    "fast": "bie_solver.fast:solve_fast",
}
SCHEMES = METHODS  # the former name, kept for scripts that import it


def _scheme(method: str) -> Callable[..., Result]:
    if method not in METHODS:
        raise InputError(f"method must be one of {sorted(METHODS)}, got {method!r}")
    modname, fname = METHODS[method].split(":")
    return getattr(importlib.import_module(modname), fname)


#: largest number of time steps a run may ask for (memory and run time grow with it)
MAX_STEPS: int = 200_000


def _check_positive(
    name: str,
    value,
    *,
    allow_none: bool = False,
    integer: bool = False,
    minimum: float | None = None,
) -> None:
    if value is None and allow_none:
        return
    if isinstance(value, (str, bytes, bool)):
        raise InputError(f"{name} must be a number, got {value!r}")
    if integer:
        if not isinstance(value, int) or value < (minimum or 1):
            raise InputError(f"{name} must be an integer >= {int(minimum or 1)}, got {value!r}")
        return
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive finite number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"{name} must be a positive finite number (> 0), got {value!r}")


def _check_entries(name: str, values, lo: float, hi: float) -> None:
    """Every entry of ``values`` is a finite number in ``[lo, hi]``."""
    for v in values:
        try:
            x = float(v) if not isinstance(v, (str, bytes, bool)) else math.nan
        except (TypeError, ValueError):
            x = math.nan
        if not (math.isfinite(x) and lo <= x <= hi):
            raise InputError(f"{name} must hold finite numbers in [{lo:g}, {hi:g}], got {v!r}")


def solve(
    a0: float,
    t_end: float,
    method: str = "fast",
    dt: float | None = None,
    rings: int | None = None,
    pressure_times=(),
    temperature_radii=(),
    thermal: bool = True,
    progress: Callable | None = None,
    rtol: float | None = None,
    condition_bound: float | None = None,
    threads: int | None = None,
    **options,
) -> Result:
    """Solve the transient thermoelastic contact problem for one value of ``a0``.

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr`` (> 0).
    t_end : float
        Final time in units of ``a_cr^2 / k`` (> 0).
    method : {"fast", "paper"}
        Scheme from :data:`METHODS`.
    dt : float or None
        Time step (units ``a_cr^2 / k``); None picks one that meets the scheme's
        documented accuracy target.
    rings : int or None
        Number of rings (>= 2); None: chosen for the accuracy target.
    pressure_times : sequence of float
        Times at which ``p(r)`` is kept; empty: no snapshot is stored.
    temperature_radii : sequence of float
        Radii (units ``a_cr``, >= 0) at which ``T(r, t) / T0`` is computed; empty: the
        temperature is not computed at all.
    thermal : bool
        False switches the thermal distortion off (isothermal Hertz problem).
    progress : callable or None
        Called as ``progress(step, t, a)`` after each step.
    rtol : float or None
        Requested max relative error of ``a(t)`` due to the time step.  When given,
        companion runs at 2 dt and 4 dt (same rings) estimate it by Richardson with the
        observed order (``stats['dt_error_estimate']``, ``stats['dt_error_order']``; cost
        about +75%); a ``SolverError`` naming ``dt`` is raised when the estimate exceeds
        ``rtol``.  The spatial (rings) error is not included.
    condition_bound : float or None
        Bound on the condition number of the step systems above which a
        ``RuntimeWarning`` is issued; default :data:`bie_solver.checks.CONDITION_BOUND`.
    threads : int or None
        BLAS threads of the run, companion runs included (``bie_solver.threads``): 1 .. the
        usable cores, or 0 to leave the BLAS libraries' own setting; None: the environment
        variable ``CROSSCHECK_THREADS``, else the policy default (1 thread;
        docs/threads.md). The previous setting is restored on return; the count used is
        ``stats["blas_threads"]``.

    Returns
    -------
    Result
    """
    _check_positive("a0", a0)
    _check_positive("t_end", t_end)
    _check_positive("dt", dt, allow_none=True)
    _check_positive("rings", rings, allow_none=True, integer=True, minimum=2)
    _check_entries("pressure_times", pressure_times, 0.0, float(t_end))
    _check_entries("temperature_radii", temperature_radii, 0.0, math.inf)
    _check_positive("rtol", rtol, allow_none=True)
    _check_positive("condition_bound", condition_bound, allow_none=True)
    n_threads = blas_threads.resolve(threads)
    fn = _scheme(method)
    if dt is not None and math.ceil(float(t_end) / float(dt) - 1e-9) > MAX_STEPS:
        raise InputError(
            f"dt={dt!r} asks for more than {MAX_STEPS} steps on t_end={t_end!r}; "
            f"use dt >= {float(t_end) / MAX_STEPS:.3g}"
        )
    kwargs = dict(
        a0=float(a0),
        t_end=float(t_end),
        rings=rings,
        pressure_times=tuple(float(x) for x in pressure_times),
        temperature_radii=tuple(float(x) for x in temperature_radii),
        thermal=thermal,
        **options,
    )
    with blas_threads.limited(n_threads):
        res = fn(dt=dt, progress=progress, **kwargs)
        checks.warn_if_ill_conditioned(
            res.stats,
            method,
            checks.CONDITION_BOUND if condition_bound is None else float(condition_bound),
        )
        if rtol is not None:
            dt_used = float(res.stats.get("dt", dt or 0.0))
            companion = {
                **kwargs,
                "rings": res.stats.get("rings", rings),
                "pressure_times": (),
                "temperature_radii": (),
            }
            coarse = fn(dt=2.0 * dt_used, progress=None, **companion)
            coarser = fn(dt=4.0 * dt_used, progress=None, **companion)
            est, p_obs = checks.dt_error_estimate(
                res, coarse, coarser, checks.TIME_ORDER.get(method, 1)
            )
            res.stats["dt_error_order"] = p_obs
            res.stats["dt_error_estimate"] = est
            res.stats["wall_s_error_estimate"] = coarse.stats.get(
                "wall_s", float("nan")
            ) + coarser.stats.get("wall_s", float("nan"))
            if est > float(rtol):
                order = p_obs
                suggest = dt_used * (float(rtol) / est) ** (1.0 / order)
                raise SolverError(
                    f"dt={dt_used:.4g} is too large for rtol={float(rtol):.3g}: "
                    f"estimated max relative error of a(t) is {est:.2g} "
                    f"(step doubling, observed order {p_obs:.2f}); try dt <= {suggest:.3g}"
                )
    res.stats["blas_threads"] = n_threads
    return res


# At the end: these modules import from the package (constants, Result)
from .hertz_model import hertz_shape  # noqa: E402
from .steady import critical_eigenvalue, steady_radius  # noqa: E402
