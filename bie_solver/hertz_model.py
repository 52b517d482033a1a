r"""Hertz-shape approximate model (Barber 1976; Yevtushenko & Chapovska 1998).

The module is named apart from its solver :func:`hertz_shape` (exported by the package
as ``bie_solver.hertz_shape``), so importing it never rebinds that package attribute.

Model
-----
The pressure keeps the Hertzian shape of the current radius ``a = a(t)``,

    p(r, t) = 3 / (2 pi a^2) sqrt(1 - r^2 / a^2),        (load 1 in units P)

and the contact equation of docs/formulation.md (dimensionless)

    (1/(2 pi)) E[p](r) - c_T Theta(r, t) = (3 / (8 a0)) [Delta0 - r^2 / (2 a0^2)],
    Theta(r, t) = ∫_0^t ∫∫ p(s, tau) Phi(rho^2 / (4 (t - tau))) dA dtau / (t - tau),

is imposed only at ``r = 0``: in value (gives ``Delta0``) and in curvature (gives ``a``).

Derivation
----------
*Elastic term.*  For the Hertzian pressure ``(1/(2 pi)) E[p] = (3 / (16 a)) (2 - r^2/a^2)``
for ``r <= a``: value ``3 / (8 a)``, ``r^2``-coefficient ``-3 / (16 a^3)``.

*Thermal term.*  In Hankel form (docs/formulation.md)
``Theta = 8 pi ∫_0^inf J0(xi r) xi ∫_0^t p^(xi, tau) erfc(xi sqrt(t - tau)) dtau dxi`` with,
for the Hertzian pressure, ``p^(xi) = (3 / (2 pi)) S(xi a)``,
``S(k) = (sin k - k cos k) / k^3``.  With ``J0(xi r) = 1 - xi^2 r^2 / 4 + ...`` and the
substitution ``k = xi a(tau)``:

    Theta(0, t)  = 12 ∫_0^t a^-2 nu(lam) dtau,     nu(lam) = ∫ k S(k) erfc(lam k) dk
                                                        = 1 - lam sqrt(pi) erf(1 / (2 lam)),
    Theta_rr(0,t) = -12 ∫_0^t a^-4 w(mu) dtau,     w(mu) = (1/2) ∫ k^3 S(k) erfc(lam k) dk
                                                        = 1 - (1 + mu) exp(-mu),

with ``a = a(tau)``, ``lam = sqrt(t - tau) / a`` and ``mu = 1 / (4 lam^2) = a^2 / (4 (t - tau))``
(the two ``k``-integrals follow from ``∫ sin(k) erfc(lam k) dk = 1 - exp(-mu)`` and, by
parts, ``∫ j1(k) erfc(lam k) dk = 1 - lam sqrt(pi) erf(1/(2 lam))``).

*Curvature matching* (``r^2`` coefficients) gives the Volterra equation for ``a(t)``

    1 / a(t)^3 = 1 / a0^3 + (8 / beta) ∫_0^t a(tau)^-4 w(a(tau)^2 / (4 (t - tau))) dtau,

using ``c_T = 1 / (4 beta)``.  Checks: for ``t -> 0`` (``w -> 1``)
``-3 a0^-4 da/dt = 8 / (beta a0^4)``, i.e. ``da/dt(0) = -8 / (3 beta)`` (= -1.703; docs/errata.md,
erratum 5).  For constant ``a`` the history integral tends to
``a^-4 (a^2/4) ∫_0^inf w(mu) mu^-2 dmu = a^-2 / 4``, so the steady radius solves
``1/a^3 - 2 / (beta a^2) = 1 / a0^3`` (:func:`steady_radius_hertz_shape`), which tends to
``beta / 2 = 0.783`` for ``a0 -> inf``.

*Value matching* at ``r = 0`` defines the approach (this is the ``delta0`` returned):

    Delta0(t) = a0 / a(t) - (2 a0 / (3 beta)) Theta(0, t),

equal to 1 at ``t = 0`` and decreasing like ``ln t`` at late times (the half-space has no
steady approach, docs/formulation.md).

*Centre temperature.*  From the Hankel form of the surface temperature, a history interval
``[tau1, tau2]`` with radius ``A`` contributes ``(4 / (pi A)) [chi(lam1) - chi(lam2)]``,
``chi(lam) = ∫_0^inf S(k) erf(lam k) dk = (2/sqrt(pi)) ∫_0^lam [1 - 2 x F(1/(2x))] dx``
(``F`` = Dawson's integral), ``chi(inf) = pi / 4``; the steady value is ``T(0) = 1 / a``.

Discretisation
--------------
Product integration with the radius frozen at the interval midpoint value
``A_i = (a_i + a_{i+1}) / 2``: the time integrals over each interval are exact,

    ∫_0^U w(A^2 / (4u)) du = U (1 - exp(-m)),                                m = A^2/(4U),
    ∫_0^U nu(sqrt(u)/A) du = U [1 - sqrt(pi/m) erf(sqrt m) / 3 - exp(-m)/3 + m E1(m)/3],

so long steps in a slowly varying history cost no accuracy (the second integral and
``chi`` give the constant-radius references :func:`theta_center_constant`,
:func:`temperature_center_constant` used by the tests).  Each step solves one scalar
equation for ``a_{n+1}`` (safeguarded Newton); the history sum costs ``O(n)`` per step.
The ``Delta0`` and ``T(0)`` integrals are evaluated afterwards on the nodal radii: at each
``t_k`` the history is split into the constant-radius history ``a = a(t_k)`` (closed form,
exact whatever ``dt / a^2``) plus a difference that vanishes at ``tau = t_k``, integrated by
a product trapezoid rule (the ``(t - tau)^(+-1/2)`` factors exact, the smooth factors
linear).  All three outputs are second order in ``dt`` (observed 2.0,
``tests/test_hertz_shape.py``).  The model's early phase is exactly linear,
``a = a0 - 8 t / (3 beta)`` up to terms of order ``exp(-a0^2 / (4 t))``; the scheme
reproduces it to ``O(dt^2)``.  The ``a``-equation needs ``dt`` small against the
transient's time scale only (the kernel is integrated exactly); the cost is ``O(steps^2)``
(a0 = 5, t_end = 3, default dt = 0.005: about 0.25 s with ``T(0)``).
Temperatures are only available at ``r = 0`` (other radii would need a Hankel transform per
history interval); other radii are rejected with :class:`InputError`.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import brentq

from .constants import BETA
from .errors import InputError, SolverError
from .hertz_kernels import (
    _domega_da,
    _omega,
    chi_center,
    temperature_center,
    temperature_center_constant,
    theta_center,
    theta_center_constant,
)
from .result import Result

__all__ = [
    "DEFAULT_DT",
    "chi_center",
    "hertz_shape",
    "initial_slope",
    "steady_radius_hertz_shape",
    "temperature_center",
    "temperature_center_constant",
    "theta_center",
    "theta_center_constant",
]

#: Default step (units a_cr^2 / k): max relative error of a(t) 4.6e-5 for a0 = 5, t <= 3
#: (1.9e-4 at dt = 0.01), measured against Richardson over dt = 0.005, 0.0025.
DEFAULT_DT = 0.005
#: Cap on the number of default steps (the history sums cost O(steps^2)).
MAX_DEFAULT_STEPS = 4000


def initial_slope(beta: float = BETA) -> float:
    """``da/dt`` at ``t = 0`` in the time unit ``k t / a_cr^2``: ``-8 / (3 beta)``."""
    return -8.0 / (3.0 * beta)


def steady_radius_hertz_shape(a0: float, beta: float = BETA) -> float:
    """Steady radius of the model: root of ``1/a^3 - 2/(beta a^2) = 1/a0^3`` (units a_cr)."""
    a0 = _check_pos("a0", a0, allow_inf=True)
    c = 2.0 / beta
    inv3 = 0.0 if math.isinf(a0) else a0**-3
    # x = 1/a:  x^2 (x - c) = a0^-3 has one root x > c; x = c + 1/a0 overshoots
    if inv3 == 0.0:
        return 1.0 / c
    x = brentq(lambda x: x * x * (x - c) - inv3, c, c + 1.0 / a0, xtol=1e-15, rtol=1e-15)
    return 1.0 / x


def _check_pos(name: str, value, allow_inf: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive finite number (> 0), got {value!r}") from None
    if math.isnan(x) or x <= 0.0 or (math.isinf(x) and not allow_inf):
        raise InputError(f"{name} must be a positive finite number (> 0), got {value!r}")
    return x


def _time_grid(t_end: float, dt: float) -> np.ndarray:
    n = max(1, math.ceil(t_end / dt - 1e-9))
    return np.linspace(0.0, t_end, n + 1)


def _checked_inputs(a0, t_end, dt, temperature_radii, pressure_times):
    """``(a0, t_end, dt, radii, ptimes)`` validated; ``dt = None`` becomes the default."""
    a0 = _check_pos("a0", a0)
    t_end = _check_pos("t_end", t_end)
    if dt is None:
        dt = min(max(DEFAULT_DT, t_end / MAX_DEFAULT_STEPS), t_end / 20.0)
    dt = _check_pos("dt", dt)
    radii = tuple(float(r) for r in temperature_radii)
    for r in radii:
        if r != 0.0:
            raise InputError(
                f"temperature_radii: the Hertz-shape model gives T at r = 0 only, got {r!r}"
            )
    ptimes = tuple(float(x) for x in pressure_times)
    for x in ptimes:
        if not (0.0 <= x <= t_end):
            raise InputError(f"pressure_times must lie in [0, t_end={t_end}], got {x!r}")
    return a0, t_end, dt, radii, ptimes


def _new_radius(
    x: float, a_k: float, h: float, rhs: float, coef: float, tn: float
) -> tuple[float, int]:
    """Safeguarded Newton for ``a_{k+1}`` from the start ``x``: the root of
    ``x^-3 - rhs - coef A^-4 Omega(A, h)``, ``A = (a_k + x) / 2``; returns ``(x, iterations)``."""
    for it in range(1, 60):  # noqa: B007 - returned after the loop
        am_ = 0.5 * (a_k + x)
        om = float(_omega(np.array(am_), np.array(h)))
        res = x**-3 - rhs - coef * am_**-4 * om
        dres = -3.0 * x**-4 - coef * 0.5 * (-4.0 * am_**-5 * om + am_**-4 * _domega_da(am_, h))
        step = res / dres
        x_new = x - step
        if not (0.0 < x_new < 2.0 * a_k):
            # a Newton step out of (0, 2 a_k) would leave the physical branch: bisect
            # towards the violated bound instead
            x_new = 0.5 * (x + (0.5 * a_k if x_new <= 0 else 2.0 * a_k))
        converged = abs(x_new - x) <= 1e-14 * x
        x = x_new
        if converged:
            break
    else:
        raise SolverError(f"hertz_shape: radius iteration did not converge at t={tn:.6g}")
    if not math.isfinite(x):
        raise SolverError(f"hertz_shape: non-finite radius at t={tn:.6g}")
    return x, it


def _radius_history(t: np.ndarray, a0: float, beta: float, progress) -> tuple:
    """``a(t_k)`` [a_cr] by product integration of the curvature equation (module
    docstring); returns ``(a, newton_total, newton_max)``."""
    n = len(t) - 1
    a = np.empty(n + 1)
    a[0] = a0
    mid = np.empty(n)  # frozen radius of each interval
    coef = 8.0 / beta
    inv_a0 = a0**-3
    newton_total, newton_max = 0, 0
    for k in range(n):
        tn = t[k + 1]
        h = tn - t[k]
        if k:
            am = mid[:k]
            hist = float(np.sum(am**-4 * (_omega(am, tn - t[:k]) - _omega(am, tn - t[1 : k + 1]))))
        else:
            hist = 0.0
        # start: linear extrapolation (the initial slope on the first step), kept in
        # [a_k / 2, a_k] because the radius only shrinks under the thermal bulge
        x = a[k] + (a[k] - a[k - 1]) if k else a[k] + h * initial_slope(beta) * 0.5
        x = min(max(x, 0.5 * a[k]), a[k])
        x, it = _new_radius(x, a[k], h, inv_a0 + coef * hist, coef, tn)
        newton_total += it
        newton_max = max(newton_max, it)
        a[k + 1] = x
        mid[k] = 0.5 * (a[k] + x)
        if progress is not None:
            progress(k + 1, tn, x)
    return a, newton_total, newton_max


def _hertz_profiles(t: np.ndarray, a: np.ndarray, ptimes) -> dict:
    """``{tp: (r, p)}``: the Hertzian profile [P/a_cr^2] of the nearest step, 101 radii."""
    pressure = {}
    for tp in ptimes:
        j = int(np.argmin(np.abs(t - tp)))
        r = np.linspace(0.0, a[j], 101)
        pressure[tp] = (
            r,
            3.0 / (2.0 * math.pi * a[j] ** 2) * np.sqrt(np.clip(1.0 - (r / a[j]) ** 2, 0.0, None)),
        )
    return pressure


def hertz_shape(
    a0: float,
    t_end: float,
    dt: float | None = None,
    temperature_radii=(),
    pressure_times=(),
    beta: float = BETA,
    progress=None,
) -> Result:
    """Solve the Hertz-shape model for ``a(t)``, ``Delta0(t)`` and ``T(0, t)``.

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr`` (> 0).
    t_end : float
        Final time in units ``a_cr^2 / k`` (> 0).
    dt : float or None
        Time step (> 0, units ``a_cr^2 / k``); None: :data:`DEFAULT_DT`, but at least
        ``t_end / MAX_DEFAULT_STEPS`` and at most ``t_end / 20``.  The grid is uniform and
        ends at ``t_end`` (the step is rounded down to fit).
    temperature_radii : sequence of float
        Only ``0.0`` is supported (centre temperature ``T / T0``); empty: not computed.
    pressure_times : sequence of float
        Times in ``[0, t_end]``: the Hertzian profile ``(r, p)`` (``p`` in ``P / a_cr^2``)
        at the nearest step is stored.
    beta : float
        Eigenvalue in ``c_T = 1 / (4 beta)``; default the scales' rounded
        :data:`bie_solver.constants.BETA` = 1.566.
    progress : callable or None
        Called as ``progress(step, t, a)`` after each step.

    Returns
    -------
    Result
        ``method = "hertz_shape"``; ``b`` is 0 (the model's contact is a disk); ``delta0``
        is the approach from value matching at ``r = 0`` (module docstring); ``stats``
        has ``wall_s``, ``steps``, ``unknowns`` (1 per step), ``solves``,
        ``radius_iterations`` and ``radius_iterations_max`` (Newton iterations).
    """
    wall0 = time.perf_counter()
    a0, t_end, dt, radii, ptimes = _checked_inputs(a0, t_end, dt, temperature_radii, pressure_times)
    t = _time_grid(t_end, dt)
    n = len(t) - 1
    a, newton_total, newton_max = _radius_history(t, a0, beta, progress)
    delta0 = a0 / a - (2.0 * a0 / (3.0 * beta)) * theta_center(t, a)
    temperature = {0.0: temperature_center(t, a)} if radii else {}
    pressure = _hertz_profiles(t, a, ptimes)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(delta0))):
        raise SolverError("hertz_shape: non-finite values in the solution")
    stats = {
        "wall_s": time.perf_counter() - wall0,
        "steps": n,
        "rings": 0,
        "unknowns": 1,
        "solves": newton_total,
        "radius_iterations": newton_total,
        "radius_iterations_max": newton_max,
        "dt": float(t[1] - t[0]),
        "beta": beta,
    }
    return Result(
        method="hertz_shape",
        a0=a0,
        t=t,
        a=a,
        b=np.zeros(n + 1),
        delta0=delta0,
        temperature=temperature,
        pressure=pressure,
        stats=stats,
    )
