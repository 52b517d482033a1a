"""Topology events of the fast scheme: detect them, locate them in time, start the new region.

A level solved on the previous topology can violate the contact conditions in two ways:
the pressure is negative somewhere inside an interval (a *separation*: at the axis the
centre opens, elsewhere a ring separates), or the gap is negative in a hole or outside (a
*new contact*).  A feature can also shrink to nothing: an interval (it vanishes) or a hole
(its neighbours merge, or the centre closes).  This module finds the violation, locates the
event inside the step and builds the region to solve next.

*Locating.*  As ``solve_ivp`` does for events, a margin that changes sign over the step is
interpolated: the pressure at the separation point (positive on the accepted level
``n-1``, negative on the trial of level ``n``), the gap at a new contact point, and the
square width of a shrinking feature (the widths behave like ``sqrt(t_e - t)``, so the
square width is linear in time near the event and is extrapolated from the last levels).

*Starting the new region from the local asymptotics.*  Near a separation the unconstrained
pressure is ``p ~ -e + c s^2 / 2`` around the point; the constrained solution opens a gap
whose edges are smooth.  The zero-stress-intensity condition of the local problem fixes its
size from the width of the negative zone: a plane (ring) gap is ``sqrt(2)`` times wider
(``int (-e + c s^2/2) / sqrt(w^2 - s^2) ds = 0`` gives ``w^2 = 4 e / c`` against
``2 e / c``), a central (penny) hole ``sqrt(3/2)`` times (``int_0^b (-e + c r^2/2) r /
sqrt(b^2 - r^2) dr = 0`` gives ``b^2 = 3 e / c``).  A new contact starts on the zone of
negative gap.  New edges then grow like ``sqrt(t - t_e)`` from the event radius, which the
edge predictor uses for the following steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: the plane (ring) and penny (centre) gap widths against the negative-pressure zone
RING_OPEN = math.sqrt(2.0)
CENTRE_OPEN = math.sqrt(1.5)
#: widenings of a newborn hole tried when its asymptotic start fails (:func:`wider_starts`)
REOPEN_FACTORS = (2.0, 4.0, 8.0)


@dataclass
class Track:
    """One edge's history: values at the accepted levels since it exists, and its birth."""

    values: list = field(default_factory=list)
    times: list = field(default_factory=list)
    birth: tuple | None = None  # (t_e, r_e) when born at an event


@dataclass
class Trial:
    """A region to solve: topology, starting edges and the tracks of those edges."""

    central: bool
    x: np.ndarray
    tracks: list
    fresh: bool = True  # no Jacobian to carry over

    @property
    def K(self) -> int:
        return (self.x.size + 1) // 2 if self.central else self.x.size // 2

    def key(self):
        return (self.central, self.x.size)


@dataclass
class Violation:
    """Where the trial level breaks a contact condition."""

    what: str  # "pressure" or "gap"
    index: int  # interval (pressure) or position in the sorted gap samples
    lo: float  # zone where the quantity is negative [a_cr]
    hi: float
    value: float  # its most negative value
    r: float  # where that is
    at_left: bool = False  # the negative zone reaches the first / last sample
    at_right: bool = False


def _zone(r: np.ndarray, v: np.ndarray, i: int) -> tuple[float, float]:
    """The run of negative samples around index ``i``, ends interpolated at the zeros."""
    lo = i
    while lo > 0 and v[lo - 1] < 0:
        lo -= 1
    hi = i
    while hi + 1 < v.size and v[hi + 1] < 0:
        hi += 1
    z1 = r[lo] if lo == 0 else r[lo - 1] - v[lo - 1] * (r[lo] - r[lo - 1]) / (v[lo] - v[lo - 1])
    z2 = r[hi] if hi + 1 == v.size else r[hi] - v[hi] * (r[hi + 1] - r[hi]) / (v[hi + 1] - v[hi])
    return float(z1), float(z2)


def find_violation(chk, p_tol: float, g_tol: float) -> Violation | None:
    """The worst violation (relative to its tolerance) of a checked level, or None."""
    worst, score = None, 1.0
    for k, (r, p) in enumerate(chk.p_samples):
        i = int(np.argmin(p))
        if -p[i] / p_tol > score:
            z1, z2 = _zone(r, p, i)
            worst = Violation(
                "pressure", k, z1, z2, float(p[i]), float(r[i]), z1 <= r[0], z2 >= r[-1]
            )
            score = -p[i] / p_tol
    if chk.gap.size:
        order = np.argsort(chk.gap_r)
        r, g = chk.gap_r[order], chk.gap[order]
        i = int(np.argmin(g))
        if -g[i] / g_tol > score:
            z1, z2 = _zone(r, g, i)
            worst = Violation("gap", i, z1, z2, float(g[i]), float(r[i]))
    return worst


def crossing(t0: float, m0: float, t1: float, m1: float) -> float:
    """Time in ``[t0, t1]`` where a margin linear in time passes zero."""
    if not (m0 > 0 and m1 < m0):
        return t0 if m0 <= 0 else t1
    return float(min(t1, max(t0, t0 + (t1 - t0) * m0 / (m0 - m1))))


def interval_bounds(central: bool, x: np.ndarray, k: int) -> tuple[float, float, int]:
    """(r_in, r_out, index of r_in in x or -1 for the axis) of interval ``k``."""
    if central:
        if k == 0:
            return 0.0, float(x[0]), -1
        return float(x[2 * k - 1]), float(x[2 * k]), 2 * k - 1
    return float(x[2 * k]), float(x[2 * k + 1]), 2 * k


def open_separation(trial: Trial, v: Violation, t_e: float) -> tuple[Trial, str, float]:
    """Region after negative pressure in interval ``v.index``.

    Inside the interval it separates (the centre opens, or a ring).  A negative zone that
    reaches an edge next to a hole means the smooth-edge root found is on the wrong side:
    a hole that is closing (its width fell over the last levels) is removed (the centre
    closes, or two intervals merge); one that is opening (just born, or widening) is
    widened past the negative zone.  A zone that covers the whole interval means the
    interval vanishes.
    """
    x = trial.x
    r_in, r_out, i_in = interval_bounds(trial.central, x, v.index)
    feats = [f for f in features(trial) if f[0] == "hole"]
    if v.at_left and v.at_right and trial.K > 1:
        return remove_feature(trial, "interval", i_in, i_in + 1)
    if v.at_left and not (trial.central and v.index == 0):
        hole = next(f for f in feats if f[2] == i_in)
        if _opening(trial, hole):
            return _moved(trial, i_in, min(v.hi + 0.5 * (v.hi - x[i_in]), 0.5 * (v.hi + r_out)))
        return remove_feature(trial, *hole)
    if v.at_right and v.index + 1 < trial.K:
        hole = next(f for f in feats if f[1] == i_in + 1)
        if _opening(trial, hole):
            k = i_in + 1
            return _moved(trial, k, max(v.lo - 0.5 * (x[k] - v.lo), 0.5 * (v.lo + r_in)))
        return remove_feature(trial, *hole)
    width = r_out - r_in
    if trial.central and v.index == 0 and v.lo <= 0.0:
        b = min(CENTRE_OPEN * v.hi, r_in + 0.7 * width)
        tr = Track(birth=(t_e, 0.0))
        return (Trial(False, np.concatenate([[b], x]), [tr] + trial.tracks), "centre-opens", 0.0)
    c = 0.5 * (v.lo + v.hi)
    w = RING_OPEN * 0.5 * (v.hi - v.lo)
    lo = max(c - w, r_in + 0.3 * (c - r_in))
    hi = min(c + w, r_out - 0.3 * (r_out - c))
    pos = i_in + 1  # the new edges follow r_in in x
    t1, t2 = Track(birth=(t_e, c)), Track(birth=(t_e, c))
    xn = np.concatenate([x[:pos], [lo, hi], x[pos:]])
    tracks = trial.tracks[:pos] + [t1, t2] + trial.tracks[pos:]
    return Trial(trial.central, xn, tracks), "ring-separates", float(c)


def wider_starts(trial: Trial) -> list[np.ndarray]:
    """Starts with a hole born in this step widened by :data:`REOPEN_FACTORS`, for when
    the start from the local asymptotics does not converge.

    The asymptotic sizes (module docstring) hold while the unconstrained pressure is
    locally quadratic over the new hole.  Where it is nearly flat the hole opens several
    times wider: at a0 = 20, dt = 0.005, rings = 28, the centre opens at t = 7.529 with
    ``p ~ -1e-5`` over ``r < 0.03`` and a hole of ``b = 0.134`` one step later, 4.0 times
    the start, from which the edge search did not converge.  The widened holes keep the
    bounds of :func:`open_separation`.
    """
    x, out = trial.x, []
    for kind, i, j in features(trial):
        if kind != "hole" or not _opened_here(trial, i, j):
            continue
        for f in REOPEN_FACTORS:
            y = x.copy()
            if i < 0:  # the centre has opened: [0, x[0]] in the interval [x[0], x[1]]
                y[0] = min(f * x[0], 0.7 * x[1])
            else:  # a ring has separated: the hole [x[i], x[j]] in [x[i - 1], x[j + 1]]
                r_in = x[i - 1] if i > 0 else 0.0
                r_out = x[j + 1]
                c, w = 0.5 * (x[i] + x[j]), 0.5 * (x[j] - x[i])
                y[i] = max(c - f * w, r_in + 0.3 * (c - r_in))
                y[j] = min(c + f * w, r_out - 0.3 * (r_out - c))
            if not any(np.array_equal(y, z) for z in [x, *out]):
                out.append(y)
    return out


def _opened_here(trial: Trial, i: int, j: int) -> bool:
    """Whether the hole between edges ``i`` (-1: axis) and ``j`` opened in this step: its
    edges have no accepted value and were born together, at the axis for the centre (a new
    contact inside the central hole has edges born off the axis, and bounds no new hole)."""
    tracks = [trial.tracks[k] for k in (i, j) if k >= 0]
    if any(t.values or t.birth is None for t in tracks):
        return False
    if i < 0:
        return tracks[0].birth[1] == 0.0
    return tracks[0].birth == tracks[1].birth


def _opening(trial: Trial, hole: tuple) -> bool:
    """Whether a hole is opening: an edge born in this step or the width not falling."""
    _, i, j = hole
    tracks = [trial.tracks[k] for k in (i, j) if k >= 0]
    if any(len(t.values) < 2 for t in tracks):
        return True
    lo = [trial.tracks[i].values[-2], trial.tracks[i].values[-1]] if i >= 0 else [0.0, 0.0]
    hi = trial.tracks[j].values[-2:]
    return hi[1] - lo[1] >= hi[0] - lo[0]


def _moved(trial: Trial, k: int, value: float) -> tuple[Trial, str, float]:
    """The same topology with edge ``k`` moved (not an event: ``"widen"``)."""
    x = trial.x.copy()
    x[k] = value
    return Trial(trial.central, x, trial.tracks), "widen", float(value)


def open_contact(trial: Trial, v: Violation, t_e: float) -> tuple[Trial, str, float]:
    """Region after a new contact on the zone of negative gap ``[v.lo, v.hi]``."""
    x = trial.x
    if not trial.central and v.lo <= 0.0:
        tr = Track(birth=(t_e, 0.0))
        return (
            Trial(True, np.concatenate([[max(v.hi, 1e-3 * x[0])], x]), [tr] + trial.tracks),
            "contact-appears",
            0.0,
        )
    c = 0.5 * (v.lo + v.hi)
    pos = int(np.searchsorted(x, c))
    t1, t2 = Track(birth=(t_e, c)), Track(birth=(t_e, c))
    lo, hi = v.lo, v.hi
    if pos > 0:
        lo = max(lo, x[pos - 1] + 0.3 * (c - x[pos - 1]))
    if pos < x.size:
        hi = min(hi, x[pos] - 0.3 * (x[pos] - c))
    xn = np.concatenate([x[:pos], [lo, hi], x[pos:]])
    return (
        Trial(trial.central, xn, trial.tracks[:pos] + [t1, t2] + trial.tracks[pos:]),
        "contact-appears",
        float(c),
    )


def features(trial: Trial) -> list[tuple[str, int, int]]:
    """Every interval and hole as (kind, first edge index, second edge index), with -1 for
    the axis; kinds "interval" and "hole".  Contact and holes alternate from the axis."""
    idx = [-1] + list(range(trial.x.size))
    return [
        ("interval" if (j % 2 == 0) == trial.central else "hole", idx[j], idx[j + 1])
        for j in range(len(idx) - 1)
    ]


def removable(trial: Trial) -> list[tuple[str, int, int]]:
    """Features that may vanish: every hole, and the intervals when there is more than one."""
    return [f for f in features(trial) if f[0] == "hole" or trial.K > 1]


def remove_feature(trial: Trial, kind: str, i: int, j: int) -> tuple[Trial, str, float]:
    """Region without the interval or hole between edge indices ``i`` (-1: axis) and ``j``."""
    x = trial.x
    lo = 0.0 if i < 0 else float(x[i])
    mid = 0.5 * (lo + float(x[j]))
    if i < 0:  # the central hole closes, or the disk goes
        keep = [k for k in range(x.size) if k != j]
        central = kind == "hole"
        name = "centre-closes" if kind == "hole" else "interval-vanishes"
    else:
        keep = [k for k in range(x.size) if k not in (i, j)]
        central = trial.central
        name = "interval-vanishes" if kind == "interval" else "merge"
    if not keep:
        raise ValueError("the last interval cannot vanish")
    return (
        Trial(central, x[keep].copy(), [trial.tracks[k] for k in keep]),
        name,
        0.0 if (i < 0 and kind == "hole") else mid,
    )


def square_width(trial_x: np.ndarray, i: int, j: int) -> float:
    lo = 0.0 if i < 0 else float(trial_x[i])
    return (float(trial_x[j]) - lo) ** 2


def collapsing(
    trial: Trial, prev_x: np.ndarray, older_x: np.ndarray | None, predicted_x: np.ndarray
):
    """Features whose square width, extrapolated linearly from the last two levels, reaches
    zero in this step: list of (fraction of the step at the crossing, kind, i, j), earliest
    first.  ``prev_x``/``older_x`` are the edges of levels n-1 and n-2 (same topology)."""
    out = []
    if older_x is None or older_x.size != prev_x.size:
        return out
    for kind, i, j in removable(trial):
        w1 = square_width(prev_x, i, j)
        w0 = square_width(older_x, i, j)
        w_next = 2 * w1 - w0  # linear in t: the sqrt(t_e - t) law
        if w_next <= 0 < w1:
            out.append((w1 / (w1 - w_next), kind, i, j))
    return sorted(out)
