"""Point kernels of the thermal influence coefficients (:mod:`bie_solver.thermal_kernels`,
steps 1 and 2 of its route): ``Phi`` (:func:`phi`), its time integral ``Psi`` (:func:`psi`,
tabulated once: series below ``y = 4``, octave-wise Chebyshev above, five-term asymptotics
beyond ``4 * 2^30``; relative accuracy about 1e-14), and the radial primitives ``W_u`` and
``V_u`` of the displacement and the temperature, less their far-field values.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import erfcx, i0e, i1e

__all__ = ["phi", "psi"]

_SQRT_PI = np.sqrt(np.pi)
_Y_SERIES = 4.0  # Psi by its power series below this argument
_N_OCT = 30  # Chebyshev octaves [4 * 2^k, 4 * 2^(k+1)], k < _N_OCT
_CHEB_DEG = 24


_PHI_ASYM = np.array([1.0, 0.75, 1.40625, 4.1015625, 16.1501884])  # coefficients of x^-k
_PHI_X_ASYM = 2000.0


def phi(x):
    """Kummer function ``Phi(x) = M(3/2, 2, -x) = exp(-x/2) [I0(x/2) - I1(x/2)]`` (x >= 0).

    Above ``x = 2000`` the difference of the scaled Bessel functions cancels (it is
    ``O(x^-3/2)`` against terms ``O(x^-1/2)``), so the asymptotic series
    ``(pi x)^(-1/2) sum_k c_k x^-k`` (from Hankel's expansions of ``I0``, ``I1``) is used.
    """
    x = np.asarray(x, dtype=float)
    out = np.empty(x.shape)
    small = x < _PHI_X_ASYM
    z = 0.5 * x[small]
    out[small] = i0e(z) - i1e(z)
    xb = x[~small]
    ib = 1.0 / xb
    out[~small] = np.polynomial.polynomial.polyval(
        ib, np.concatenate([[0.0], _PHI_ASYM])
    ) / np.sqrt(np.pi * xb)
    return out


def _series_coeffs(nterms: int = 48) -> np.ndarray:
    """Coefficients ``e_n`` with ``E(y) = ∫_0^y (Phi(x) - 1) dx / x = sum_n e_n y^n``."""
    t, out = 1.0, np.zeros(nterms + 1)
    for n in range(1, nterms + 1):
        t *= (0.5 + n) / ((1.0 + n) * n)  # t_n = (3/2)_n / ((2)_n n!)
        out[n] = t * (-1.0) ** n / n
    return out


_E_COEF = _series_coeffs()


def _E_series(y: np.ndarray) -> np.ndarray:
    return np.polynomial.polynomial.polyval(y, _E_COEF)


def _psi_asym(y):
    # Phi(x) ~ (pi x)^(-1/2) sum_k c_k x^-k  =>  Psi(y) ~ pi^(-1/2) sum_k c_k y^(-k-1/2)/(k+1/2)
    k = np.arange(1, _PHI_ASYM.size + 1)
    iy = 1.0 / np.asarray(y, dtype=float)
    coef = np.concatenate([[0.0], _PHI_ASYM / (k + 0.5)])
    return np.polynomial.polynomial.polyval(iy, coef) * np.sqrt(iy) / _SQRT_PI


@lru_cache(maxsize=1)
def _psi_table():
    """Chebyshev coefficients of ``y^(3/2) Psi(y)`` per octave in ``ln y`` and ``C_Psi``."""
    gx, gw = np.polynomial.legendre.leggauss(40)
    lo = np.log(_Y_SERIES) + np.log(2.0) * np.arange(_N_OCT)  # octave lower ends (ln y)
    hi = lo + np.log(2.0)
    y_top = np.exp(hi[-1])

    def integral(s0, s1):
        """∫_{s0}^{s1} Phi(e^s) ds, vectorised over s0, s1 (one GL panel each)."""
        s0, s1 = np.asarray(s0, float), np.asarray(s1, float)
        s = 0.5 * (s1 + s0)[..., None] + 0.5 * (s1 - s0)[..., None] * gx
        return 0.5 * (s1 - s0) * (gw * phi(np.exp(s))).sum(-1)

    # Psi at the octave upper ends: asymptotic tail plus whole octaves above
    octave = integral(lo, hi)
    psi_hi = _psi_asym(y_top) + np.concatenate([np.cumsum(octave[::-1])[::-1][1:], [0.0]])
    k = np.arange(_CHEB_DEG)
    xc = np.cos(np.pi * (k + 0.5) / _CHEB_DEG)  # Chebyshev nodes
    s_nodes = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * xc[None, :]
    psi_nodes = psi_hi[:, None] + integral(s_nodes, np.broadcast_to(hi[:, None], s_nodes.shape))
    g = np.exp(1.5 * s_nodes) * psi_nodes
    coef = np.array(
        [np.polynomial.chebyshev.chebfit(xc, g[i], _CHEB_DEG - 1) for i in range(_N_OCT)]
    )
    psi4 = psi_hi[0] + integral(np.log(_Y_SERIES), hi[0])
    c_psi = psi4 + np.log(_Y_SERIES) + _E_series(np.array(_Y_SERIES))
    return coef, lo[0], y_top, float(c_psi)


def psi(y):
    """``Psi(y) = ∫_y^inf Phi(x) dx / x`` for ``y > 0`` (``+inf`` at 0), vectorised.

    Relative accuracy about 1e-14 (series for ``y <= 4``; Chebyshev in ``ln y`` per octave
    up to ``4 * 2^30``; asymptotic ``(2/3 + 0.3/y + ...) y^(-3/2) / sqrt(pi)`` beyond).
    """
    y = np.asarray(y, dtype=float)
    coef, s_lo, y_top, c_psi = _psi_table()
    out = np.empty(y.shape)
    small = y <= _Y_SERIES
    with np.errstate(divide="ignore"):
        out[small] = -np.log(y[small]) + c_psi - _E_series(y[small])
    big = y >= y_top
    out[big] = _psi_asym(y[big])
    mid = ~(small | big)
    if mid.any():
        s = np.log(y[mid])
        pos = (s - s_lo) / np.log(2.0)
        idx = np.minimum(pos.astype(int), _N_OCT - 1)
        xl = 2.0 * (pos - idx) - 1.0
        val = np.empty(s.shape)
        order = np.argsort(idx, kind="stable")
        bounds = np.searchsorted(idx[order], np.arange(_N_OCT + 1))
        for k in range(_N_OCT):  # one Clenshaw sweep per octave present
            if bounds[k + 1] > bounds[k]:
                sel = order[bounds[k] : bounds[k + 1]]
                val[sel] = np.polynomial.chebyshev.chebval(xl[sel], coef[k])
        out[mid] = val * y[mid] ** -1.5
    return out


# ---------------------------------------------------------------- radial primitives
_OMEGA_DEG_SMALL, _OMEGA_DEG_LARGE = 36, 56


@lru_cache(maxsize=1)
def _omega_table():
    """Chebyshev coefficients of ``omega(y) = 2 [y Psi(y) - 2 i0e(y/2)]``.

    ``omega + 2 y ln y`` is entire: one expansion in ``y`` on [0, 4]; above 4
    ``sqrt(y) omega(y)`` is smooth in ``z = 2 / sqrt(y)`` on (0, 1]: one expansion in ``z``.
    Built from :func:`psi` (relative accuracy of omega about 3e-14).
    """
    cheb = np.polynomial.chebyshev
    k = np.arange(_OMEGA_DEG_SMALL + 1)
    xs = np.cos(np.pi * (k + 0.5) / (_OMEGA_DEG_SMALL + 1))
    ys = 2.0 * (xs + 1.0)
    small = cheb.chebfit(xs, _omega_exact(ys) + 2.0 * ys * np.log(ys), _OMEGA_DEG_SMALL)
    k = np.arange(_OMEGA_DEG_LARGE + 1)
    xl = np.cos(np.pi * (k + 0.5) / (_OMEGA_DEG_LARGE + 1))
    yl = 4.0 / (0.5 * (xl + 1.0)) ** 2
    large = cheb.chebfit(xl, np.sqrt(yl) * _omega_exact(yl), _OMEGA_DEG_LARGE)
    return small, large


def _omega_exact(y):
    y = np.asarray(y, dtype=float)
    return 2.0 * (y * psi(y) - 2.0 * i0e(0.5 * y))


def _omega(y):
    """``omega(y) = 2 [y Psi(y) - 2 i0e(y/2)]`` for ``y >= 0`` (``omega(0) = -4``)."""
    small, large = _omega_table()
    y = np.asarray(y, dtype=float)
    shape = y.shape
    y = y.ravel()
    out = np.empty(y.shape)
    s = y <= 4.0
    ys = y[s]
    with np.errstate(divide="ignore", invalid="ignore"):
        ylny = np.where(ys > 0, ys * np.log(np.where(ys > 0, ys, 1.0)), 0.0)
    out[s] = _chebval_chunked(0.5 * ys - 1.0, small) - 2.0 * ylny
    yb = y[~s]
    sq = np.sqrt(yb)
    out[~s] = _chebval_chunked(4.0 / sq - 1.0, large) / sq
    return out.reshape(shape)


def _chebval_chunked(x, c, chunk: int = 16384):
    # Clenshaw on cache-sized pieces: on long arrays numpy's chebval is memory bound
    out = np.empty(x.shape)
    for i in range(0, x.size, chunk):
        out[i : i + chunk] = np.polynomial.chebyshev.chebval(x[i : i + chunk], c)
    return out


def _w_disp(rho, u):
    """``W_u(rho) - 4 u = u omega(rho^2 / (4u))``: displacement primitive minus its
    far-field value (0 for u = 0).  ``u`` broadcasts against ``rho``."""
    rho = np.asarray(rho, dtype=float)
    u = np.asarray(u, dtype=float)
    pos = u > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.where(pos, rho * rho / (4.0 * np.where(pos, u, 1.0)), 0.0)
    return np.where(pos, u * _omega(y), 0.0)


def _v_temp(rho, u):
    """``V_u(rho) - 4 sqrt(u)``: temperature primitive minus its far-field value (0 for u = 0)."""
    rho = np.asarray(rho, dtype=float)
    u = np.asarray(u, dtype=float)
    su = np.sqrt(u)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = rho / (2.0 * su)
        out = -4.0 * su * np.exp(-w * w) * (1.0 - _SQRT_PI * w * erfcx(w))
    return np.where(u > 0, out, 0.0)
