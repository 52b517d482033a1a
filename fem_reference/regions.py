"""Contact regions of any shape, and the events between two consecutive time levels.

A *region* at one time level is a sorted tuple of disjoint intervals
``((r_in, r_out), ...)`` of Python floats [m], ascending, with ``r_in = 0.0`` exactly for
a central disk (the contract shared with the integral-equation solver).  One run of
consecutive active candidate nodes is one interval; its edges are placed inside the
neighbouring elements by ``contact.region``.

Between two levels the change of the region is classified (:func:`classify`) into events:

``centre-opens``       the first interval's r_in leaves 0 (r = 0);
``centre-closes``      r_in returns to 0 (r = 0);
``ring-separates``     one interval splits in two (r = middle of the new gap);
``contact-appears``    a new interval appears in a gap or outside (r = its middle);
``interval-vanishes``  an interval disappears (r = its middle at the last level it existed);
``merge``              two neighbouring intervals join (r = middle of the closed gap).

Intervals are matched by overlap (connected components of the overlap graph of the two
levels).  Each kind has one defining condition and a step reports every condition that
holds, so the interval count changes by ``appears + separates - vanishes - merges`` and
the centre toggles with every ``centre-*`` event.  In particular a disk appearing on the
axis inside a central hole gives both ``centre-closes`` and ``contact-appears``, and a
central disk vanishing beside an outer ring gives both ``interval-vanishes`` and
``centre-opens``.

Event times (:func:`event_time`) are located inside the step, as ``solve_ivp`` locates its
events, by linear interpolation in time of a margin that changes sign: the nodal
complementarity margin of :func:`margin` at the nodes that switched.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

Interval = tuple[float, float]
Region = tuple[Interval, ...]

#: kind -> (its nodes open (True) or close, which switching node times it): "first" = the
#: earliest crossing (the event starts with one node), "last" = the latest (it is complete
#: when the last node has switched), "innermost" = the node nearest the axis (the centre
#: is the axis node, which the next node stands for)
RULES: dict[str, tuple[bool, str]] = {
    "centre-opens": (True, "innermost"),
    "centre-closes": (False, "innermost"),
    "ring-separates": (True, "first"),
    "contact-appears": (False, "first"),
    "interval-vanishes": (True, "last"),
    "merge": (False, "last"),
}
KINDS = tuple(RULES)


class Change(NamedTuple):
    """One event between two levels, before it is timed.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    r : float
        Radius of the event [m] (see the module docstring).
    span : tuple of float
        Radii ``(lo, hi)`` [m] of the nodes whose switch makes the event: the new gap
        (ring-separates), the new interval (contact-appears), the closed gap (merge), the
        vanished interval (interval-vanishes), ``(0, new r_in)`` (centre-opens) and
        ``(0, old r_in)`` (centre-closes).
    """

    kind: str
    r: float
    span: tuple[float, float]


def active_runs(active: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of consecutive active nodes.

    Parameters
    ----------
    active : (n,) bool array
        Active flags of the candidate nodes, ordered by radius.

    Returns
    -------
    list of (int, int)
        ``(first, last)`` node indices of every run, ascending; a single active node gives
        ``(j, j)``.
    """
    a = np.concatenate([[0], np.asarray(active, bool).astype(np.int8), [0]])
    d = np.diff(a)
    return [(int(i), int(j) - 1) for i, j in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0])]


def normalise(intervals: Sequence[Sequence[float]]) -> Region:
    """Region from the intervals of the active runs, ascending.

    Two intervals that touch (``r_out >= next r_in``) are one: they arise only when the
    inactive node between two runs has a zero gap, and a gap of zero width separates
    nothing.  An interval of zero width is dropped unless it is the only one: it is an
    active axis node alone, which carries no pressure (its weight is 0).

    Parameters
    ----------
    intervals : sequence of (r_in, r_out)
        Edges [m], ascending by ``r_in``.

    Returns
    -------
    tuple of (float, float)
        The region [m] as Python floats.
    """
    out: list[list[float]] = []
    for r_in, r_out in intervals:
        if out and r_in <= out[-1][1]:
            out[-1][1] = max(out[-1][1], float(r_out))
        else:
            out.append([float(r_in), float(r_out)])
    wide = [iv for iv in out if iv[1] > iv[0]]
    return tuple((x, y) for x, y in (wide or out))


def _overlap(x: Interval, y: Interval) -> bool:
    return min(x[1], y[1]) > max(x[0], y[0])


def _mid(x: Interval) -> float:
    return 0.5 * (x[0] + x[1])


def _components(old: Region, new: Region) -> list[tuple[list[int], list[int]]]:
    """Connected components of the overlap graph of the old and new intervals."""
    parent = list(range(len(old) + len(new)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, x in enumerate(old):
        for k, y in enumerate(new):
            if _overlap(x, y):
                parent[root(len(old) + k)] = root(i)
    groups: dict[int, tuple[list[int], list[int]]] = {}
    for i in range(len(old) + len(new)):
        g = groups.setdefault(root(i), ([], []))
        if i < len(old):
            g[0].append(i)
        else:
            g[1].append(i - len(old))
    return list(groups.values())


def _gaps(region: Region, members: list[int]) -> list[Interval]:
    return [(region[i][1], region[i + 1][0]) for i in members[:-1]]


def _component_changes(old: Region, new: Region, io: list[int], ik: list[int]) -> list[Change]:
    """Events of one overlap component: a lone interval appeared or vanished; otherwise
    every old gap inside the component closed (merge) and every new gap opened
    (ring-separates).  A gap never persists inside a component: the component's intervals
    cover one connected stretch, so an old gap is covered by new intervals and a new gap by
    old ones, and an old and a new gap cannot overlap.  A gap that persists separates two
    components."""
    if not ik:
        return [Change("interval-vanishes", _mid(old[i]), old[i]) for i in io]
    if not io:
        return [Change("contact-appears", _mid(new[k]), new[k]) for k in ik]
    return [Change("merge", _mid(g), g) for g in _gaps(old, io)] + [
        Change("ring-separates", _mid(h), h) for h in _gaps(new, ik)
    ]


def classify(old: Region, new: Region) -> list[Change]:
    """Events between two consecutive regions.

    Parameters
    ----------
    old, new : tuple of (float, float)
        Regions [m] at the earlier and the later level (sorted, disjoint intervals).

    Returns
    -------
    list of Change
        Ordered by radius; empty when the region only moved (every interval matched to
        one interval, every gap to one gap, the centre unchanged).
    """
    out: list[Change] = []
    for io, ik in _components(old, new):
        out += _component_changes(old, new, io, ik)
    centre_old = bool(old) and old[0][0] == 0.0
    centre_new = bool(new) and new[0][0] == 0.0
    if centre_old and not centre_new:
        out.append(Change("centre-opens", 0.0, (0.0, new[0][0] if new else old[0][1])))
    elif centre_new and not centre_old:
        out.append(Change("centre-closes", 0.0, (0.0, old[0][0] if old else new[0][1])))
    return sorted(out, key=lambda c: (c.r, KINDS.index(c.kind)))


def margin(
    lam: np.ndarray,
    gap: np.ndarray,
    active: np.ndarray,
    compliance: np.ndarray,
    weights: np.ndarray,
) -> np.ndarray:
    """Signed complementarity margin of every candidate node [N].

    ``lambda_j`` at an active node, ``-g_j / S_jj`` at an inactive one (``S_jj`` the
    self-compliance of the step's contact system, the same force scale as the active-set
    violations): positive in contact, <= 0 open, and it passes through 0 when the node
    switches, so its linear interpolation in time locates the switch.  NaN at nodes of
    weight 0 (the axis node): their multiplier is no contact force and their status
    follows the neighbour's.

    Parameters
    ----------
    lam : (n,) array
        Nodal forces [N].
    gap : (n,) array
        Gaps [m] (0 at the active nodes).
    active : (n,) bool array
    compliance : (n,) array
        Diagonal of the contact system ``S`` [m/N].
    weights : (n,) array
        Unit-pressure weights [m^2].
    """
    c = np.abs(np.asarray(compliance, float))
    c = np.where(c > 0, c, 1.0)
    mu = np.where(active, lam, -np.asarray(gap, float) / c)
    return np.where(np.asarray(weights) > 0, mu, np.nan)


def event_time(
    change: Change,
    r: np.ndarray,
    t0: float,
    t1: float,
    act0: np.ndarray,
    act1: np.ndarray,
    mu0: np.ndarray,
    mu1: np.ndarray,
) -> float:
    """Time of an event inside the step ``[t0, t1]`` [s].

    The witnesses are the nodes inside ``change.span`` that switched in the event's
    direction (:data:`RULES`) and whose margin changed sign accordingly; each crosses zero
    at ``t0 + (t1 - t0) mu0 / (mu0 - mu1)`` (linear interpolation of the margin).  The
    event takes the earliest, the latest or the innermost crossing by its rule; without a
    witness (only the axis node switched) it is placed at ``t1``, the first level that
    shows it.

    Parameters
    ----------
    change : Change
    r : (n,) array
        Candidate radii [m].
    t0, t1 : float
        Times of the two levels [s].
    act0, act1 : (n,) bool arrays
        Active sets at t0 and t1.
    mu0, mu1 : (n,) arrays
        Margins (:func:`margin`) at t0 and t1 [N].

    Returns
    -------
    float
        Event time in ``[t0, t1]`` [s].
    """
    opening, pick = RULES[change.kind]
    lo, hi = change.span
    inside = (r >= lo) & (r <= hi)
    with np.errstate(invalid="ignore"):
        if opening:
            ok = inside & act0 & ~act1 & (mu0 > 0) & (mu1 <= 0)
        else:
            ok = inside & ~act0 & act1 & (mu0 <= 0) & (mu1 > 0)
    idx = np.nonzero(ok)[0]
    if idx.size == 0:
        return float(t1)
    s = mu0[idx] / (mu0[idx] - mu1[idx])
    s = {"first": s.min(), "last": s.max(), "innermost": s[np.argmin(r[idx])]}[pick]
    return float(min(max(t0 + (t1 - t0) * s, t0), t1))


class EventLog:
    """Regions per level and the timed events between consecutive levels.

    Parameters
    ----------
    r : (n,) array
        Candidate radii [m].
    """

    def __init__(self, r: np.ndarray):
        self.r = np.asarray(r, float)
        self.regions: list[Region] = []
        self.events: list[tuple[float, str, float]] = []
        self._last: tuple | None = None

    def add(
        self, t: float, region: Region, active: np.ndarray, mu: np.ndarray
    ) -> list[tuple[float, str, float]]:
        """Record the level at time ``t`` [s]; returns the events since the previous level
        (also appended to ``events``)."""
        step: list[tuple[float, str, float]] = []
        if self._last is not None:
            t0, region0, act0, mu0 = self._last
            step = [
                (event_time(ch, self.r, t0, t, act0, active, mu0, mu), ch.kind, ch.r)
                for ch in classify(region0, region)
            ]
            # in time; simultaneous ones by radius, then kind (the classifier's order)
            step.sort(key=lambda e: (e[0], e[2], KINDS.index(e[1])))
            self.events += step
        self.regions.append(region)
        self._last = (float(t), region, np.array(active, bool), np.array(mu, float))
        return step

    def shift_previous_gaps(self, rows: np.ndarray, shift: np.ndarray, diag: np.ndarray) -> None:
        """Correct the previous level's margins at inactive ``rows`` whose gaps were off by
        ``shift`` [m] (``diag``: their ``S_jj`` [m/N]; :func:`margin`'s ``-g / S_jj``)."""
        if self._last is None:
            return
        t0, region0, act0, mu0 = self._last
        c = np.abs(np.asarray(diag, float))
        c = np.where(c > 0, c, 1.0)
        fix = ~act0[rows] & np.isfinite(mu0[rows])
        mu0[rows[fix]] -= np.asarray(shift, float)[fix] / c[fix]


def is_region(region) -> bool:
    """Whether ``region`` obeys the contract: a tuple of (float, float) tuples, each
    ``r_in < r_out`` (or a lone zero-width interval), ascending and disjoint."""
    if not isinstance(region, tuple) or not region:
        return False
    ok = all(
        isinstance(iv, tuple)
        and len(iv) == 2
        and all(type(x) is float for x in iv)
        and all(math.isfinite(x) for x in iv)
        and 0.0 <= iv[0] <= iv[1]
        for iv in region
    )
    ok = ok and all(x[1] < y[0] for x, y in itertools.pairwise(region))
    return ok and (len(region) == 1 or all(iv[0] < iv[1] for iv in region))
