"""Power-law fits of a resolution ladder: the least-squares observed order and the
log-log slope.

* :func:`least_squares_order` -- a fit of ``phi(h) = phi_ext + C h^p`` to the finest
  ``n`` levels (n >= 3; with n > 3 the fit is over-determined and the residual says how
  well the ladder follows a single power law).  The convergence analysis uses it beside
  the three-grid GCI of :mod:`comparison.gci`.
* :func:`loglog_slope` -- the slope of ``log y`` against ``log x`` (cost exponents of the
  work-precision study, observed orders of the tests).

Nothing here knows about the solvers; every function takes plain numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from comparison.gci import GCIError

__all__ = ["LSOrder", "least_squares_order", "loglog_slope"]


@dataclass
class LSOrder:
    """Least-squares fit ``phi(h) = phi_ext + C h^p`` on the finest ``n`` levels.

    Attributes
    ----------
    p, phi_ext, C : float
        Fitted order, extrapolated value and error constant.
    n : int
        Number of levels used (the finest ones).
    rms : float
        Root-mean-square residual of the fit (0 for n = 3 when a solution exists).
    h, phi : list of float
        The levels used, finest first.
    """

    p: float
    phi_ext: float
    C: float
    n: int
    rms: float
    h: list
    phi: list


def least_squares_order(
    h: Sequence[float],
    phi: Sequence[float],
    n: int | None = None,
    p_bounds: tuple[float, float] = (0.05, 12.0),
) -> LSOrder:
    """Fit ``phi = phi_ext + C h^p`` by least squares on the ``n`` finest levels.

    For fixed ``p`` the model is linear in ``(phi_ext, C)``, so the fit is a one-dimensional
    minimisation over ``p`` of the linear least-squares residual (variable projection),
    started from a scan of ``p_bounds`` so that the global minimum is found.

    Parameters
    ----------
    h, phi : sequence of float
        Sizes and values (any order; at least 3 distinct sizes).
    n : int or None
        Number of finest levels to fit; None: all (but at least 3).
    p_bounds : (float, float)
        Search interval of the order.

    Returns
    -------
    LSOrder
    """
    h = np.asarray(h, dtype=float)
    phi = np.asarray(phi, dtype=float)
    if h.shape != phi.shape or h.ndim != 1:
        raise GCIError("least_squares_order: h and phi must be 1-D of equal length")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(phi))) or np.any(h <= 0):
        raise GCIError("least_squares_order: sizes must be finite and > 0, values finite")
    order = np.argsort(h)
    h, phi = h[order], phi[order]
    n = h.size if n is None else int(n)
    if n < 3 or n > h.size:
        raise GCIError(f"least_squares_order: n must be in [3, {h.size}], got {n}")
    h, phi = h[:n], phi[:n]
    if np.unique(h).size < 3:
        raise GCIError("least_squares_order: needs at least three distinct sizes")
    # Scale h so that h^p stays O(1) for all p (conditioning of the linear step).
    hs = h / h.max()
    scale = max(np.ptp(phi), abs(phi).max() * 1e-300, 1e-300)

    def linfit(p: float):
        A = np.column_stack([np.ones_like(hs), hs**p])
        coef, *_ = np.linalg.lstsq(A, phi, rcond=None)
        res = phi - A @ coef
        return float(res @ res), coef

    if np.ptp(phi) == 0.0:
        return LSOrder(math.nan, float(phi[0]), 0.0, n, 0.0, h.tolist(), phi.tolist())
    grid = np.geomspace(p_bounds[0], p_bounds[1], 241)
    vals = np.array([linfit(p)[0] for p in grid])
    k = int(np.argmin(vals))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
    if hi > lo:
        opt = minimize_scalar(
            lambda p: linfit(p)[0] / scale**2,
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10},
        )
        p = float(opt.x) if opt.fun * scale**2 <= vals[k] else float(grid[k])
    else:
        p = float(grid[k])
    ss, coef = linfit(p)
    C = float(coef[1]) / float(h.max()) ** p
    return LSOrder(p, float(coef[0]), C, n, math.sqrt(ss / n), h.tolist(), phi.tolist())


def loglog_slope(x: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Least-squares slope and intercept of ``log y`` against ``log x`` (``y = e^b x^m``).

    Non-positive entries are rejected (a log-log fit needs them > 0).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 2 or x.shape != y.shape:
        raise GCIError("loglog_slope needs at least two (x, y) pairs of equal length")
    if np.any(x <= 0) or np.any(y <= 0):
        raise GCIError("loglog_slope: x and y must be > 0")
    m, b = np.polyfit(np.log(x), np.log(y), 1)
    return float(m), float(b)
