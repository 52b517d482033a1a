"""Observed order, Richardson extrapolation and the grid convergence index.

Two complementary estimates of the discretisation error of a scalar quantity ``phi``
computed on a ladder of resolutions ``h`` (grid size, time step, 1/rings, ...):

* :func:`celik_gci` -- the three-grid procedure of Celik, Ghia, Roache, Freitas, Coleman
  and Raad (2008), "Procedure for estimation and reporting of uncertainty due to
  discretization in CFD applications", ASME J. Fluids Eng. 130, 078001: apparent order
  by fixed-point iteration (non-constant refinement ratios and the oscillatory case),
  extrapolated value, approximate and extrapolated relative errors, ``GCI_fine``.
* :func:`roy_gci` -- the same band with the observed order bounded by the formal one and
  a factor of safety of 3 when the two differ by more than 10% (Roy 2010, below).
* the least-squares order of a longer ladder and the log-log slope are in
  :mod:`comparison.order_fit`.

Nothing here knows about the solvers; every function takes plain numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = [
    "GCIResult",
    "GCIError",
    "celik_gci",
    "richardson",
    "SAFETY_FACTOR",
    "roy_gci",
    "ROY_SAFETY",
]

#: Celik et al. (2008): safety factor of the three-grid GCI
SAFETY_FACTOR = 1.25
#: Roy (2010) and Oberkampf & Roy (2010), "Verification and Validation in Scientific
#: Computing", Cambridge UP, sec. 8.6.3 (after Roache 1998, "Verification and Validation in
#: Computational Science and Engineering", Hermosa, ch. 5): when the observed order p differs
#: from the formal order p_f by more than ROY_TOLERANCE p_f the solutions are not shown to be
#: asymptotic, so the GCI uses the factor of safety 3 and the order min(max(0.5, p), p_f)
ROY_SAFETY = 3.0
ROY_TOLERANCE = 0.1
ROY_MIN_ORDER = 0.5


class GCIError(ValueError):
    """The input cannot yield an order (too few levels, equal sizes, non-finite values)."""


@dataclass
class GCIResult:
    """Three-grid estimate of Celik et al. (2008); index 1 is the finest grid.

    Attributes
    ----------
    h : tuple of float
        Representative sizes ``(h1, h2, h3)``, ``h1 < h2 < h3``.
    phi : tuple of float
        Values on the three grids, same order.
    r21, r32 : float
        Refinement ratios ``h2/h1``, ``h3/h2``.
    eps21, eps32 : float
        ``phi2 - phi1`` and ``phi3 - phi2``.
    s : float
        ``sign(eps32 / eps21)``: +1 monotone, -1 oscillatory, 0 if either difference is 0.
    behaviour : str
        ``"monotone"`` (``0 < eps21/eps32 < 1``), ``"oscillatory"`` (ratio < 0),
        ``"divergent"`` (ratio >= 1: the differences grow under refinement),
        ``"unchanged"`` (``eps21 = 0``: the two finest grids agree to the last bit).
    p : float
        Apparent order (nan for ``"unchanged"`` or when ``eps32 = 0``).
    phi_ext21, phi_ext32 : float
        Richardson extrapolations from grids 1-2 and 2-3 with order ``p``.
    e_a21, e_a32 : float
        Approximate relative errors ``|eps21 / phi1|``, ``|eps32 / phi2|``.
    e_ext21 : float
        Extrapolated relative error ``|(phi_ext21 - phi1) / phi_ext21|``.
    gci_fine21, gci_fine32 : float
        ``1.25 e_a / (r^p - 1)``: relative uncertainty band of grid 1 (resp. grid 2).
    asymptotic_ratio : float
        ``gci_fine32 / (r21^p gci_fine21)``; close to 1 in the asymptotic range.
    iterations : int
        Fixed-point iterations used for ``p``.
    """

    h: tuple
    phi: tuple
    r21: float
    r32: float
    eps21: float
    eps32: float
    s: float
    behaviour: str
    p: float
    phi_ext21: float
    phi_ext32: float
    e_a21: float
    e_a32: float
    e_ext21: float
    gci_fine21: float
    gci_fine32: float
    asymptotic_ratio: float
    iterations: int

    @property
    def band(self) -> float:
        """Absolute half-width of the uncertainty band of the finest value: GCI21 |phi1|."""
        return self.gci_fine21 * abs(self.phi[0])

    def as_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def richardson(phi_fine: float, phi_coarse: float, r: float, p: float) -> float:
    """Richardson extrapolation ``(r^p phi_fine - phi_coarse) / (r^p - 1)``.

    Parameters
    ----------
    phi_fine, phi_coarse : float
        Values on the fine and the coarse grid.
    r : float
        Refinement ratio ``h_coarse / h_fine`` (> 1).
    p : float
        Order (> 0).
    """
    rp = r**p
    return (rp * phi_fine - phi_coarse) / (rp - 1.0)


def roy_gci(g: GCIResult, p_formal: float) -> tuple[float, float, float]:
    """Relative band of the finest value with the observed order checked against the formal.

    Within ``ROY_TOLERANCE p_formal`` of the formal order: Celik's ``GCI21`` (factor 1.25,
    observed order).  Otherwise (not in the asymptotic range): ``3 e_a21 / (r21^q - 1)``,
    ``q = min(max(0.5, p), p_formal)`` (Roy 2010; :data:`ROY_SAFETY`).  An observed order far
    above the formal one (e.g. 6 on a first-order quantity whose error changes sign inside
    the ladder) would otherwise make the band orders of magnitude narrower than the error.

    Parameters
    ----------
    g : GCIResult
        A three-grid result of :func:`celik_gci` with a finite order.
    p_formal : float
        Formal order of the discretisation in ``h`` (> 0).

    Returns
    -------
    (gci, safety, order) : tuple of float
        The relative band (multiply by ``|phi1|``), the factor of safety and the order used.
    """
    if not (p_formal > 0 and math.isfinite(g.p)):
        raise GCIError(f"p_formal must be > 0 and the observed order finite, got {p_formal}, {g.p}")
    if abs(g.p - p_formal) <= ROY_TOLERANCE * p_formal:
        return g.gci_fine21, SAFETY_FACTOR, g.p
    q = min(max(ROY_MIN_ORDER, g.p), p_formal)
    return ROY_SAFETY * g.e_a21 / (g.r21**q - 1.0), ROY_SAFETY, q


def _sorted_triplet(h: Sequence[float], phi: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    h = np.asarray(h, dtype=float)
    phi = np.asarray(phi, dtype=float)
    if h.shape != phi.shape or h.ndim != 1 or h.size != 3:
        raise GCIError(
            f"celik_gci needs exactly three sizes and three values, got {h.size} and {phi.size}"
        )
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(phi))) or np.any(h <= 0):
        raise GCIError("celik_gci: sizes must be finite and > 0, values finite")
    order = np.argsort(h)
    h, phi = h[order], phi[order]
    if np.any(np.diff(h) <= 0):
        raise GCIError(f"celik_gci: the three sizes must differ, got {h.tolist()}")
    return h, phi


def _log_rp_minus_s(r: float, p: float, s: float) -> float:
    """``ln(r^p - s)`` without overflow for large ``p`` (``r > 1``, ``p > 0``)."""
    lr = p * math.log(r)
    return lr + math.log1p(-s * math.exp(-lr))


def _apparent_order(
    r21: float, r32: float, eps21: float, eps32: float, tol: float, maxiter: int
) -> tuple[float, float, int]:
    """Celik's eqs. (5a)-(5c): ``p = |ln|eps32/eps21| + q(p)| / ln r21``.

    Returns ``(p, signed, iterations)`` where ``signed = ln|eps32/eps21| + q(p)`` before
    the absolute value: negative means the differences shrink more slowly than the
    refinement ratios would need for convergence (divergent ladder).
    """
    s = math.copysign(1.0, eps32 / eps21)
    lnratio = math.log(abs(eps32 / eps21))
    lnr21 = math.log(r21)
    p_floor = 1e-9  # q(p) is singular at p = 0 when s = +1

    def signed(p: float) -> float:
        p = max(p, p_floor)
        return lnratio + _log_rp_minus_s(r21, p, s) - _log_rp_minus_s(r32, p, s)

    def g(p: float) -> float:
        return abs(signed(p)) / lnr21

    p = abs(lnratio) / lnr21  # q = 0: exact for a constant ratio
    if abs(r21 - r32) <= 1e-14 * r21:
        return p, lnratio, 0
    for it in range(1, maxiter + 1):
        pn = g(p)
        if abs(pn - p) <= tol * max(1.0, abs(pn)):
            return pn, signed(pn), it
        if not math.isfinite(pn) or pn > 1e3:
            break  # the iteration is running away (r32 >> r21)
        p = pn
    # The fixed point is slow, cycling or unstable: solve p = g(p) with a bracket.
    from scipy.optimize import brentq

    grid = np.concatenate([np.geomspace(1e-6, 1.0, 60), np.linspace(1.0, 40.0, 400)[1:]])
    f = np.array([pp - g(pp) for pp in grid])
    idx = np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) <= 0)[0]
    if idx.size == 0:
        raise GCIError(
            "celik_gci: the fixed-point iteration for p did not converge and "
            "p = g(p) has no root in (0, 40]"
        )
    i = int(idx[0])
    root = brentq(lambda pp: pp - g(pp), grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)
    return root, signed(root), maxiter


def celik_gci(
    h: Sequence[float],
    phi: Sequence[float],
    *,
    safety: float = SAFETY_FACTOR,
    tol: float = 1e-12,
    maxiter: int = 500,
) -> GCIResult:
    """Grid convergence index of Celik et al. (2008) from three grids.

    Parameters
    ----------
    h : sequence of 3 float
        Representative sizes (any order; sorted so that index 1 is the finest).
    phi : sequence of 3 float
        The quantity on each grid, aligned with ``h``.
    safety : float
        Safety factor (1.25 for three grids).
    tol : float
        Relative tolerance of the fixed-point iteration for ``p``.
    maxiter : int
        Iteration limit before falling back to a bracketing root finder.

    Returns
    -------
    GCIResult
    """
    hs, ph = _sorted_triplet(h, phi)
    h1, h2, h3 = (float(x) for x in hs)
    phi1, phi2, phi3 = (float(x) for x in ph)
    r21, r32 = h2 / h1, h3 / h2
    eps21, eps32 = phi2 - phi1, phi3 - phi2
    e_a21 = abs(eps21 / phi1) if phi1 != 0 else math.inf
    e_a32 = abs(eps32 / phi2) if phi2 != 0 else math.inf
    nan = math.nan
    if eps21 == 0.0 or eps32 == 0.0:
        # No order can be read off; a zero finest difference means no visible error.
        behaviour = "unchanged" if eps21 == 0.0 else "divergent"
        zero = 0.0 if eps21 == 0.0 else nan
        return GCIResult(
            (h1, h2, h3),
            (phi1, phi2, phi3),
            r21,
            r32,
            eps21,
            eps32,
            0.0,
            behaviour,
            nan,
            phi1 if eps21 == 0.0 else nan,
            nan,
            e_a21,
            e_a32,
            zero,
            zero,
            nan,
            nan,
            0,
        )
    s = math.copysign(1.0, eps32 / eps21)
    p, signed, iters = _apparent_order(r21, r32, eps21, eps32, tol, maxiter)
    # Celik's R = eps21/eps32 in (0, 1) is the monotone criterion for a constant ratio;
    # with unequal ratios the sign of ln|eps32/eps21| + q(p) generalises it.
    if s < 0:
        behaviour = "oscillatory"
    elif signed <= 0:
        behaviour = "divergent"
    else:
        behaviour = "monotone"
    phi_ext21 = richardson(phi1, phi2, r21, p)
    phi_ext32 = richardson(phi2, phi3, r32, p)
    e_ext21 = abs((phi_ext21 - phi1) / phi_ext21) if phi_ext21 != 0 else math.inf
    gci21 = safety * e_a21 / (r21**p - 1.0)
    gci32 = safety * e_a32 / (r32**p - 1.0)
    asym = gci32 / (r21**p * gci21) if gci21 > 0 else nan
    return GCIResult(
        (h1, h2, h3),
        (phi1, phi2, phi3),
        r21,
        r32,
        eps21,
        eps32,
        s,
        behaviour,
        p,
        phi_ext21,
        phi_ext32,
        e_a21,
        e_a32,
        e_ext21,
        gci21,
        gci32,
        asym,
        iters,
    )
