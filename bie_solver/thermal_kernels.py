"""Thermal influence coefficients of a uniformly heated ring over a time interval.

With ``u = t - tau`` the time since heating, the two coefficient families are the
defining integrals (docs/formulation.md; ``rho = |r - s|``)

    c(r; a_in, a_out; u1, u2) = ∫_{u1}^{u2} ∫∫_{a_in<|s|<a_out} Phi(rho^2 / (4 u)) dA du / u
    d(r; a_in, a_out; u1, u2) = ∫_{u1}^{u2} ∫∫_{a_in<|s|<a_out} exp(-rho^2 / (4 u)) dA du / u^(3/2)

so that the thermal displacement term of the contact equation is ``c_T sum p c`` and the
surface temperature is ``T = (2 / (3 pi^(3/2))) sum p d``.  The current time interval is
``u1 = 0``; the self-ring (``a_in < r < a_out``) carries the integrable singularity.

Route (instead of the paper's series, whose alternating powers of ``A^2`` cancel
catastrophically for ``A = a / (2 sqrt(u)) >> 1``):

1. Time integral in closed form through ``Psi(y) = ∫_y^inf Phi(x) dx / x``: the point
   kernel is ``G(rho) = Psi(rho^2/(4 u2)) - Psi(rho^2/(4 u1))`` (substitute
   ``x = rho^2 / (4 u)``).  ``Psi`` is tabulated once (series below ``y = 4``,
   octave-wise Chebyshev above, five-term asymptotics beyond ``4 * 2^30``; relative
   accuracy about 1e-14).
2. Radial integral in closed form in polar coordinates ``(rho, phi)`` centred on the field
   point: ``Phi = -2 d/dx [exp(-x/2) I0(x/2)]`` gives the primitive
   ``W_u(rho) = ∫_0^rho Psi(rho'^2/(4u)) rho' drho' = 2u [y Psi(y) + 2 (1 - i0e(y/2))]``,
   ``y = rho^2/(4u)``; for the temperature
   ``V_u(rho) = 4 sqrt(u) (1 - e^{-w^2}) + 2 sqrt(pi) rho erfc(w)``, ``w = rho / (2 sqrt(u))``.
3. The remaining angular integral over the rays leaving the field point is smooth and is
   done by composite Gauss-Legendre graded towards the nearest-edge direction and the
   tangent direction (the only near-singular places; their width scales with the
   relative distance of ``r`` from the edge).

A disk ``|s| < a`` then gives ``∫_0^{2 pi} W(rho_exit(phi)) dphi`` for ``r <= a`` and
``∫ [W(rho_far) - W(rho_near)] dphi`` for ``r > a``; a ring is the difference of two disks.
The constant far-field value of ``W`` is subtracted analytically to avoid cancellation.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import erfcx, i0e, i1e

__all__ = [
    "phi",
    "psi",
    "disp_coefficient",
    "temp_coefficient",
    "disp_disk",
    "temp_disk",
    "disp_ring_matrix",
    "temp_ring_matrix",
]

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


# ---------------------------------------------------------------- angular quadrature
_GRADE = 0.5  # geometric ratio of the panels towards a graded end
_GRADE_EXTRA = 2  # levels beyond the relative distance delta of the field point to the edge
_GL_POINTS = 8  # Gauss-Legendre points per panel


@lru_cache(maxsize=64)
def _graded_rule(levels: int, left: bool, right: bool, m: int = _GL_POINTS, q: float = _GRADE):
    """Composite Gauss-Legendre on [0, 1], graded geometrically (ratio ``q``) to the ends."""
    g = q ** np.arange(1, levels + 1)
    if left and right:
        edges = np.unique(np.concatenate([[0.0, 0.5, 1.0], 0.5 * g, 1.0 - 0.5 * g]))
    elif left:
        edges = np.unique(np.concatenate([[0.0, 1.0], g]))
    elif right:
        edges = np.unique(np.concatenate([[0.0, 1.0], 1.0 - g]))
    else:
        edges = np.array([0.0, 1.0])
    x, w = np.polynomial.legendre.leggauss(m)
    e = np.asarray(edges)
    h = np.diff(e)
    nodes = (e[:-1, None] + 0.5 * h[:, None] * (x[None, :] + 1.0)).ravel()
    weights = (0.5 * h[:, None] * w[None, :]).ravel()
    return nodes, weights


def _disk(r, a, wfun):
    """Disk integral ``∫∫_{|s|<a} G(|r - s|) dA`` split as ``2 pi w_inf * inside + var``.

    ``G`` has the radial primitive ``W(rho) = w_inf + wfun(rho)`` (``wfun -> 0`` far away);
    ``r``, ``a`` are 1-D arrays of equal length and ``wfun(rho, entry)`` evaluates
    ``W - w_inf`` at the flat node array ``rho`` belonging to the entries ``entry``.
    Returns the boolean ``inside`` (r <= a) and ``var``; keeping the constant apart lets a
    ring (a difference of two disks) cancel it exactly.  All quadrature nodes of all
    entries are gathered first and ``wfun`` is called once.
    """
    ins = (r <= a) & (a > 0)
    outs = (r > a) & (a > 0)
    delta = np.abs(a - r) / np.maximum(np.maximum(a, r), 1e-300)
    cap = int(np.ceil(40.0 / np.log2(1.0 / _GRADE)))  # smallest panel ~ 1e-12
    safe = np.where(delta > 0, delta, 1.0)
    lv = np.where(delta > 0, np.ceil(np.log(1.0 / safe) / np.log(1.0 / _GRADE)) + _GRADE_EXTRA, cap)
    lv = np.clip(lv, 2, cap).astype(int)
    rhos, weights, owners = [], [], []
    for level in np.unique(lv[ins | outs]):
        sel = np.flatnonzero(ins & (lv == level))
        if sel.size:
            ri, ai = r[sel][:, None], a[sel][:, None]
            # phi in [0, pi/2] graded at both ends (nearest edge at 0, tangent-like at
            # pi/2), phi in [pi/2, pi] graded at pi/2 only; factor 2 for phi in [pi, 2 pi]
            x1, w1 = _graded_rule(int(level), True, True)
            x2, w2 = _graded_rule(int(level), True, False)
            ph = np.concatenate([0.5 * np.pi * x1, 0.5 * np.pi * (1.0 + x2)])
            wt = np.pi * np.concatenate([w1, w2])
            sphi, cphi = np.sin(ph)[None, :], np.cos(ph)[None, :]
            rho = -ri * cphi + np.sqrt(np.maximum(ai * ai - (ri * sphi) ** 2, 0.0))
            rhos.append(rho.ravel())
            weights.append(np.broadcast_to(wt, rho.shape).ravel())
            owners.append(np.repeat(sel, ph.size))
        sel = np.flatnonzero(outs & (lv == level))
        if sel.size:
            ro, ao = r[sel][:, None], a[sel][:, None]
            x, w = _graded_rule(int(level), True, True)
            ps = 0.5 * np.pi * x[None, :]
            cps, sps = np.cos(ps), np.sin(ps)
            rc = np.sqrt(ro * ro - (ao * sps) ** 2)  # r cos(phi), sin(phi) = (a/r) sin(psi)
            wj = np.pi * w[None, :] * ao * cps / rc  # 2 * (pi/2) w * Jacobian
            for sign, rho in ((1.0, rc + ao * cps), (-1.0, rc - ao * cps)):
                rhos.append(rho.ravel())
                weights.append((sign * wj).ravel())
                owners.append(np.repeat(sel, x.size))
    var = np.zeros(r.shape)
    if rhos:
        rho = np.concatenate(rhos)
        own = np.concatenate(owners)
        val = wfun(rho, own) * np.concatenate(weights)
        var = np.bincount(own, weights=val, minlength=r.size)
    return ins, var


def _prep(r, a_in, a_out, u1, u2):
    r, a_in, a_out, u1, u2 = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (r, a_in, a_out, u1, u2))
    )
    return r.shape, [v.ravel() for v in (r, a_in, a_out, u1, u2)]


def _pair(fun, u1, u2):
    """``W_{u2} - W_{u1}`` at flat nodes owned by ``entry`` (u1 = 0 terms skipped)."""

    def wf(rho, entry):
        out = fun(rho, u2[entry])
        v1 = u1[entry]
        if np.any(v1 > 0):
            out = out - fun(rho, v1)
        return out

    return wf


def _wf_disp(u1, u2):
    return _pair(_w_disp, u1, u2)


def _wf_temp(u1, u2):
    return _pair(_v_temp, u1, u2)


def _winf_disp(u1, u2):
    return 4.0 * (u2 - u1)


def _winf_temp(u1, u2):
    return 4.0 * (np.sqrt(u2) - np.sqrt(u1))


def _disk_family(r, a, u1, u2, wf, winf):
    shape, (r, _, a, u1, u2) = _prep(r, 0.0, a, u1, u2)
    ins, var = _disk(r, a, wf(u1, u2))
    return (2.0 * np.pi * winf(u1, u2) * ins + var).reshape(shape)


def _ring_family(r, a_in, a_out, u1, u2, wf, winf):
    shape, (r, a_in, a_out, u1, u2) = _prep(r, a_in, a_out, u1, u2)
    f = wf(u1, u2)
    ins2, var2 = _disk(r, a_out, f)
    ins1, var1 = _disk(r, a_in, f)
    const = 2.0 * np.pi * winf(u1, u2) * (ins2.astype(float) - ins1)
    return (const + (var2 - var1)).reshape(shape)


def disp_disk(r, a, u1, u2):
    """``∫_{u1}^{u2} ∫∫_{|s|<a} Phi(rho^2/(4u)) dA du/u`` (units a_cr^2); broadcasts."""
    return _disk_family(r, a, u1, u2, _wf_disp, _winf_disp)


def temp_disk(r, a, u1, u2):
    """``∫_{u1}^{u2} ∫∫_{|s|<a} exp(-rho^2/(4u)) dA du/u^(3/2)`` (units a_cr); broadcasts."""
    return _disk_family(r, a, u1, u2, _wf_temp, _winf_temp)


def disp_coefficient(r, a_in, a_out, u1, u2):
    """Displacement coefficient ``c`` of the ring ``[a_in, a_out]`` over ``u in [u1, u2]``.

    Parameters
    ----------
    r : array_like
        Field radius (>= 0), units ``a_cr``.
    a_in, a_out : array_like
        Ring radii, ``0 <= a_in < a_out``, units ``a_cr``.
    u1, u2 : array_like
        Time since heating at the interval ends, ``0 <= u1 < u2`` (units ``a_cr^2/k``);
        ``u1 = 0`` is the current interval.  All arguments broadcast.

    Returns
    -------
    ndarray
        ``c`` in units ``a_cr^2`` (relative accuracy about 1e-11, including the
        self-ring and the current interval).
    """
    return _ring_family(r, a_in, a_out, u1, u2, _wf_disp, _winf_disp)


def temp_coefficient(r, a_in, a_out, u1, u2):
    """Temperature coefficient ``d`` of the ring ``[a_in, a_out]`` over ``u in [u1, u2]``.

    Same arguments as :func:`disp_coefficient`; returns ``d`` in units ``a_cr``.
    """
    return _ring_family(r, a_in, a_out, u1, u2, _wf_temp, _winf_temp)


def _ring_matrix(r, edges, u1, u2, wf, winf):
    r = np.asarray(r, dtype=float).ravel()
    edges = np.asarray(edges, dtype=float).ravel()
    R, A = np.meshgrid(r, edges, indexing="ij")
    U1, U2 = np.full(R.size, float(u1)), np.full(R.size, float(u2))
    ins, var = _disk(R.ravel(), A.ravel(), wf(U1, U2))
    ins = ins.reshape(R.shape).astype(float)
    var = var.reshape(R.shape)
    return 2.0 * np.pi * winf(float(u1), float(u2)) * np.diff(ins, axis=1) + np.diff(var, axis=1)


def disp_ring_matrix(r, edges, u1, u2):
    """Matrix ``C[k, i] = disp_coefficient(r[k], edges[i], edges[i+1], u1, u2)``.

    Each disk integral is computed once (rings are differences of consecutive disks).
    """
    return _ring_matrix(r, edges, u1, u2, _wf_disp, _winf_disp)


def temp_ring_matrix(r, edges, u1, u2):
    """Matrix ``D[k, i] = temp_coefficient(r[k], edges[i], edges[i+1], u1, u2)``."""
    return _ring_matrix(r, edges, u1, u2, _wf_temp, _winf_temp)
