"""The common time grid of two series, a series on it, and the local time step."""

from __future__ import annotations

import numpy as np

from .constants import MIN_SHARED


def common_grid(t_ref: np.ndarray, t_test: np.ndarray) -> np.ndarray:
    """The time levels on which two series are compared (see the module notes).

    The levels both solvers share (equal within ``1e-9 t_end``) inside the overlap
    ``[0, min t_end]``, when there are at least :data:`MIN_SHARED` of them and at least
    a fifth of the coarser grid; otherwise the coarser solver's levels in the overlap.
    """
    t_ref, t_test = np.asarray(t_ref, float), np.asarray(t_test, float)
    t_lo, t_hi = max(t_ref[0], t_test[0]), min(t_ref[-1], t_test[-1])
    eps = 1e-9 * max(abs(t_hi), 1.0)
    coarse, fine = (t_ref, t_test) if len(t_ref) <= len(t_test) else (t_test, t_ref)
    g = coarse[(coarse >= t_lo - eps) & (coarse <= t_hi + eps)]
    j = np.clip(np.searchsorted(fine, g), 1, len(fine) - 1)
    near = np.minimum(np.abs(fine[j] - g), np.abs(fine[j - 1] - g))
    shared = g[near <= eps]
    if len(shared) >= max(MIN_SHARED, len(g) // 5):
        return shared
    return g


def on_grid(g: np.ndarray, t: np.ndarray, y: np.ndarray, smooth: bool = True) -> np.ndarray:
    """Series ``y(t)`` on the levels ``g``: exact at shared levels, else interpolated.

    Smooth series use monotone cubic (PCHIP) interpolation, an order of magnitude closer
    than straight lines except in the first interval of a sqrt(t)-like start (which is why
    shared levels are preferred); ``smooth=False`` (b(t), which jumps when
    an annulus opens) interpolates linearly.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if not smooth or len(t) < 3:
        return np.interp(g, t, y)
    from scipy.interpolate import PchipInterpolator

    out = PchipInterpolator(t, y, extrapolate=False)(g)
    # snap exactly onto the data at shared levels (PCHIP reproduces them to round-off)
    j = np.clip(np.searchsorted(t, g), 0, len(t) - 1)
    hit = np.abs(t[j] - g) <= 1e-9 * max(abs(t[-1]), 1.0)
    out[hit] = y[j[hit]]
    return out


def _local_step(t: np.ndarray, at: float) -> float:
    i = int(np.clip(np.searchsorted(t, at), 1, len(t) - 1))
    return float(t[i] - t[i - 1])
