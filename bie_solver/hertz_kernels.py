r"""Closed-form history kernels of the Hertz-shape model (:mod:`bie_solver.hertz_model`).

The derivation is in that module's docstring.  Here:

* ``w(mu) = 1 - (1 + mu) exp(-mu)``, the curvature kernel of the radius equation, and its
  integral over a constant-radius interval (``_omega``, ``_domega_da``);
* the value kernel's interval integral (``_psi``) and the constant-radius references
  :func:`theta_center_constant` and :func:`temperature_center_constant`;
* ``chi(lam) = ∫_0^inf S(k) erf(lam k) dk`` (:func:`chi_center`), the centre temperature's
  kernel, by a series for small ``lam`` and Dawson's integral beyond;
* :func:`theta_center` and :func:`temperature_center`: ``Theta(0, t)`` and ``T(0, t)`` on
  nodal radii, the constant-radius history in closed form plus a product trapezoid rule for
  the difference.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.special import dawsn, erf, exp1, roots_legendre

__all__ = [
    "chi_center",
    "temperature_center",
    "temperature_center_constant",
    "theta_center",
    "theta_center_constant",
]


def _omega(a: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``∫_0^u w(a^2 / (4 s)) ds = u (1 - exp(-a^2 / (4 u)))`` (0 at u = 0)."""
    with np.errstate(divide="ignore"):
        m = np.where(u > 0, a * a / (4.0 * np.where(u > 0, u, 1.0)), np.inf)
    return np.where(u > 0, -u * np.expm1(-m), 0.0)


def _domega_da(a: float, u: float) -> float:
    return 0.5 * a * math.exp(-a * a / (4.0 * u)) if u > 0 else 0.0


def _psi(a: np.ndarray, u: np.ndarray) -> np.ndarray:
    """``∫_0^u nu(sqrt(s) / a) ds`` in closed form (0 at u = 0)."""
    pos = u > 0
    uu = np.where(pos, u, 1.0)
    m = a * a / (4.0 * uu)
    sm = np.sqrt(m)
    val = uu * (
        1.0 - math.sqrt(math.pi) * erf(sm) / (3.0 * sm) - np.exp(-m) / 3.0 + m * exp1(m) / 3.0
    )
    return np.where(pos, val, 0.0)


@lru_cache(maxsize=1)
def _gauss(n: int = 48):
    x, w = roots_legendre(n)
    return 0.5 * (x + 1.0), 0.5 * w


def theta_center_constant(a: float, t) -> np.ndarray:
    """Closed-form ``Theta(0, t)`` for a radius held constant at ``a`` (reference)."""
    t = np.asarray(t, float)
    return 12.0 * a**-2 * _psi(np.asarray(a, float), t)


def temperature_center_constant(a: float, t) -> np.ndarray:
    """Closed-form ``T(0, t) / T0`` for a radius held constant at ``a`` (reference)."""
    return 4.0 / (math.pi * a) * chi_center(np.sqrt(np.asarray(t, float)) / a)


# h(y) = (1 - (2/y) F(y/2)) / y^2 = sum_{n>=1} (-1)^(n+1) y^(2n-2) / (2^n (2n+1)!!), entire;
# 15 terms reach 1e-17 for y <= 1.  H: coefficients of its integral in y, divided by y.
_H_COEF = np.array(
    [(-1) ** (n + 1) / (2.0**n * np.prod(np.arange(3, 2 * n + 2, 2.0))) for n in range(1, 16)]
)
_HI_COEF = _H_COEF / np.arange(1, 2 * len(_H_COEF), 2)


def _h_series(y2: np.ndarray) -> np.ndarray:
    """``h(y)`` as a polynomial in ``y^2`` (``y <= 1``)."""
    return np.polynomial.polynomial.polyval(y2, _H_COEF)


def _series_tail(y: np.ndarray) -> np.ndarray:
    """``∫_0^y h`` (``y <= 1``)."""
    return y * np.polynomial.polynomial.polyval(y * y, _HI_COEF)


def chi_center(lam) -> np.ndarray:
    """``chi(lam) = ∫_0^inf S(k) erf(lam k) dk`` (``S(k) = (sin k - k cos k)/k^3``), lam >= 0.

    Uses ``chi = (2/sqrt(pi)) Y(lam)``, ``Y(lam) = ∫_0^lam [1 - 2 x F(1/(2x))] dx``:
    for ``lam >= 1`` ``Y = pi^(3/2)/8 - ∫_0^(1/lam) h`` with the entire ``h`` above (power
    series), for ``lam < 1`` Gauss-Legendre on ``[0, lam]`` (``F(1/(2x))`` is then a
    smooth, non-oscillating function).
    """
    lam = np.atleast_1d(np.asarray(lam, float))
    out = np.zeros_like(lam)
    big = lam >= 1.0
    if big.any():
        yb = 1.0 / np.where(np.isinf(lam[big]), np.inf, lam[big])
        yb = np.where(np.isfinite(yb), yb, 0.0)
        out[big] = math.pi**1.5 / 8.0 - _series_tail(yb)
    small = (~big) & (lam > 0)
    if small.any():
        x, w = _gauss()
        xs = lam[small][:, None] * x[None, :]
        jx = 1.0 - 2.0 * xs * dawsn(1.0 / (2.0 * xs))
        out[small] = lam[small] * (jx @ w)
    return 2.0 / math.sqrt(math.pi) * out


def _j_kernel(x: np.ndarray) -> np.ndarray:
    """``J(x) = 1 - 2 x F(1/(2x))`` (``J(0) = 1``, ``J ~ 1/(6 x^2)``); series form for x > 1."""
    x = np.asarray(x, float)
    out = np.ones_like(x)
    big = x > 1.0
    if big.any():
        y = 1.0 / x[big]
        out[big] = y * y * _h_series(y * y)
    mid = (~big) & (x > 0)
    out[mid] = 1.0 - 2.0 * x[mid] * dawsn(1.0 / (2.0 * x[mid]))
    return out


def _moments(u_hi: np.ndarray, u_lo: np.ndarray, q: float) -> np.ndarray:
    """``∫_{u_lo}^{u_hi} u^q du``."""
    return (u_hi ** (q + 1.0) - u_lo ** (q + 1.0)) / (q + 1.0)


def _product_trapezoid(t: np.ndarray, k: int, r_nodes: np.ndarray, q: float) -> float:
    """``∫_0^{t_k} (t_k - tau)^q R(tau) dtau`` with ``R`` linear between the nodes ``t[:k+1]``."""
    u = t[k] - t[: k + 1]
    u_hi, u_lo = u[:-1], u[1:]
    h = u_hi - u_lo
    m0 = _moments(u_hi, u_lo, q)
    m1 = _moments(u_hi, u_lo, q + 1.0)
    # R(u) = R_lo + (R_hi - R_lo) (u - u_lo) / h on each interval
    r_hi, r_lo = r_nodes[:-1], r_nodes[1:]
    return float(np.sum(r_lo * m0 + (r_hi - r_lo) * (m1 - u_lo * m0) / h))


def theta_center(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``Theta(0, t_k)`` for the Hertzian pressures of the radius history ``a`` on grid ``t``.

    ``Theta(0,t) = 12 ∫ a^-2 nu(sqrt(t - tau)/a) dtau``.  The history is split into the
    constant-radius history ``a = a_k`` (closed form, exact for any step) plus the
    difference, whose integrand ``12 (a^-2 - a_k^-2) - (t - tau)^(1/2) 12 sqrt(pi)
    [a^-3 erf(a / (2 sqrt(t - tau))) - (same at a_k)]`` vanishes at ``tau = t``; it is
    integrated by the product trapezoid rule (square-root factor exact), second order.
    """
    out = np.zeros(len(t))
    for k in range(1, len(t)):
        ak, ai = a[k], a[: k + 1]
        u = t[k] - t[: k + 1]
        su = np.sqrt(np.where(u > 0, u, 1.0))
        e_i = np.where(u > 0, erf(ai / (2.0 * su)), 1.0)
        e_k = np.where(u > 0, erf(ak / (2.0 * su)), 1.0)
        smooth = 12.0 * (ai**-2 - ak**-2)
        r2 = 12.0 * math.sqrt(math.pi) * (ai**-3 * e_i - ak**-3 * e_k)
        trap = float(np.sum(0.5 * (smooth[:-1] + smooth[1:]) * np.diff(t[: k + 1])))
        out[k] = float(theta_center_constant(ak, t[k])) + trap - _product_trapezoid(t, k, r2, 0.5)
    return out


def temperature_center(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``T(0, t_k) / T0`` for the Hertzian flux history of radii ``a`` on grid ``t``.

    ``T(0,t) = ∫ (t - tau)^(-1/2) (4 / pi^(3/2)) a^-2 J(sqrt(t - tau) / a) dtau`` (derivative
    of the ``chi`` form in the module docstring).  As in :func:`theta_center`: the
    constant-radius history ``a = a_k`` in closed form, the difference (zero at
    ``tau = t``) by the product trapezoid rule with the ``(t - tau)^(-1/2)`` factor exact.
    """
    out = np.zeros(len(t))
    c = 4.0 / math.pi**1.5
    for k in range(1, len(t)):
        ak, ai = a[k], a[: k + 1]
        su = np.sqrt(t[k] - t[: k + 1])
        r = c * (ai**-2 * _j_kernel(su / ai) - ak**-2 * _j_kernel(su / ak))
        out[k] = float(temperature_center_constant(ak, t[k])[0]) + _product_trapezoid(t, k, r, -0.5)
    return out
