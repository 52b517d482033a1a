"""Aids of the report's claims about the paper (the slope of the nearly linear drop)."""

from __future__ import annotations

import numpy as np


def linear_slope(t, a, a_inf: float | None = None) -> dict[str, float] | None:
    """Least-squares slope of a(t) over the first half of the drop towards ``a_inf``.

    Rule: points with ``a >= a0 - (a0 - a_inf)/2`` (``a_inf`` default: the last value);
    the paper's "nearly linear" stretch. None when fewer than three points qualify.
    """
    t, a = np.asarray(t, float), np.asarray(a, float)
    a_inf = float(a[-1]) if a_inf is None else float(a_inf)
    below = np.nonzero(a < a[0] - 0.5 * (a[0] - a_inf))[0]
    sel = np.zeros(len(a), bool)
    sel[: below[0] if len(below) else len(a)] = True  # the contiguous initial stretch
    if sel.sum() < 3:
        return None
    c = np.polyfit(t[sel], a[sel], 1)
    return {"slope": float(c[0]), "t_window": float(t[sel][-1]), "points": int(sel.sum())}
