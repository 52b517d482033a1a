"""When a run has settled (a disk within ``tol`` of the steady radius), the first
``t_end`` to try and the next one when a run has not settled.
"""

from __future__ import annotations

import math

import numpy as np

from .defaults import TOL
from .topology import _shape


def _settled(regions, a, a_steady: float, tol: float) -> np.ndarray:
    disk = np.array([_shape(r) == (True, 1) for r in regions])
    return disk & (np.abs(np.asarray(a, float) - a_steady) <= tol * a_steady)


def settle_time(t, regions, a, a_steady: float, tol: float = TOL) -> float | None:
    """First time from which every later level is a disk within ``tol`` of ``a_steady``."""
    ok = _settled(regions, a, a_steady, tol)
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(t[0] if bad.size == 0 else t[bad[-1] + 1])


#: 1% settle times (a0, t) of the fast scheme's defaults, measured by the default map
#: (basis ceil(a0) above a0 = 14; a0 = 40 had not settled by t = 40): only the first guess
#: of ``t_end``, every run is checked and extended if needed. From a0 = 26 on the annulus
#: lives to t ~ 30 and the guess exceeds t_max = 40: those runs go to t_max at once (a
#: second attempt would repeat the ring phase, 250-650 s on shared cores)
SETTLE_GUESS = (
    (0.3, 0.13),
    (0.46, 0.43),
    (0.70, 1.35),
    (1.08, 3.72),
    (1.65, 7.93),
    (2.04, 10.2),
    (3.13, 13.5),
    (4.79, 15.0),
    (7.34, 15.9),
    (11.2, 17.8),
    (13.9, 20.2),
    (17.2, 21.6),
    (21.3, 24.9),
    (26.4, 38.3),
    (50.0, 36.2),
)


def first_t_end(a0: float, t_max: float, tol: float = TOL) -> float:
    """First ``t_end``: :data:`SETTLE_GUESS` interpolated in log a0, 15% + 0.25 margin.

    The tail decays like ``|a - a_s| ~ 1/t``, so the guess scales with ``TOL / tol``.
    """
    x, y = zip(*SETTLE_GUESS)
    est = float(np.interp(math.log(a0), np.log(x), y)) * (TOL / tol)
    return min(t_max, _round_up(1.15 * est + 0.25))


def _round_up(t: float, unit: float = 0.25) -> float:
    # a whole number of quarter units keeps the default dt = 1/60 exact
    return math.ceil(t / unit - 1e-9) * unit


def predict_settle(t, a, a_steady: float, tol: float, t_from: float = 0.0) -> float | None:
    """Time at which ``|a - a_s| / a_s`` reaches ``tol``, from a power-law fit
    ``C t^-q`` on the last 40% of the levels after ``t_from`` (the last event).

    None when the tail does not decay (q <= 0.1) or changes sign.
    """
    t, a = np.asarray(t, float), np.asarray(a, float)
    dev = (a - a_steady) / a_steady
    tail = (t > max(t_from, 0.6 * t[-1])) & (t > 0)
    if tail.sum() < 4 or np.any(dev[tail] == 0) or len(set(np.sign(dev[tail]))) > 1:
        return None
    q = -np.polyfit(np.log(t[tail]), np.log(np.abs(dev[tail])), 1)[0]
    if not q > 0.1:
        return None
    return float(t[-1] * (abs(dev[-1]) / tol) ** (1.0 / q))


def _next_t_end(res, a_steady: float, tol: float, t_prev: float, t_max: float) -> float:
    events = res.stats.get("events") or []
    t_from = max((e[0] for e in events), default=0.0)
    guess = predict_settle(res.t, res.a, a_steady, tol, t_from)
    nxt = t_max if guess is None else max(1.2 * guess, 1.5 * t_prev)
    # not worth stopping just short of t_max: the settle check would then need t_max anyway
    return t_max if nxt >= 0.7 * t_max else _round_up(nxt)
