"""Steady state of the thermoelastic contact: critical eigenvalue and steady contact radius.

Formulation (docs/formulation.md, "The steady state")
------------------------------------------------------
For ``t -> inf`` the thermal term of the dimensionless contact equation tends to
``+2 c_T Lg[p]`` plus a uniform part that is absorbed in the approach, with
``E[p](r) = ∫∫ p / rho dA`` and ``Lg[p](r) = ∫∫ p ln(rho) dA``.  Scaling the contact
disk of radius ``a`` to the unit disk (``p(s) = P(s / a) / a^2``, ``∫∫ P dA = 1``) and
multiplying by ``2 pi a`` gives, for ``0 <= r <= 1``,

    E[P] + Lambda Lg[P] = C - kappa r^2,     Lambda = pi a / beta,
                                             kappa  = 3 pi a^3 / (8 a0^3),

with an unknown constant ``C`` (approach) and ``beta = 1.566`` (the scales' rounded
value, ``c_T = 1 / (4 beta)``).  A smooth (square-root) edge fixes ``a``.  For
``a0 -> inf`` (``kappa = 0``) the problem is homogeneous: it has a smooth-edge solution
only at eigenvalues ``Lambda``; the smallest, ``Lambda_1``, defines the computed
``beta = pi / Lambda_1`` at which the steady radius tends to ``a_cr`` exactly.

Discretisation (spectral Petrov-Galerkin, all kernels in closed form)
---------------------------------------------------------------------
With ``v = sqrt(1 - s^2)`` the trial functions are ``psi_n(s) = P_{2n}(v) / v``
(Legendre ``P``), ``n = 0..N``: they span ``{1/v}`` (the square-root edge singularity)
plus ``{v, v^3, ..., v^(2N-1)}`` (smooth-edge functions).  Both operators are
closed-form on this basis:

* Boussinesq (Popov's spectral relation for the disk):
  ``E[psi_n](r) = pi^2 P_{2n}(0)^2 P_{2n}(sqrt(1 - r^2))``.
* Log potential (axisymmetric: ``Lg[p](r) = 2 pi ∫ p(s) s ln max(r, s) ds``; using
  ``∫_u^1 P_m = (1 - u^2) P_m'(u) / (m (m + 1))``):
  ``Lg[psi_0] = 2 pi (ln(1 + v) - v)``,
  ``Lg[psi_n] = -pi [2n P_{2n+1}(v) + (2n+1) P_{2n-1}(v)] / (n (2n+1) (4n+1))``,
  now with ``v = sqrt(1 - r^2)``.

The equation is tested with ``P_{2j}(sqrt(1 - r^2)) (1 - r^2)^(-1/2) r dr``
(``= P_{2j}(v) dv``), ``j = 0..N``: the Boussinesq block is diagonal,
``pi^2 P_{2n}(0)^2 / (4n + 1)``, the log block is an exact Gauss-Legendre integral in
``v`` (``ln(1 + v)`` is analytic on ``[0, 1]``).  Row 0 only determines ``C``; the load
fixes ``c_0 = 1 / (2 pi)``; the smooth edge is ``sigma = sum_n c_n P_{2n}(0) = 0``
(``sigma`` is the coefficient of ``1/v``).  The eigenvalue is a generalised eigenvalue
problem, the steady radius a scalar root of ``sigma(a)``.

The only discretisation error is the projection of ``Lg[p]``; the eigenfunction has
non-analytic edge terms, so convergence in ``N`` is algebraic (observed order about 4;
see ``tests/test_bie_steady.py``).  Measured: ``Lambda_1 = 2.0061190(3)``,
``beta = 1.5660051``, ``p(0) = 1.90857 P / (pi a^2)``; a collocation variant
(:func:`eigenvalue_collocation`) converges to the same digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg
from scipy import linalg
from scipy.optimize import brentq
from scipy.special import eval_legendre, roots_legendre

from .constants import BETA
from .errors import InputError, SolverError

__all__ = [
    "BETA_ROUNDED",
    "DEFAULT_N",
    "EigenPair",
    "boussinesq_psi",
    "critical_eigenpair",
    "critical_eigenvalue",
    "eigenvalue_collocation",
    "log_potential_psi",
    "steady_pressure",
    "steady_radius",
]

#: The paper's rounded eigenvalue used by the scales (docs/formulation.md, "Scales"); the
#: one definition is :data:`bie_solver.constants.BETA`, this name is kept for callers.
BETA_ROUNDED = BETA
#: Default number of basis functions beyond psi_0 (eigenvalue converged to ~1e-8 relative).
DEFAULT_N = 64


def _check_n(n) -> int:
    if n is None:
        return DEFAULT_N
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise InputError(f"n must be an integer >= 2, got {n!r}")
    return int(n)


def boussinesq_psi(k: int, r) -> np.ndarray:
    """``E[psi_k](r) = ∫∫ psi_k / rho dA`` on the unit disk, ``0 <= r <= 1`` (closed form)."""
    v = np.sqrt(np.clip(1.0 - np.asarray(r, float) ** 2, 0.0, None))
    return np.pi**2 * eval_legendre(2 * k, 0.0) ** 2 * eval_legendre(2 * k, v)


def log_potential_psi(k: int, r) -> np.ndarray:
    """``Lg[psi_k](r) = ∫∫ psi_k ln(rho) dA`` on the unit disk, ``0 <= r <= 1`` (closed form)."""
    v = np.sqrt(np.clip(1.0 - np.asarray(r, float) ** 2, 0.0, None))
    return _log_potential_v(k, v)


def _log_potential_v(k: int, v: np.ndarray) -> np.ndarray:
    if k == 0:
        return 2.0 * np.pi * (np.log1p(v) - v)
    return (
        -np.pi
        / (k * (2 * k + 1) * (4 * k + 1))
        * (2 * k * eval_legendre(2 * k + 1, v) + (2 * k + 1) * eval_legendre(2 * k - 1, v))
    )


@lru_cache(maxsize=16)
def _tables(n: int):
    """Tested operator blocks for ``psi_0..psi_n``: diag(E), Lg matrix, P_{2k}(0), r^2 load."""
    nq = 2 * n + 60  # exact for the polynomial columns; ln(1+v) converges geometrically
    x, w = roots_legendre(nq)
    v, w = 0.5 * (x + 1.0), 0.5 * w
    k = np.arange(n + 1)
    p0 = eval_legendre(2 * k, 0.0)
    d = np.pi**2 * p0**2 / (4 * k + 1)
    lg = np.column_stack([_log_potential_v(int(j), v) for j in k])
    test = np.vstack([eval_legendre(2 * int(j), v) for j in k])
    b = (test * w) @ lg
    # ∫_0^1 P_{2j}(v) r^2 dv with r^2 = 1 - v^2 = (2/3)(P_0 - P_2)
    f = np.zeros(n + 1)
    f[0], f[1] = 2.0 / 3.0, -2.0 / 15.0
    for arr in (d, b, p0, f):
        arr.setflags(write=False)
    return d, b, p0, f


@dataclass(frozen=True)
class EigenPair:
    """Smallest eigenvalue of the steady homogeneous problem and its eigenfunction.

    Attributes
    ----------
    lam : float
        ``Lambda_1`` of ``E[p] + Lambda Lg[p] = const`` (dimensionless).
    beta : float
        ``pi / Lambda_1``.
    p_center : float
        ``p(0)`` in units ``P / (pi a^2)`` (Hertz: 1.5).
    coefficients : ndarray
        ``c_n`` of ``p = sum c_n P_{2n}(v) / v`` with ``∫∫ p dA = 1`` on the unit disk.
    """

    lam: float
    beta: float
    p_center: float
    coefficients: np.ndarray


def critical_eigenpair(n: int | None = None) -> EigenPair:
    """Smallest positive eigenvalue ``Lambda_1`` with a smooth-edge eigenfunction.

    Parameters
    ----------
    n : int or None
        Highest basis index (``n + 1`` functions, >= 2); None: :data:`DEFAULT_N`.

    Returns
    -------
    EigenPair
    """
    n = _check_n(n)
    d, b, p0, _ = _tables(n)
    # rows 1..n of (D + Lambda B) c = C e_0, plus the smooth-edge row sigma = 0
    a_mat = np.vstack([np.diag(d)[1:], p0[None, :]])
    m_mat = np.vstack([b[1:], np.zeros((1, n + 1))])
    ev, vec = linalg.eig(a_mat, -m_mat)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(ev) & (np.abs(ev.imag) < 1e-9 * np.abs(ev)) & (ev.real > 0)
    if not ok.any():
        raise SolverError("critical_eigenvalue: no positive real eigenvalue found")
    i = int(np.argmin(np.where(ok, ev.real, np.inf)))
    lam = float(ev[i].real)
    c = vec[:, i].real
    c = c / (2.0 * np.pi * c[0])  # load: ∫∫ psi_n dA = 2 pi delta_n0
    return EigenPair(lam=lam, beta=math.pi / lam, p_center=float(np.pi * c.sum()), coefficients=c)


def critical_eigenvalue(n: int | None = None) -> float:
    """Computed ``beta = pi / Lambda_1`` (about 1.566005; the paper's 1.566 is right to 4 digits).

    Parameters
    ----------
    n : int or None
        Resolution (number of basis functions minus one, >= 2); None: converged default.

    Returns
    -------
    float
        ``beta`` (dimensionless); ``a_cr`` built with it is the a0 -> inf steady radius.
    """
    return critical_eigenpair(n).beta


def eigenvalue_collocation(n: int) -> float:
    """``Lambda_1`` by collocation at ``n + 1`` Chebyshev points in ``v`` (cross-check).

    Same closed-form kernels, different discretisation of the equation; used by the tests
    to show the Petrov-Galerkin limit is not an artefact of the projection.
    """
    n = _check_n(n)
    k = np.arange(n + 1)
    v = np.cos((2 * k + 1) * np.pi / (4 * (n + 1)))
    e_mat = np.column_stack(
        [np.pi**2 * eval_legendre(2 * j, 0.0) ** 2 * eval_legendre(2 * j, v) for j in k]
    )
    l_mat = np.column_stack([_log_potential_v(int(j), v) for j in k])
    a_mat = np.zeros((n + 2, n + 2))
    m_mat = np.zeros((n + 2, n + 2))
    a_mat[: n + 1, : n + 1], a_mat[: n + 1, n + 1] = e_mat, -1.0
    a_mat[n + 1, : n + 1] = eval_legendre(2 * k, 0.0)
    m_mat[: n + 1, : n + 1] = l_mat
    ev = linalg.eigvals(a_mat, -m_mat)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(ev) & (np.abs(ev.imag) < 1e-9 * np.abs(ev)) & (ev.real > 0)
    return float(np.min(ev.real[ok]))


def _coefficients(a: float, a0: float, n: int, beta: float) -> np.ndarray:
    """``c_n`` of the unit-disk pressure for contact radius ``a`` (any edge behaviour)."""
    d, b, _, f = _tables(n)
    lam = math.pi * a / beta
    kappa = 3.0 * math.pi * a**3 / (8.0 * a0**3) if math.isfinite(a0) else 0.0
    c0 = 1.0 / (2.0 * math.pi)
    k_mat = np.diag(d[1:]) + lam * b[1:, 1:]
    rhs = -lam * b[1:, 0] * c0 - kappa * f[1:]
    return np.concatenate([[c0], np.linalg.solve(k_mat, rhs)])


def _sigma(a: float, a0: float, n: int, beta: float) -> float:
    """Coefficient of the edge singularity ``1/v`` (> 0: punch-like, < 0: tensile edge)."""
    _, _, p0, _ = _tables(n)
    return float(p0 @ _coefficients(a, a0, n, beta))


def _unit_pressure(c: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """Smooth-edge part of ``sum c_n P_{2n}(v) / v`` at ``rho = r / a`` in [0, 1]."""
    v = np.sqrt(np.clip(1.0 - rho**2, 0.0, None))
    series = np.zeros(2 * len(c) - 1)
    series[::2] = c
    q = npleg.legval(v, series)
    q_at0 = npleg.legval(0.0, series)
    q2_at0 = npleg.legval(0.0, npleg.legder(series, 2))  # q is even: q - q(0) ~ q''(0) v^2 / 2
    small = v < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(small, 0.5 * q2_at0 * v, (q - q_at0) / np.where(small, 1.0, v))
    return p


def _check_a0(a0) -> float:
    try:
        x = float(a0)
    except (TypeError, ValueError):
        raise InputError(f"a0 must be a positive number (> 0, inf allowed), got {a0!r}") from None
    if math.isnan(x) or x <= 0.0:
        raise InputError(f"a0 must be a positive number (> 0, inf allowed), got {a0!r}")
    return x


def _steady(a0: float, n: int, beta: float) -> tuple[float, np.ndarray]:
    """Physical root: the smallest radius with a smooth edge and ``p >= 0`` everywhere."""
    # The thermal bulge shrinks the contact: the root lies below min(a0, ~1); scan for the
    # first sign change of sigma from + (punch-like) to - (tensile edge).
    hi = 1.1 * min(a0, 1.0)
    grid = np.geomspace(1e-3 * hi, hi, 80)
    s = np.array([_sigma(x, a0, n, beta) for x in grid])
    for i in np.nonzero((s[:-1] > 0) & (s[1:] <= 0))[0]:
        root = brentq(_sigma, grid[i], grid[i + 1], args=(a0, n, beta), xtol=1e-15, rtol=1e-15)
        c = _coefficients(root, a0, n, beta)
        # a pole of sigma also changes sign: accept only a true zero
        if abs(_sigma(root, a0, n, beta)) > 1e-9 * np.abs(c).sum():
            continue
        p = _unit_pressure(c, np.linspace(0.0, 1.0, 401))
        if p.min() >= -1e-10 * p.max():
            return root, c
    raise SolverError(f"steady_radius: no smooth-edge root with p >= 0 for a0={a0!r}")


def steady_radius(a0: float, n: int | None = None, beta: float = BETA_ROUNDED) -> float:
    """Steady contact radius ``a_inf(a0)`` in units of ``a_cr``.

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr`` (> 0; ``inf`` gives the limit
        ``beta / beta_computed``, about 0.9999967 with the rounded ``beta = 1.566``).
    n : int or None
        Resolution (>= 2); None: :data:`DEFAULT_N`.
    beta : float
        Eigenvalue used in ``a_cr`` and ``c_T = 1 / (4 beta)``; default the rounded 1.566.

    Returns
    -------
    float
        Smallest radius with a smooth edge and ``p >= 0`` (units ``a_cr``).
    """
    x = _check_a0(a0)
    return _steady(x, _check_n(n), float(beta))[0]


def steady_pressure(
    a0: float, n: int | None = None, points: int = 201, beta: float = BETA_ROUNDED
) -> tuple[np.ndarray, np.ndarray]:
    """Steady pressure profile for ``a0``.

    Returns
    -------
    r : ndarray
        Radii in ``[0, a_inf]`` (units ``a_cr``), ``points`` values.
    p : ndarray
        Pressure in units ``P / a_cr^2`` (``2 pi ∫ p r dr = 1``).
    """
    x = _check_a0(a0)
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise InputError(f"points must be an integer >= 2, got {points!r}")
    a, c = _steady(x, _check_n(n), float(beta))
    rho = np.linspace(0.0, 1.0, points)
    return a * rho, _unit_pressure(c, rho) / a**2
