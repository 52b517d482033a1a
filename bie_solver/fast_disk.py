"""Legendre basis of the fast scheme on a contact disk ``r <= a`` (closed forms).

With ``w = sqrt(1 - r^2/a^2)`` the basis is ``phi_k(r) = P_{2k}(w) / w``, ``k = 0..M-1``:
every ``q(r^2) / sqrt(1 - r^2/a^2)`` with ``q`` a polynomial of degree ``M - 1`` in ``r^2``.
Three closed forms make it the natural basis (each checked against quadrature in the tests):

* Boussinesq, inside: ``(1/(2 pi)) int int phi_k dA / rho = a (pi/2) P_{2k}(0)^2 P_{2k}(w_r)``
  -- the elastic operator is diagonal (Galin / Popov); outside (``rho = r/a > 1``) it is a
  Weber-Schafheitlin integral, ``a (-1)^k P_{2k}(0) (sqrt(pi)/2) G(k+1/2) /
  (rho^{2k+1} G(1/2-k) G(2k+3/2)) 2F1(k+1/2, k+1/2; 2k+3/2; 1/rho^2)``;
* Hankel transform: ``phi_k^(xi) = a^2 (-1)^k P_{2k}(0) j_{2k}(a xi)`` (spherical Bessel);
* load: ``2 pi int phi_k r dr = 2 pi a^2 delta_{k0}``.

The square-root edge coefficient (stress-intensity-like) of ``p = sum c_k phi_k`` is
``lim_{r->a} p w = sum_k c_k P_{2k}(0)``; the smooth-edge condition sets it to zero.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import special as sp


def p2k0(M: int) -> np.ndarray:
    """``P_{2k}(0)`` for ``k = 0..M-1``."""
    k = np.arange(M)
    return sp.eval_legendre(2 * k, 0.0)


def legendre_even(M: int, w: np.ndarray) -> np.ndarray:
    """``P_{2k}(w)``, shape ``(len(w), M)``."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    return sp.eval_legendre(2 * np.arange(M)[None, :], w[:, None])


@lru_cache(maxsize=64)
def collocation_w(M: int) -> np.ndarray:
    """Collocation abscissae in ``w``: the positive Gauss-Legendre nodes of degree ``2M``."""
    x, _ = np.polynomial.legendre.leggauss(2 * M)
    out = np.sort(x[x > 0])
    out.flags.writeable = False
    return out


@lru_cache(maxsize=64)
def _lead(M: int) -> np.ndarray:
    """``1 / (2n+1)!!`` for ``n = 2k``, ``k < M`` (leading power-series coefficients)."""
    return np.array([1.0 / sp.factorial2(4 * k + 1) for k in range(M)])


def elastic_inside(M: int, w: np.ndarray) -> np.ndarray:
    """Boussinesq displacement of ``phi_k`` at ``w`` inside the disk, per unit ``a``."""
    return (np.pi / 2) * p2k0(M)[None, :] ** 2 * legendre_even(M, w)


def elastic_outside(M: int, rho: np.ndarray) -> np.ndarray:
    """Boussinesq displacement of ``phi_k`` at ``rho = r/a > 1``, per unit ``a``."""
    rho = np.atleast_1d(np.asarray(rho, dtype=float))
    k = np.arange(M)[None, :]
    x = rho[:, None]
    coef = (
        (-1.0) ** k
        * p2k0(M)[None, :]
        * (np.sqrt(np.pi) / 2)
        * sp.gamma(k + 0.5)
        / (sp.gamma(0.5 - k) * sp.gamma(2 * k + 1.5))
    )
    return coef * x ** (-(2 * k + 1)) * sp.hyp2f1(k + 0.5, k + 0.5, 2 * k + 1.5, 1.0 / x**2)


def transform(M: int, eta: np.ndarray) -> np.ndarray:
    """``(-1)^k P_{2k}(0) j_{2k}(eta)`` (Hankel transform per ``a^2`` at ``eta = a xi``),
    shape ``(len(eta), M)``."""
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    sg = (-1.0) ** np.arange(M) * p2k0(M)
    N = 2 * M - 1  # highest order needed is 2M - 2
    out = np.empty((eta.size, M))
    big = eta > N + 5.0  # upward recurrence is stable for x > n
    x = eta[big]
    if x.size:
        res = np.empty((M, x.size))
        inv = 1.0 / x
        sn, cs = np.sin(x), np.cos(x)
        jm = sn * inv
        j = (sn * inv - cs) * inv
        res[0] = jm
        for n in range(1, N):
            jm, j = j, (2 * n + 1) * inv * j - jm
            if n % 2:
                res[(n + 1) // 2] = j
        out[big] = res.T
    small = ~big
    if small.any():
        out[small] = _sph_even_small(M, eta[small])
    return out * sg[None, :]


def _sph_even_small(M: int, x: np.ndarray) -> np.ndarray:
    """``j_{2k}(x)``, ``k < M``, for ``x <= 2M + 4``: power series below 1, Miller's downward
    recurrence normalised by ``sum (2n+1) j_n^2 = 1`` above (stable, vectorised).  The
    growth ``j_0 / j_{2M+45}`` reaches ``(4M+91)!!`` for small ``x``, beyond the double
    range from M = 41 on, so large values are rescaled as the recurrence goes (the
    normalisation removes the scale; :func:`_miller_even`)."""
    out = np.empty((x.size, M))
    tiny = x < 1.0
    xs = x[tiny]
    if xs.size:
        z = (-xs * xs / 2)[:, None]
        n = 2 * np.arange(M)[None, :]
        acc = np.ones((xs.size, M))
        term = np.ones((xs.size, M))
        for m in range(1, 12):
            term = term * z / (m * (2 * n + 2 * m + 1))
            acc += term
        out[tiny] = xs[:, None] ** n * _lead(M)[None, :] * acc
    xl = x[~tiny]
    if xl.size:
        out[~tiny] = _miller_even(M, xl)
    return out


def _miller_even(M: int, x: np.ndarray) -> np.ndarray:
    """``j_{2k}(x)``, ``k < M``, ``x >= 1``: Miller's downward recurrence from
    ``n = 2M + 45``, normalised by ``sum (2n+1) j_n^2 = 1``; values above ``1e150`` are
    rescaled by ``1e-150`` as the recurrence goes (the normalisation removes the scale).

    The arrays are short (the nodes with ``a xi <= 2M + 4``) and a disk level evaluates
    this at every secant iteration, so the per-order array operations count: the overflow
    test is skipped while a scalar bound of ``max |j_n|`` (``|j_{n-1}| <= (2n+1)/min(x)
    |j_n| + |j_{n+1}|``) says no value can exceed ``1e150``, which leaves every value
    bit for bit as with the test at every order.
    """
    nst = int(2 * M + 45)
    jp = np.zeros_like(x)
    j = np.full_like(x, 1e-150)
    norm = np.zeros_like(x)
    res = np.zeros((x.size, M))
    inv_min = 1.0 / float(np.min(x))
    bound, bound_p = 1e-150, 0.0  # bounds of max|j|, max|jp|
    for n in range(nst, 0, -1):
        # j holds j_n, jp holds j_{n+1}
        if n < 2 * M and n % 2 == 0:
            res[:, n // 2] = j
        norm += (2 * n + 1) * j * j
        j, jp = (2 * n + 1) / x * j - jp, j
        # (1 + 1e-12): covers the rounding of the recurrence and of inv_min (~1e-15 a step)
        bound, bound_p = ((2 * n + 1) * inv_min * bound + bound_p) * (1 + 1e-12), bound
        if bound > 1e150:
            big = np.abs(j) > 1e150
            if big.any():
                j[big] *= 1e-150
                jp[big] *= 1e-150
                norm[big] *= 1e-300
                res[big] *= 1e-150
            bound, bound_p = float(np.max(np.abs(j))), float(np.max(np.abs(jp)))
    res[:, 0] = j
    norm += j * j
    return res / np.sqrt(norm)[:, None]


def pressure(c: np.ndarray, a: float, r: np.ndarray) -> np.ndarray:
    """``p(r) = sum c_k P_{2k}(w)/w`` for ``r < a`` (0 outside)."""
    r = np.asarray(r, dtype=float)
    out = np.zeros_like(r)
    inside = r < a
    w = np.sqrt(1.0 - (r[inside] / a) ** 2)
    out[inside] = legendre_even(c.size, w) @ c / w
    return out


def edge_coefficient(c: np.ndarray) -> float:
    """``lim_{r -> a} p(r) w(r)``: zero for a smooth (square-root) edge."""
    return float(p2k0(c.size) @ c)


def hertz_coefficients(a0: float, M: int) -> np.ndarray:
    """Hertz pressure ``3/(2 pi a0^2) sqrt(1 - r^2/a0^2)`` in the basis (exact)."""
    p0 = 3.0 / (2 * np.pi * a0**2)
    c = np.zeros(M)
    c[0] = p0 / 3
    c[1] = 2 * p0 / 3
    return c
