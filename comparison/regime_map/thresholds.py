"""Thresholds of the map: the smallest a0 showing each feature, bracketed between
neighbouring map points.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

#: threshold name -> does a run's segment list show the feature?
FEATURES: dict[str, Callable[[list[dict]], bool]] = {
    "centre opens": lambda segs: any(not s["central"] for s in segs),
    "separated ring": lambda segs: any(s["intervals"] >= 2 for s in segs),
    "two annuli": lambda segs: any(not s["central"] and s["intervals"] >= 2 for s in segs),
}


def bracket(a0s: Sequence[float], has: Sequence[bool | None]) -> dict:
    """Bracket the smallest a0 with a feature between neighbouring points of the sweep.

    Parameters
    ----------
    a0s : sequence of float
        The swept a0, any order.
    has : sequence of bool or None
        Feature present / absent / unknown (the run failed), aligned with ``a0s``.

    Returns
    -------
    dict
        ``lo`` (largest a0 below ``hi`` known without it; None if ``hi`` is the first
        known point), ``hi`` (smallest a0 with it; None if never seen), ``failed_between``
        (failed a0 inside the bracket), ``absent_above`` (a0 above ``hi`` without it).
    """
    pts = sorted(zip(map(float, a0s), has))
    hi = next((x for x, h in pts if h), None)
    below = [x for x, h in pts if h is False and (hi is None or x < hi)]
    lo = below[-1] if below else None
    return {
        "lo": lo,
        "hi": hi,
        "failed_between": [
            x for x, h in pts if h is None and (lo is None or x > lo) and (hi is None or x < hi)
        ],
        "absent_above": [x for x, h in pts if h is False and hi is not None and x > hi],
    }


def thresholds(points: Sequence[dict]) -> dict[str, dict]:
    """:func:`bracket` of every feature of :data:`FEATURES` over the map points
    (``{"a0", "result"}`` dicts, ``result`` None for a failed run)."""
    a0s = [p["a0"] for p in points]
    return {
        name: bracket(
            a0s, [None if p["result"] is None else bool(f(p["result"]["segments"])) for p in points]
        )
        for name, f in FEATURES.items()
    }
