"""The contact region as a set of rings, and the topology events between two levels.

A region is a sorted tuple of disjoint intervals ``((r_in, r_out), ...)`` in units of
``a_cr``, ascending, with ``r_in = 0.0`` exactly for a central disk.  The classical
quantities are derived from it: the outer radius ``a`` is the last ``r_out``; the inner
radius ``b`` is the first ``r_in`` (0 while the centre is in contact).

Topology events are named by :data:`EVENT_KINDS`; :func:`classify` reads them off two
consecutive regions by matching intervals that overlap.  The FE package keeps its own copy
of this convention (the two solvers do not import each other; docs/regions.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Interval = tuple[float, float]
Region = tuple[Interval, ...]

#: kind -> meaning (``r`` is the radius recorded with the event)
EVENT_KINDS: dict[str, str] = {
    "centre-opens": "the centre separates: the first interval's r_in leaves 0 (r = 0)",
    "centre-closes": "a central hole closes: the first r_in returns to 0 (r = 0)",
    "ring-separates": "an interval splits in two; r = middle of the new gap",
    "contact-appears": "a new interval appears in a gap or outside; r = its middle",
    "interval-vanishes": "an interval shrinks to nothing; r = its last middle",
    "merge": "two neighbouring intervals join; r = middle of the closed gap",
}


def make_region(edges: Sequence[float], central_disk: bool) -> Region:
    """Region from the sorted edge list of a solver (``r_in = 0`` implied for a disk).

    Parameters
    ----------
    edges : sequence of float
        Edge radii in ascending order [a_cr]: ``(a,)`` for a disk, ``(b, a)`` for an
        annulus, ``(b1, b2, a)`` for a disk plus a ring, ...
    central_disk : bool
        Whether the first interval starts on the axis.
    """
    e = [0.0] + [float(x) for x in edges] if central_disk else [float(x) for x in edges]
    if len(e) % 2:
        raise ValueError(f"an edge list of a region needs pairs, got {e}")
    return tuple((e[i], e[i + 1]) for i in range(0, len(e), 2))


def from_flags(edges: np.ndarray, active: np.ndarray) -> Region:
    """Region of a ring grid: each run of active rings is one interval.

    Parameters
    ----------
    edges : ndarray, shape (N + 1,)
        Ring edges [a_cr], ``edges[0] = 0``.
    active : ndarray of bool, shape (N,)
        Whether each ring is in contact.
    """
    act = np.asarray(active, bool)
    padded = np.concatenate([[False], act, [False]])
    starts = np.flatnonzero(~padded[:-1] & padded[1:])
    ends = np.flatnonzero(padded[:-1] & ~padded[1:])
    return tuple((float(edges[i]), float(edges[j])) for i, j in zip(starts, ends))


def outer_radius(region: Region) -> float:
    """``a``: the outermost edge [a_cr]."""
    return float(region[-1][1])


def inner_radius(region: Region) -> float:
    """``b``: the inner edge of the innermost interval (0 for a central disk) [a_cr]."""
    return float(region[0][0])


def _overlaps(i: Interval, j: Interval) -> bool:
    return min(i[1], j[1]) > max(i[0], j[0])


def classify(before: Region, after: Region) -> list[tuple[str, float]]:
    """Topology events between two consecutive regions, as ``(kind, r)`` pairs.

    Intervals are matched by overlap: an interval of ``before`` overlapping two of
    ``after`` has separated (``ring-separates``), two of ``before`` overlapping one of
    ``after`` have merged, one overlapping none has vanished, and an interval of ``after``
    overlapping none of ``before`` has appeared.  Independently, a centre in contact before
    and not after has opened (``centre-opens``, also when the central disk vanished), and
    the reverse closes it.  Events are returned in ascending ``r``.
    """
    events: list[tuple[str, float]] = []
    for i in before:
        kids = [j for j in after if _overlaps(i, j)]
        if not kids:
            events.append(("interval-vanishes", 0.5 * (i[0] + i[1])))
        for left, right in zip(kids[:-1], kids[1:]):
            events.append(("ring-separates", 0.5 * (left[1] + right[0])))
    for j in after:
        parents = [i for i in before if _overlaps(i, j)]
        if not parents:
            events.append(("contact-appears", 0.5 * (j[0] + j[1])))
        for left, right in zip(parents[:-1], parents[1:]):
            events.append(("merge", 0.5 * (left[1] + right[0])))
    # the centre's state, whichever interval change caused it (a vanishing central disk
    # opens the centre too): the same rule as fem_reference.regions
    if before and after:
        if before[0][0] == 0.0 and after[0][0] > 0.0:
            events.append(("centre-opens", 0.0))
        elif before[0][0] > 0.0 and after[0][0] == 0.0:
            events.append(("centre-closes", 0.0))
    return sorted(events, key=lambda e: e[1])


def topology(region: Region) -> str:
    """A short name: ``disk``, ``annulus``, ``disk+1 ring``, ``2 annuli``, ..."""
    k = len(region)
    if region[0][0] == 0.0:
        return "disk" if k == 1 else f"disk+{k - 1} ring" + ("s" if k > 2 else "")
    return "annulus" if k == 1 else f"{k} annuli"
