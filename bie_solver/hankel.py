"""Hankel-space pieces of the fast scheme: the xi quadrature and the time weights.

With ``f^(xi) = int_0^inf f(r) J0(xi r) r dr`` (docs/formulation.md, "Identities the solvers use"):

* thermal displacement ``u_T(r, t) = 8 pi c_T int_0^inf J0(xi r) xi I(xi, t) dxi`` with
  ``I(xi, t) = int_0^t p^(xi, tau) erfc(xi sqrt(t - tau)) dtau``;
* surface temperature ``T(r, t) = (8/3) int_0^inf J0(xi r) J(xi, t) dxi`` with
  ``J(xi, t) = int_0^t p^(xi, tau) k(xi, t - tau) dtau``,
  ``k(xi, v) = d/dv erf(xi sqrt v) = xi exp(-xi^2 v) / sqrt(pi v)``.

The pressure is piecewise linear in time between the levels ``t_j = j dt`` (hat functions),
so with a uniform step the weight of the level ``t_{n-L}`` in ``I(xi, t_n)`` depends only on
the lag ``L``: :func:`lag_weights` tabulates it once per run.  The lag-0 (current interval)
weights come from closed forms of ``int_0^u erfc(xi sqrt v) v^m dv`` (series for small
argument, no cancellation); older intervals are smooth in ``s = sqrt(v)`` and are integrated
by Gauss-Legendre in ``s``.  Every weight of lag ``L >= 1`` carries the factor
``exp(-xi^2 L dt)``; entries with ``xi^2 L dt > 41.4`` (below 1e-18) are dropped and
:func:`cutoffs` gives, per lag,
how many leading xi nodes are nonzero, so a history sum over ``n`` steps costs
``O(K sqrt(n))`` multiply-adds instead of ``O(K n)``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import special as sp

_SQPI = math.sqrt(math.pi)
_NSER = 40  # terms of the small-argument series (W < 2: terms < 4^k / k!, no loss)
_WSER = 2.0
_DROP = 41.4  # xi^2 (t - tau) beyond which a past interval's weight is dropped (1e-18)


@lru_cache(maxsize=32)
def _leggauss(n):
    return np.polynomial.legendre.leggauss(n)


#: Gauss points per panel of :func:`xi_grid`
XI_ORDER = 10


def xi_grid(
    xi_max: float,
    panel: float,
    order: int = XI_ORDER,
    start: float = 0.0,
    panels: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on ``[start, xi_max]``.

    Parameters
    ----------
    xi_max : float
        Upper end of the xi range (units 1/a_cr).
    panel : float
        Panel width; must resolve the oscillation ``cos(xi (r + s))`` of the integrands,
        so about ``3 / (r + s)_max`` with ``order = 10``.
    order : int
        Gauss points per panel.
    start : float
        Lower end of the range.
    panels : int or None
        Number of equal panels; None: the fewest of width at most ``panel``.
    """
    npan = panels if panels is not None else max(1, int(math.ceil((xi_max - start) / panel)))
    edges = np.linspace(start, xi_max, npan + 1)
    x, w = _leggauss(order)
    h = np.diff(edges) / 2
    mid = (edges[1:] + edges[:-1]) / 2
    nodes = (mid[:, None] + h[:, None] * x[None, :]).ravel()
    weights = (h[:, None] * w[None, :]).ravel()
    return nodes, weights


def j0_outer(r, xi) -> np.ndarray:
    """``J0(r_i xi_k)``, shape ``(len(r), len(xi))``: ``j0(np.outer(r, xi))`` with the
    Bessel function written over the product array.  The arrays are large (collocation or
    check radii times the ~2000 near-grid nodes) and a fresh temporary costs page faults
    comparable to the J0 evaluations themselves (measured: a third of the time of the
    two-temporary form); the values are the same bit for bit."""
    x = np.multiply.outer(np.ravel(np.asarray(r, dtype=float)), np.ravel(np.asarray(xi, float)))
    return sp.j0(x, out=x)


def _alternating(W: np.ndarray, denom) -> np.ndarray:
    """sum_k (-1)^k W^{2k} / (k! denom(k)) over the first ``_NSER`` terms."""
    W2 = W * W
    out = np.zeros_like(W)
    term = np.ones_like(W)
    for k in range(_NSER):
        out += term / denom(k)
        term = term * (-W2) / (k + 1)
    return out


def _series(W: np.ndarray, p: int) -> np.ndarray:
    """sum_k (-1)^k W^{2k} / (k! (2k+1) (2k+p))."""
    return _alternating(W, lambda k: (2 * k + 1) * (2 * k + p))


def erfc_moments(xi: np.ndarray, u: float) -> tuple[np.ndarray, np.ndarray]:
    """``E0 = int_0^u erfc(xi sqrt v) dv`` and ``E1 = int_0^u v erfc(xi sqrt v) dv``."""
    xi = np.asarray(xi, dtype=float)
    W = xi * math.sqrt(u)
    E0 = np.empty_like(W)
    E1 = np.empty_like(W)
    small = W < _WSER
    Ws = W[small]
    E0[small] = u - (4 / _SQPI) * xi[small] * u**1.5 * _series(Ws, 3)
    E1[small] = u * u / 2 - (4 / _SQPI) * xi[small] * u**2.5 * _series(Ws, 5)
    Wl = W[~small]
    xl = xi[~small]
    ex = np.exp(-Wl * Wl) / (2 * _SQPI)
    S1 = Wl * Wl * sp.erfc(Wl) / 2 - Wl * ex + sp.erf(Wl) / 4
    S3 = Wl**4 * sp.erfc(Wl) / 4 - (Wl**3 / 2 + 0.75 * Wl) * ex + 3 * sp.erf(Wl) / 16
    E0[~small] = 2 * S1 / xl**2
    E1[~small] = 2 * S3 / xl**4
    return E0, E1


def erf_moments(xi: np.ndarray, u: float) -> tuple[np.ndarray, np.ndarray]:
    """``G0 = int_0^u k dv = erf(xi sqrt u)`` and ``G1 = int_0^u v k(xi, v) dv``."""
    xi = np.asarray(xi, dtype=float)
    W = xi * math.sqrt(u)
    G0 = sp.erf(W)
    G1 = np.empty_like(W)
    small = W < _WSER
    # (1/xi^2)(2/sqrt(pi)) int_0^W s^2 exp(-s^2) ds, series sum (-1)^k W^{2k+3}/(k!(2k+3))
    acc = _alternating(W[small], lambda k: 2 * k + 3)
    G1[small] = (2 / _SQPI) * xi[small] * u**1.5 * acc
    Wl = W[~small]
    G1[~small] = (sp.erf(Wl) / 2 - Wl * np.exp(-Wl * Wl) / _SQPI) / xi[~small] ** 2
    return G0, G1


def _gauss_interval(xi: np.ndarray, dt: float, L: int, kind: str, order: int = 12):
    """Weights of the right (``v = L dt``) and left (``v = (L+1) dt``) hat on one old interval.

    Integrated in ``s = sqrt(v)``: ``dv = 2 s ds`` removes the square-root behaviour of the
    kernels, which are smooth there for ``L >= 1``.
    """
    s_lo, s_hi = math.sqrt(L * dt), math.sqrt((L + 1) * dt)
    x, w = _leggauss(order)
    s = (s_hi - s_lo) / 2 * x + (s_hi + s_lo) / 2
    ws = w * (s_hi - s_lo) / 2
    v = s * s
    hat_right = ((L + 1) * dt - v) / dt
    hat_left = (v - L * dt) / dt
    xs = np.outer(xi, s)
    if kind == "erfc":
        ker = sp.erfc(xs) * (2 * s)[None, :]
    else:  # temperature kernel k dv = (2 xi / sqrt(pi)) exp(-xi^2 s^2) ds
        ker = (2 / _SQPI) * xi[:, None] * np.exp(-xs * xs)
    return ker @ (ws * hat_right), ker @ (ws * hat_left)


def lag_weights(
    xi: np.ndarray, dt: float, nsteps: int, kind: str = "erfc"
) -> tuple[np.ndarray, np.ndarray]:
    """Weight of the pressure level ``t_{n-L}`` in ``I(xi, t_n)`` (or ``J``), ``L = 0..nsteps``.

    Returns ``C`` with shape ``(nsteps + 1, K)`` such that
    ``I(xi, t_n) = sum_{L=0}^{n} C[L] p^_{n-L}(xi)``, where ``C[L]`` for ``L = n`` (the
    initial level) is taken as the left-hat part only by :func:`history`.
    Internally ``C[L] = A_L + B_{L-1}`` (right hat of lag ``L``, left hat of lag ``L-1``);
    the pure left part ``B_{L-1}`` is returned separately as the second array.
    """
    if kind not in ("erfc", "erf"):
        raise ValueError(kind)
    K = xi.size
    A = np.zeros((nsteps + 1, K))
    B = np.zeros((nsteps + 1, K))
    # lag 0: closed forms over [0, dt]
    if kind == "erfc":
        M0, M1 = erfc_moments(xi, dt)
    else:
        M0, M1 = erf_moments(xi, dt)
    A[0] = M0 - M1 / dt  # hat (dt - v)/dt
    B[0] = M1 / dt  # hat v/dt
    for L in range(1, nsteps + 1):
        # beyond xi^2 L dt = 41.4 every kernel is below exp(-41.4) = 1e-18 of its peak
        k = int(np.searchsorted(xi, math.sqrt(_DROP / (L * dt))))
        if k == 0:
            break
        A[L, :k], B[L, :k] = _gauss_interval(xi[:k], dt, L, kind)
    C = A.copy()
    C[1:] += B[:-1]
    return C, B


def cutoffs(C: np.ndarray) -> np.ndarray:
    """Per lag, one past the last nonzero xi index (xi sorted ascending)."""
    nz = C != 0.0
    last = np.where(nz.any(axis=1), C.shape[1] - np.argmax(nz[:, ::-1], axis=1), 0)
    return last


def history(C: np.ndarray, B: np.ndarray, cut: np.ndarray, P: np.ndarray, n: int) -> np.ndarray:
    """``sum_{L=1}^{n} w_L p^_{n-L}`` on the xi grid (the part of ``I(xi, t_n)`` known before
    step ``n`` is solved); ``w_L = C[L]`` except ``w_n = B[n-1]`` for the initial level.

    Parameters
    ----------
    P : ndarray, shape (>= n, K)
        Transforms of the stored levels ``p^_0 .. p^_{n-1}``.
    """
    K = P.shape[1]
    out = np.zeros(K)
    for L in range(1, n):
        k = cut[L]
        if k == 0:
            break
        out[:k] += C[L, :k] * P[n - L, :k]
    k = cutoffs(B[n - 1 : n])[0]
    if k:
        out[:k] += B[n - 1, :k] * P[0, :k]
    return out
