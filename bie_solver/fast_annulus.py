"""Chebyshev basis of the fast scheme on an annular contact ``b <= r <= a`` (``b > 0``).

With the map ``s(x) = b + (a - b) g(u)``, ``u = (1+x)/2``, ``g = (e^{lam u} - 1)/(e^lam - 1)``,
``lam = ln(1 + (a-b)/(4b))`` (nodes graded towards the inner edge, whose length scale is
``b``: a hole that has just opened is small) the pressure is
``p(s) = G(x) / (s'(x) sqrt(1 - x^2))``, ``G`` a polynomial of degree ``Q - 1`` held by its
values at the ``Q`` Chebyshev points ``x_j = cos((2j-1) pi / (2Q))``.  The edge coefficients
(stress-intensity-like) are ``G(+1)`` (outer edge) and ``G(-1)`` (inner edge); smooth edges
need both to vanish.

Boussinesq operator at a point ``r`` inside ``(b, a)``: the ring kernel
``L(r,s) = (2s/(r+s)) K(m)`` is split exactly as ``A(r,s) ln|r-s| + R(r,s)`` with
``A = -(4 s / (pi (r+s))) K(m1)``, ``m1 = ((r-s)/(r+s))^2`` (the logarithmic part of
``K(m) = -(1/pi) K(m1) ln m1 + analytic``); ``R`` is analytic and integrated by Gauss-Chebyshev,
``ln|r - s(x)| = ln|y - x| + ln D`` with the (smooth, positive) divided difference ``D`` of
the map; ``A G`` is expanded in Chebyshev polynomials and integrated against ``ln|y - x|``
in closed form (``int T_n(x) ln|y - x| / sqrt(1-x^2) dx = -(pi/n) T_n(y)``, ``n >= 1``;
``-pi ln 2``, ``n = 0``).  Points outside ``[b, a]`` (gap checks) use dense Gauss-Chebyshev.
Hankel transforms use dense Gauss-Chebyshev of the interpolated ``G``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import special as sp

from . import hankel as hk


@lru_cache(maxsize=256)
def cheb_nodes(Q: int) -> np.ndarray:
    """Chebyshev points of the first kind, descending from near +1 (read-only, cached:
    every operator of every level uses the same few sizes)."""
    j = np.arange(1, Q + 1)
    x = np.cos((2 * j - 1) * np.pi / (2 * Q))
    x.flags.writeable = False
    return x


def colloc_nodes(Q: int) -> np.ndarray:
    """Zeros of ``U_Q`` (interior, interlaced with :func:`cheb_nodes` for even ``Q``)."""
    i = np.arange(1, Q + 1)
    return np.cos(i * np.pi / (Q + 1))


@lru_cache(maxsize=64)
def coef_matrix(Q: int) -> np.ndarray:
    """Node values -> Chebyshev coefficients ``g_n`` (``G = sum g_n T_n``); read-only,
    one per ``Q`` for the run (every operator of a level applies it)."""
    x = cheb_nodes(Q)
    n = np.arange(Q)
    Cm = (2.0 / Q) * np.cos(np.outer(n, np.arccos(x)))
    Cm[0] /= 2
    Cm.flags.writeable = False
    return Cm


def interp_matrix(Q: int, y: np.ndarray) -> np.ndarray:
    """Node values -> values of the interpolant at ``y in [-1, 1]``."""
    y = np.clip(np.asarray(y, dtype=float), -1.0, 1.0)
    T = np.cos(np.outer(np.arccos(y), np.arange(Q)))
    return T @ coef_matrix(Q)


def edge_rows(Q: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows giving ``G(+1)`` and ``G(-1)`` from the node values."""
    Cm = coef_matrix(Q)
    n = np.arange(Q)
    return np.ones(Q) @ Cm, ((-1.0) ** n) @ Cm


def _log_weights(Q: int, y: np.ndarray) -> np.ndarray:
    """``W[i, j]``: ``int F(x) ln|y_i - x| / sqrt(1-x^2) dx = sum_j W_ij F(x_j)``."""
    y = np.asarray(y, dtype=float)
    n = np.arange(Q)
    mom = np.empty((y.size, Q))
    inside = np.abs(y) <= 1
    Ty = np.cos(np.outer(np.arccos(np.clip(y, -1, 1)), n))
    nn = np.maximum(n, 1)
    mom[inside] = -np.pi / nn * Ty[inside]
    mom[inside, 0] = -np.pi * math.log(2.0)
    out = ~inside
    if out.any():
        yo = y[out]
        z = yo - np.sign(yo) * np.sqrt(yo * yo - 1)
        mom[out] = -np.pi / nn * z[:, None] ** n[None, :]
        mom[out, 0] = np.pi * (np.log(np.abs(yo) + np.sqrt(yo * yo - 1)) - math.log(2.0))
    return mom @ coef_matrix(Q)


def ring_kernel(r, s):
    """``L(r, s) = (2 s/(r+s)) K(m)``, via ``ellipkm1`` (accurate as ``s -> r``)."""
    return 2 * s / (r + s) * sp.ellipkm1(((r - s) / (r + s)) ** 2)


class Map:
    """``s(x)`` on ``[b, a]``, its derivative and inverse (see the module docstring).

    ``ell`` is the length scale at the inner edge (default ``b``, the distance to the
    axis): next to a narrow hole between two intervals it is the hole's width, on which
    the pressure near the edge varies."""

    def __init__(self, a: float, b: float, ell: float | None = None):
        self.a, self.b = a, b
        self.lam = min(4.0, math.log1p((a - b) / (4.0 * (b if ell is None else min(b, ell)))))
        self.em1 = math.expm1(self.lam)

    def s(self, x):
        u = (1 + np.asarray(x, float)) / 2
        return self.b + (self.a - self.b) * np.expm1(self.lam * u) / self.em1

    def ds(self, x):
        u = (1 + np.asarray(x, float)) / 2
        return (self.a - self.b) * self.lam * np.exp(self.lam * u) / (2 * self.em1)

    def inv(self, r):
        u = np.log1p((np.asarray(r, float) - self.b) * self.em1 / (self.a - self.b)) / self.lam
        return 2 * u - 1

    def max_ds(self):
        return float(self.ds(1.0))


#: |y - x| below which elastic_inside takes log(|r - s| / |y - x|) from the map: the direct
#: difference of logs has a relative error of about 1e-16 / |y - x| (2e-10 here)
NEAR_NODE = 1e-6


def elastic_inside(Q: int, a: float, b: float, r: np.ndarray, ell=None) -> np.ndarray:
    """Boussinesq displacement at ``b < r < a`` of the node-value basis, shape (len(r), Q)."""
    mp = Map(a, b, ell)
    x = cheb_nodes(Q)
    s = mp.s(x)
    r = np.asarray(r, dtype=float)
    y = mp.inv(r)
    R_, S_ = np.meshgrid(r, s, indexing="ij")
    m1 = ((R_ - S_) / (R_ + S_)) ** 2
    A = -(4 * S_ / (np.pi * (R_ + S_))) * sp.ellipk(m1)
    Lk = 2 * S_ / (R_ + S_) * sp.ellipkm1(m1)
    dyx = y[:, None] - x[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        lnrs = np.log(np.abs(R_ - S_))
        lnD = lnrs - np.log(np.abs(dyx))
        Rr = Lk - A * lnrs
    # A collocation radius at (or within a few ulps of) a node, which happens at large a0:
    # r - s is exact there but y = inv(r) is not, so the log of |r - s| / |y - x| is lost
    # (-inf - -inf at a hit).  The map gives it without the difference:
    # (s(y) - s(x)) / (y - x) = s'(x) expm1(z) / z, z = lam (y - x) / 2.  At a hit Lk ~
    # ln(8 s / |r - s|) and A -> -1 cancel the log in Rr, whose limit is ln(8 s).
    ii, jj = np.nonzero(np.abs(dyx) < NEAR_NODE)
    if ii.size:
        z = 0.5 * mp.lam * dyx[ii, jj]
        ratio = np.ones_like(z)
        nz = z != 0
        ratio[nz] = np.expm1(z[nz]) / z[nz]
        lnD[ii, jj] = np.log(mp.ds(x[jj]) * ratio)
    hit = ~np.isfinite(Rr) & (R_ == S_)
    Rr[hit] = np.log(8.0 * S_[hit])
    W = _log_weights(Q, y)  # (len(r), Q) acting on F = A G
    # int G L / sqrt = int (A G) ln|y-x| + int G (A ln D + R)
    return (W * A + (np.pi / Q) * (A * lnD + Rr)) / np.pi


def elastic_outside(
    Q: int, a: float, b: float, r: np.ndarray, Qf: int = 600, ell=None
) -> np.ndarray:
    """Boussinesq displacement at ``r`` outside ``[b, a]`` (dense Gauss-Chebyshev)."""
    xf, Im = gauss_chebyshev(Q, Qf)
    sf = Map(a, b, ell).s(xf)
    Lk = ring_kernel(np.asarray(r, float)[:, None], sf[None, :])
    return (1 / Qf) * Lk @ Im


def transform(Q: int, a: float, b: float, xi: np.ndarray, Qf: int, ell=None) -> np.ndarray:
    """Hankel transforms of the node-value basis at ``xi``, shape (len(xi), Q).

    ``Qf`` is the quadrature size for the largest ``xi``; smaller ``xi`` need fewer points
    (:func:`q_points` grows linearly with ``xi``), so the xi range is cut into bands, each
    integrated with the size its own largest ``xi`` needs (rounded up to a multiple of 32,
    whose interpolation matrices are cached).  The J0 evaluations dominate the cost of an
    annulus level; the bands halve them."""
    xi = np.asarray(xi, dtype=float)
    out = np.empty((xi.size, Q))
    if xi.size == 0:
        return out
    mp = Map(a, b, ell)
    order = np.argsort(xi, kind="stable")
    xs = xi[order]
    for idx in np.array_split(np.arange(xs.size), min(N_BANDS, xs.size)):
        q = min(Qf, _round_up(q_points(float(xs[idx[-1]]), a, b, Q, ell)))
        xf, Im = gauss_chebyshev(Q, q)
        sf = mp.s(xf)
        Jq = hk.j0_outer(xs[idx], sf)
        Jq *= (sf * np.pi / q)[None, :]
        out[order[idx]] = Jq @ Im
    return out


#: xi bands of :func:`transform`
N_BANDS = 8


def _round_up(q: int, step: int = 32) -> int:
    return int(step * math.ceil(q / step))


@lru_cache(maxsize=256)
def gauss_chebyshev(Q: int, Qf: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Chebyshev nodes of size ``Qf`` and the interpolation matrix onto them."""
    xf = cheb_nodes(Qf)
    Im = interp_matrix(Q, xf)
    xf.flags.writeable = False
    Im.flags.writeable = False
    return xf, Im


def load_row(Q: int, a: float, b: float, ell=None) -> np.ndarray:
    """``2 pi int p s ds`` of the node-value basis (Gauss-Chebyshev)."""
    s = Map(a, b, ell).s(cheb_nodes(Q))
    return 2 * np.pi * (np.pi / Q) * s


def pressure(G: np.ndarray, a: float, b: float, r: np.ndarray, ell=None) -> np.ndarray:
    """``p(r)``; zero outside ``(b, a)``."""
    r = np.asarray(r, dtype=float)
    out = np.zeros_like(r)
    mp = Map(a, b, ell)
    inside = (r > b) & (r < a)
    y = mp.inv(r[inside])
    out[inside] = interp_matrix(G.size, y) @ G / (np.sqrt(1 - y * y) * mp.ds(y))
    return out


def q_points(xi_max: float, a: float, b: float, Q: int, ell=None) -> int:
    """Dense quadrature size resolving ``J0(xi s(x))`` over the annulus.

    In ``x = cos(theta)`` the integrand is a trigonometric series of bandwidth about
    ``xi max|s'| + Q``, which ``Qf`` Gauss-Chebyshev points integrate exactly up to
    ``2 Qf``: measured, ``Qf = 0.45 xi max|s'| + Q/2 + 8`` is still at round-off
    (2e-15 relative against 6000 points for b/a from 0.005 to 0.9) and ``0.4 xi max|s'|``
    is not (4e-9); the rule below keeps a factor 1.3 above that.
    """
    return int(max(2 * Q, 0.6 * xi_max * Map(a, b, ell).max_ds() + Q // 2 + 24))
