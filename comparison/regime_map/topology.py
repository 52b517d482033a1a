"""Topology of one time level (``disk``, ``annulus``, ``disk+k ring(s)``, ``k annuli``)
and its run-length encoding over a run.

:data:`EVENT_KINDS` (plotting order) is the solvers' event contract of
:mod:`comparison.metrics`.
"""

from __future__ import annotations

from collections.abc import Sequence

from comparison.metrics import EVENT_KINDS

__all__ = ["EVENT_KINDS", "segments", "topology"]


def _shape(region) -> tuple[bool, int]:
    """(central disk?, number of intervals); ``r_in`` below 1e-12 a_cr counts as the axis
    (the FE's edges come back from metres with round-off)."""
    return (bool(region) and float(region[0][0]) <= 1e-12), len(region)


def topology(region) -> str:
    """Name of a region: ``disk``, ``annulus``, ``disk+k ring(s)``, ``k annuli``.

    Parameters
    ----------
    region : sequence of (r_in, r_out)
        Sorted intervals [a_cr]; ``r_in = 0`` for a central disk.
    """
    central, k = _shape(region)
    if k == 0:
        return "no contact"
    if central:
        return "disk" if k == 1 else f"disk+{k - 1} ring" + ("s" if k > 2 else "")
    return "annulus" if k == 1 else f"{k} annuli"


def segments(t: Sequence[float], regions: Sequence) -> list[dict]:
    """Run-length encoding of the topology over the levels.

    Returns
    -------
    list of dict
        ``topology``, ``intervals``, ``central``, ``t_start`` (its first level) and
        ``t_stop`` (the next segment's first level, or the last time of the run).
    """
    out: list[dict] = []
    for tn, reg in zip(t, regions):
        name = topology(reg)
        if not out or out[-1]["topology"] != name:
            central, k = _shape(reg)
            if out:
                out[-1]["t_stop"] = float(tn)
            out.append(
                {
                    "topology": name,
                    "intervals": k,
                    "central": central,
                    "t_start": float(tn),
                    "t_stop": float(tn),
                }
            )
    if out:
        out[-1]["t_stop"] = float(t[-1])
    return out
