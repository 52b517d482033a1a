"""Contact regions (sorted disjoint intervals ``(r_in, r_out)`` [a_cr]): the contract
check, the fallback from a and b, the topology events between two levels, the regions
on another time grid and the names of their edges.
"""

from __future__ import annotations

import itertools

import numpy as np

from .constants import B_EPS, EVENT_KINDS, Event, Region


def check_region(reg, where: str) -> Region:
    """A region as a tuple of float pairs, checked against the contract.

    Parameters
    ----------
    reg : sequence of (r_in, r_out)
        Intervals [a_cr]: ``0 <= r_in < r_out``, ascending and disjoint (a lone
        zero-width interval is allowed: an axis point carrying no load).
    where : str
        Names the level in the error message.

    Raises
    ------
    ValueError
        One line naming ``where`` and the offending intervals.
    """
    try:
        out = tuple((float(lo), float(hi)) for lo, hi in reg)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: not a sequence of (r_in, r_out) pairs: {reg!r}") from None
    finite = bool(out) and all(np.isfinite([x for iv in out for x in iv]))
    widths = all(lo < hi for lo, hi in out) or (len(out) == 1 and out[0][0] == out[0][1])
    disjoint = all(x[1] < y[0] for x, y in itertools.pairwise(out))
    if not (finite and out[0][0] >= 0.0 and widths and disjoint):
        raise ValueError(
            f"{where}: intervals must be finite, 0 <= r_in < r_out, ascending "
            f"and disjoint, got {out!r}"
        )
    return out


def _event(e, where: str) -> Event:
    """``(t, kind, r)`` with a known kind (a new kind would silently fail to match)."""
    try:
        t, kind, r = e
        t, r = float(t), float(r)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: an event is (t, kind, r), got {e!r}") from None
    if kind not in EVENT_KINDS:
        raise ValueError(f"{where}: unknown event kind {kind!r} (known: {', '.join(EVENT_KINDS)})")
    return t, str(kind), r


def regions_from_radii(a, b=None, separated_ring=None) -> tuple[list[Region], str]:
    """Regions of a result that has none, from ``a`` and ``b`` [a_cr] (the fallback).

    A disk ``((0, a),)`` where ``b <= B_EPS``, else the annulus ``((b, a),)``; where the
    fast BIE scheme recorded a separated ring ``(g_in, g_out)`` (``stats["separated_ring"]``,
    zeros where there is none) inside it, the region is split by that gap.

    Returns
    -------
    regions : list of tuple
        One region per level.
    source : str
        How they were derived (for ``Series.provenance``).
    """
    a = np.asarray(a, float)
    b = np.zeros_like(a) if b is None else np.asarray(b, float)
    gaps = None
    if separated_ring is not None and np.shape(separated_ring) == (len(a), 2):
        gaps = np.asarray(separated_ring, float)
    out, split = [], False
    for i in range(len(a)):
        lo = float(b[i]) if b[i] > B_EPS else 0.0
        g = gaps[i] if gaps is not None else (0.0, 0.0)
        if lo < g[0] < g[1] < a[i]:
            out.append(((lo, float(g[0])), (float(g[1]), float(a[i]))))
            split = True
        else:
            out.append(((lo, float(a[i])),))
    return out, "derived from a, b" + (" and stats['separated_ring']" if split else "")


def _overlap(x, y) -> bool:
    return min(x[1], y[1]) > max(x[0], y[0])


def transition(old: Region, new: Region) -> list[tuple[str, float]]:
    """Topology events between two consecutive regions, ``(kind, r)`` ascending in r.

    Intervals are matched by overlap and every condition that holds is reported: an old
    interval overlapping no new one vanished (r: its middle), a new one overlapping no old
    one appeared (its middle), an old one overlapping two new ones separated (the middle of
    the new gap), a new one overlapping two old ones is a merge (the middle of the closed
    gap), and the first r_in leaving / returning to 0 is centre-opens / centre-closes
    (r = 0). So a central disk vanishing beside an outer ring is both interval-vanishes and
    centre-opens.
    """
    out = []
    for i in old:
        kids = [j for j in new if _overlap(i, j)]
        out += [("interval-vanishes", 0.5 * (i[0] + i[1]))] if not kids else []
        out += [("ring-separates", 0.5 * (x[1] + y[0])) for x, y in itertools.pairwise(kids)]
    for j in new:
        parents = [i for i in old if _overlap(i, j)]
        out += [("contact-appears", 0.5 * (j[0] + j[1]))] if not parents else []
        out += [("merge", 0.5 * (x[1] + y[0])) for x, y in itertools.pairwise(parents)]
    centre_old, centre_new = old[0][0] == 0.0, new[0][0] == 0.0
    if centre_old != centre_new:
        out.append(("centre-opens" if centre_old else "centre-closes", 0.0))
    return sorted(out, key=lambda e: (e[1], EVENT_KINDS.index(e[0])))


def region_events(t, regions: list[Region]) -> list[Event]:
    """Events read off a series' own levels: each at the first level that shows it."""
    return [
        (float(t[i]), kind, r)
        for i in range(1, len(regions))
        for kind, r in transition(regions[i - 1], regions[i])
    ]


def regions_on_grid(g: np.ndarray, t: np.ndarray, regions: list[Region]) -> list[Region]:
    """A series' regions on the levels ``g`` [k t/a_cr^2] (see the module notes).

    Shared levels are taken as they are; between two levels with the same number of
    intervals the edges are interpolated linearly (as b(t) is), otherwise the nearer
    level is taken, because a region cannot be interpolated across a topology change.
    """
    t = np.asarray(t, float)
    if len(t) < 2:
        return [regions[0]] * len(g)
    eps = 1e-9 * max(abs(t[-1]), 1.0)
    out = []
    for x in g:
        j = int(np.clip(np.searchsorted(t, x), 1, len(t) - 1))
        r0, r1 = regions[j - 1], regions[j]
        w = float(np.clip((x - t[j - 1]) / (t[j] - t[j - 1]), 0.0, 1.0))
        if abs(t[j] - x) <= eps or abs(t[j - 1] - x) <= eps or len(r0) != len(r1):
            out.append(r1 if w >= 0.5 else r0)
        else:
            out.append(
                tuple(
                    (p0 + w * (p1 - p0), q0 + w * (q1 - q0)) for (p0, q0), (p1, q1) in zip(r0, r1)
                )
            )
    return out


def edge_name(k: int) -> str:
    """``edge 3 (inner edge of interval 2)`` for the 0-based edge index ``k``."""
    return f"edge {k + 1} ({'inner' if k % 2 == 0 else 'outer'} edge of interval {k // 2 + 1})"
