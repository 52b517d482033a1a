"""The sweep tasks: one BIE map point (:func:`map_run`), one FE spot-check
(:func:`fem_run`). They are submitted to the executor by name, so they stay at module
level here.
"""

from __future__ import annotations

import itertools
import math
import time

import bie_solver
from comparison.adapters import run_fem

from .settle import _next_t_end, first_t_end, settle_time
from .topology import segments


def _events(stats) -> list[list]:
    return [[float(te), str(kind), float(r)] for te, kind, r in (stats.get("events") or [])]


def map_run(spec: dict) -> dict:
    """The sweep task of one map point: BIE fast runs until settled or ``t_max``.

    Parameters
    ----------
    spec : dict
        ``a0`` [-], ``t_max`` [k t/a_cr^2], ``tol`` [-], ``strategy`` (:data:`STRATEGY`);
        optional ``t_first``: the first ``t_end`` (a probe: one attempt when it equals
        ``t_max``).

    Returns
    -------
    dict
        ``a0``, ``a_steady`` [a_cr], ``t`` and ``a`` of the last attempt, ``segments``,
        ``events`` (``[t, kind, r]``), ``settle_t`` (None: not settled), ``t_end``,
        ``a_final``, ``rel_final`` (``a_final / a_steady - 1``), ``dt``, ``attempts``
        (``t_end``, ``wall_s``, ``settled``) and ``wall_s`` (all attempts) [s].
    """

    a0, t_max, tol = float(spec["a0"]), float(spec["t_max"]), float(spec["tol"])
    a_s = float(bie_solver.steady_radius(a0))
    t_end, attempts = spec.get("t_first") or first_t_end(a0, t_max, tol), []
    while True:
        t0 = time.perf_counter()
        res = bie_solver.solve(a0, t_end)
        ts = settle_time(res.t, res.regions, res.a, a_s, tol)
        attempts.append(
            {"t_end": t_end, "wall_s": time.perf_counter() - t0, "settled": ts is not None}
        )
        if ts is not None or t_end >= t_max:
            break
        t_end = t_max if len(attempts) >= 2 else _next_t_end(res, a_s, tol, t_end, t_max)
    return {
        "a0": a0,
        "a_steady": a_s,
        "t": res.t.tolist(),
        "a": res.a.tolist(),
        "segments": segments(res.t, res.regions),
        "events": _events(res.stats),
        "settle_t": ts,
        "t_end": float(res.t[-1]),
        "a_final": float(res.a[-1]),
        "rel_final": float(res.a[-1] / a_s - 1.0),
        "dt": float(res.stats.get("dt", 0.0)),
        "attempts": attempts,
        "wall_s": sum(x["wall_s"] for x in attempts),
    }


def _regions_from_ab(a, b) -> list:
    return [((0.0, float(x)),) if y <= 0 else ((float(y), float(x)),) for x, y in zip(a, b)]


def _events_from_segments(segs: list[dict]) -> list[list]:
    """Centre events read off a disk/annulus sequence (the a/b fallback has nothing else)."""
    out = []
    for prev, nxt in itertools.pairwise(segs):
        if prev["central"] != nxt["central"]:
            kind = "centre-closes" if nxt["central"] else "centre-opens"
            out.append([nxt["t_start"], kind, 0.0])
    return out


def fem_run(spec: dict) -> dict:
    """The sweep task of one FE spot-check: ``a0`` on mesh ``level`` to ``t_end``.

    Through :func:`comparison.adapters.run_fem` (the SI inputs of
    :func:`comparison.mapping.parameters_for_a0`, the series back in k t/a_cr^2 and a_cr).
    When the FE result carries no ``regions``/``events`` yet, they are built from ``a``,
    ``b`` (disk or annulus) and ``regions_source`` says so.

    Returns
    -------
    dict
        ``t``, ``a``, ``b``, ``segments``, ``events``, ``regions_source``, ``dt``
        [k t/a_cr^2], ``level``, ``unknowns``, ``wall_s`` [s].
    """
    d = run_fem(spec["t_end"], a0=spec["a0"], level=spec["level"]).data
    source = "fem regions" if "regions" in d else "a/b fallback (FE result has no regions)"
    regions = d.get("regions") or _regions_from_ab(d["a"], d["b"])
    segs = segments(d["t"], regions)
    events = d.get("events")
    events = (
        [[float(e[0]), str(e[1]), float(e[2])] for e in events]
        if events is not None
        else _events_from_segments(segs)
    )
    return {
        "t": d["t"].tolist(),
        "a": d["a"].tolist(),
        "b": d["b"].tolist(),
        "segments": segs,
        "events": events,
        "regions_source": source,
        "dt": float(d["t"][1] - d["t"][0]) if len(d["t"]) > 1 else 0.0,
        "level": spec["level"],
        "unknowns": d["stats"].get("unknowns"),
        "wall_s": float(d["stats"].get("wall_s", math.nan)),
    }
