"""Checks of the arguments of :func:`fem_reference.solve` (one-line ``InputError`` naming the
argument and its allowed range) and the time step they give.

Kept apart from the solve loop so that everything the loop sees has been checked once:
:func:`validate` returns the normalised arguments, :func:`time_step` the step [s] and the
step count.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

from .errors import InputError
from .heat import DEFAULT_SCHEME, TIME_SCHEMES
from .parameters import Parameters

#: default step at level 2 per scheme, in units of a_cr^2/k; halves with every further
#: level.  The T(0, t) error of the default level is the time error (the mesh's part is
#: below 3e-5): measured against a fine BIE run (dt 0.005, 28 rings), max over t >= 0.3 of
#: |T_FE / T_BIE - 1|, a0 = 5, t <= 3 (docs/fem-mesh.md, "Time scheme and default step"):
#: BDF2 at dt = 0.02, 0.0125, 0.01: 8.0e-4, 3.1e-4, 1.9e-4 (a0 = 10, t <= 5: 9.8e-4,
#: 3.7e-4, 2.4e-4); BDF3 at 0.04, 0.02: 3.4e-4, 6.5e-5 on the tensor mesh.  Issue 11 asks
#: for 5e-4: BDF2 at 0.01 meets it by a factor 2, BDF3 (the default) at 0.02 by 8 with half
#: the steps
SCHEME_DT_LEVEL2 = {"bdf2": 0.01, "bdf3": 0.02, "backward_euler": 0.01}
#: the default scheme's (``heat.DEFAULT_SCHEME``)
DT_LEVEL2 = SCHEME_DT_LEVEL2[DEFAULT_SCHEME]
#: most time steps a run may ask for (as in ``bie_solver.MAX_STEPS``): every step costs at
#: least one heat back-substitution and a dense contact solve, and at 200 000 steps even
#: level 0 runs for hours; beyond it the ``dt`` is almost certainly a unit mistake
MAX_STEPS = 200_000


class Inputs(NamedTuple):
    """Checked arguments of one run (times [s], radii [m])."""

    t_end: float
    level: int
    dt: float | None
    scheme: str
    rtol: float | None
    pressure_times: tuple[float, ...]
    fields_at: tuple[float, ...]
    temperature_radii: tuple[float, ...]


def _number(name: str, value, what: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be {what}, got {value!r}") from None


def _times(name: str, values: Iterable, t_end: float) -> tuple[float, ...]:
    out = []
    for v in values or ():
        x = _number(name, v, f"a list of numbers in [0, {t_end:g}] s")
        if not (math.isfinite(x) and -1e-12 * max(t_end, 1) <= x <= t_end * (1 + 1e-12)):
            raise InputError(f"{name} must hold times in [0, {t_end:g}] s, got {v!r}")
        out.append(min(max(x, 0.0), t_end))
    return tuple(out)


def _radii(values: Iterable) -> tuple[float, ...]:
    out = []
    for r in values or ():
        x = _number("temperature_radii", r, "a list of radii >= 0 [m]")
        if not (math.isfinite(x) and x >= 0):
            raise InputError(f"temperature_radii must hold finite radii >= 0 [m], got {r!r}")
        out.append(x)
    # a radius asked twice is one series (Result.temperature is keyed by radius)
    return tuple(dict.fromkeys(out))


def validate(
    prm, t_end, level, dt, scheme, rtol, pressure_times, fields_at, temperature_radii, progress=None
) -> Inputs:
    """Check the arguments of :func:`fem_reference.solve` (see there for their meaning).

    Raises
    ------
    InputError
        The first bad argument, named with its allowed range.
    """
    if not isinstance(prm, Parameters):
        raise InputError(f"prm must be a fem_reference.Parameters, got {type(prm).__name__}")
    t_end = _number("t_end", t_end, "a number >= 0 [s]")
    if not (math.isfinite(t_end) and t_end >= 0):
        raise InputError(f"t_end must be a finite number >= 0 [s], got {t_end!r}")
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not 0 <= level <= 6:
        raise InputError(f"level must be an integer in [0, 6], got {level!r}")
    if dt is not None:
        dt = _number("dt", dt, "a positive number [s]")
        if not (math.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be a positive finite number [s], got {dt!r}")
    if scheme not in TIME_SCHEMES:
        raise InputError(f"scheme must be one of {sorted(TIME_SCHEMES)}, got {scheme!r}")
    if rtol is not None:
        rtol = _number("rtol", rtol, "a number in (0, 1)")
        if not (math.isfinite(rtol) and 0 < rtol < 1):
            raise InputError(f"rtol must be a number in (0, 1), got {rtol!r}")
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise InputError(f"progress must be a callable, True or None, got {progress!r}")
    return Inputs(
        t_end,
        int(level),
        dt,
        scheme,
        rtol,
        _times("pressure_times", pressure_times, t_end),
        _times("fields_at", fields_at, t_end),
        _radii(temperature_radii),
    )


def time_step(
    prm: Parameters, t_end: float, level: int, dt: float | None, scheme: str = DEFAULT_SCHEME
) -> tuple[float, int]:
    """The step [s] and the number of steps of a run.

    The default is ``SCHEME_DT_LEVEL2[scheme] a_cr^2/k`` at level 2, halved per further
    level (one step over the whole span without heating: nothing depends on time then);
    the step is rounded down so that ``t_end`` is a whole number of steps.

    Raises
    ------
    InputError
        More than :data:`MAX_STEPS` steps (names ``dt``).
    """
    heated = prm.heating > 0 and prm.alpha > 0
    if dt is None:
        dt2 = SCHEME_DT_LEVEL2[scheme]
        dt = dt2 * prm.time_scale / 2 ** (level - 2) if heated else max(t_end, 1.0)
    n_steps = 0 if t_end == 0 else max(1, math.ceil(t_end / dt - 1e-9))
    if n_steps > MAX_STEPS:
        raise InputError(
            f"dt gives {n_steps} steps, more than MAX_STEPS = {MAX_STEPS}; "
            f"choose dt >= {t_end / MAX_STEPS:g} s"
        )
    return (t_end / n_steps if n_steps else dt), n_steps


def check_radii_inside(radii: tuple[float, ...], r_out: float) -> None:
    """``temperature_radii`` must lie on the mesh's surface ``[0, r_out]`` [m]."""
    x = max(radii, default=0.0)
    if x > r_out:
        raise InputError(f"temperature_radii must lie in [0, {r_out:g}] m, got {x:g}")
