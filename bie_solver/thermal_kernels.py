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

Steps 1 and 2 (the point kernels ``Phi``, ``Psi`` and the primitives) are in
:mod:`bie_solver.thermal_point`; this module integrates them over disks and rings.

A disk ``|s| < a`` then gives ``∫_0^{2 pi} W(rho_exit(phi)) dphi`` for ``r <= a`` and
``∫ [W(rho_far) - W(rho_near)] dphi`` for ``r > a``; a ring is the difference of two disks.
The constant far-field value of ``W`` is subtracted analytically to avoid cancellation.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .thermal_point import _v_temp, _w_disp, phi, psi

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
