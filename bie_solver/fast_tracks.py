"""Edge tracks of the fast scheme: predicting the next edges, and the bookkeeping of events.

Each edge of the contact region has a :class:`~bie_solver.fast_events.Track` (its values
at the accepted levels, and its birth when an event made it).  This module predicts the
next value of each edge, picks the feature to drop when a freshly opened region has no
root, and gives the net events of a step their located times.
"""

from __future__ import annotations

import math

from . import fast_events as ev


def _extrapolate(vals, order):
    """Polynomial extrapolation of the next value from the last ``order + 1`` ones."""
    k = min(order, len(vals) - 1)
    if k <= 0:
        return vals[-1]
    coef = {1: (2, -1), 2: (3, -3, 1), 3: (4, -6, 4, -1)}[k]
    return float(sum(c * v for c, v in zip(coef, vals[::-1])))


def predict_edge(tr: ev.Track, t_n: float, outer: bool) -> float:
    """Next value of one edge.  An edge born at an event grows like ``sqrt(t - t_e)`` from
    the event radius, so its square distance from there is extrapolated (linearly in time
    from the birth for the first levels); other edges are extrapolated directly (cubic for
    the outer edge, which is the smoothest, quadratic otherwise)."""
    v = tr.values
    if tr.birth is not None and len(v) < 10:
        t_e, r_e = tr.birth
        sgn = 1.0 if v[-1] >= r_e else -1.0
        y = [(u - r_e) ** 2 for u in v]
        if len(v) <= 2 and tr.times[-1] > t_e:
            y_next = y[-1] * (t_n - t_e) / (tr.times[-1] - t_e)
        else:
            y_next = max(_extrapolate(y[-3:], 2), 0.25 * y[-1])
        return r_e + sgn * math.sqrt(max(y_next, 0.0))
    return _extrapolate(v[-4:], 3) if outer else _extrapolate(v[-3:], 2)


def newborn_interval(trial: ev.Trial, t_n: float, young: int = 0, t_prev: float | None = None):
    """The narrowest interval with an edge born at a recent event, as a shrink to remove
    (kind, i, j, located time), or None.

    Two events can fall in one step: a ring separates next to the axis and the small disk
    it leaves inside vanishes before the end of the step (a0 = 12, dt = 0.03, t = 4.47: the
    disk of radius 0.09 left by the separation has no smooth-edge root at ``t_n``).  The
    disk-plus-ring start then fails to converge, or converges to a spurious root, and the
    net topology (the annulus) is the one to solve.  ``young`` is the number of accepted
    levels an edge may have (0: born in this step); the vanishing is dated half way from
    the birth (or from ``t_prev``, whichever is later) to the end of the step.
    """
    best = None
    for kind, i, j in ev.removable(trial):
        if kind != "interval":
            continue
        born = [
            trial.tracks[k].birth for k in (i, j) if k >= 0 and len(trial.tracks[k].values) <= young
        ]
        born = [b for b in born if b is not None]
        if not born:
            continue
        w = ev.square_width(trial.x, i, j)
        start = born[0][0] if t_prev is None else max(born[0][0], t_prev)
        if best is None or w < best[0]:
            best = (w, kind, i, j, 0.5 * (start + t_n))
    return None if best is None else best[1:]


def match_events(net: list, found: list) -> list:
    """Times for the net events of a step (classify) from the located candidates."""
    out = []
    pool = list(found)
    for kind, r in net:
        cands = [f for f in pool if f[1] == kind]
        if cands:
            best = min(cands, key=lambda f: abs(f[2] - r))
            pool.remove(best)
            out.append((best[0], kind, r))
        else:  # e.g. a merge read off two removals: the last time
            out.append((max((f[0] for f in found), default=math.nan), kind, r))
    # in time order: two rings separating in one step are found in the order of the
    # attempts (a0 = 50, dt = 0.1, t = 12.2), not of their times
    return sorted(out, key=lambda e: (math.isnan(e[0]), e[0]))
