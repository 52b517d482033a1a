"""Region metrics: interval counts, edges and events of two series' contact regions on
their common grid (:func:`region_metrics`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .constants import EVENT_KINDS, Event
from .grid import _local_step, common_grid
from .regions import edge_name, regions_on_grid
from .series import Series


def _near_events(g: np.ndarray, ref: Series, test: Series) -> np.ndarray:
    """Levels within one step (the larger local step of the two) of an event of either."""
    ev_t = np.array([e[0] for e in ref.events + test.events])
    if not len(ev_t):
        return np.zeros(len(g), bool)
    step = np.array([max(_local_step(ref.t, x), _local_step(test.t, x)) for x in g])
    return np.min(np.abs(g[:, None] - ev_t[None, :]), axis=1) <= step * (1 + 1e-9)


def _count_check(g, near, rr, rt) -> dict[str, Any]:
    """Interval counts per level, except at the levels ``near`` an event."""
    n_ref = np.array([len(x) for x in rr])
    n_test = np.array([len(x) for x in rt])
    bad = np.nonzero((n_ref != n_test) & ~near)[0]
    first = (
        None
        if not len(bad)
        else {
            "t": float(g[bad[0]]),
            "count_ref": int(n_ref[bad[0]]),
            "count_test": int(n_test[bad[0]]),
        }
    )
    return {
        "count_mismatch": len(bad),
        "levels_judged": int((~near).sum()),
        "levels_near_events": int(near.sum()),
        "first_mismatch": first,
        "mismatch_t": g[bad].tolist(),
    }


def _edge_check(g, near, rr, rt) -> dict[str, Any]:
    """Per edge (matched by order where the counts agree) the max |difference| [a_cr].

    Every such level is judged. ``max_abs_away`` leaves out the levels ``near`` an event
    beside it: an edge born at an event moves like ``sqrt(t - t_e)``, so there its
    difference mostly says where inside the step each solver put the event.
    """
    edges: dict[str, dict[str, Any]] = {}
    for x, close, reg_r, reg_t in zip(g, near, rr, rt):
        if len(reg_r) != len(reg_t):
            continue
        er = [v for iv in reg_r for v in iv]
        et = [v for iv in reg_t for v in iv]
        for k, (u, v) in enumerate(zip(er, et)):
            e = edges.setdefault(
                edge_name(k),
                {
                    "max_abs": -1.0,
                    "t_at_max": None,
                    "near_event": False,
                    "max_abs_away": 0.0,
                    "levels": 0,
                },
            )
            e["levels"] += 1
            if abs(v - u) > e["max_abs"]:
                e.update(max_abs=abs(v - u), t_at_max=float(x), near_event=bool(close))
            if not close:
                e["max_abs_away"] = max(e["max_abs_away"], abs(v - u))
    worst = max(edges, key=lambda k: edges[k]["max_abs"], default=None)
    return {
        "edges": edges,
        "edge_max_abs": None if worst is None else edges[worst]["max_abs"],
        "edge_max_abs_away": max((e["max_abs_away"] for e in edges.values()), default=None),
        "worst_edge": worst,
    }


def canonical_order(events: list[Event], t: np.ndarray) -> list[Event]:
    """Events by time, those of one step (within the local step of the first) by kind.

    Two conditions met in one step (a central disk lost beside a ring: interval-vanishes
    and centre-opens) have no physical order, and solvers list them differently (by time
    inside the step, by radius, by name), so they are put in the order of
    :data:`EVENT_KINDS` before the sequences are compared.
    """
    out, group = [], []
    for e in sorted(events, key=lambda e: e[0]):
        if group and e[0] - group[0][0] > _local_step(t, group[0][0]) * (1 + 1e-9):
            out += sorted(group, key=lambda g: EVENT_KINDS.index(g[1]))
            group = []
        group.append(e)
    return out + sorted(group, key=lambda g: EVENT_KINDS.index(g[1]))


def _event_check(ref: Series, test: Series, t_lo: float, t_hi: float) -> dict[str, Any]:
    """Pairs of events in order; their time differences in (larger local) steps."""
    eps = 1e-9 * max(abs(t_hi), 1.0)

    def inside(ev):
        return [e for e in ev if t_lo - eps <= e[0] <= t_hi + eps]

    er = canonical_order(inside(ref.events), ref.t)
    et = canonical_order(inside(test.events), test.t)
    pairs = []
    for (tr, kr, r_r), (tt, kt, r_t) in zip(er, et):
        step = max(_local_step(ref.t, tr), _local_step(test.t, tt))
        pairs.append(
            {
                "kind_ref": kr,
                "kind_test": kt,
                "t_ref": tr,
                "t_test": tt,
                "r_ref": r_r,
                "r_test": r_t,
                "dt": abs(tt - tr),
                "step": step,
                "steps": abs(tt - tr) / step,
            }
        )
    same = [e[1] for e in er] == [e[1] for e in et]
    steps = max((p["steps"] for p in pairs), default=0.0) if same else float("inf")
    return {
        "events_ref": er,
        "events_test": et,
        "event_pairs": pairs,
        "sequence_ok": same,
        "event_max_steps": steps,
        "event_max_dt": max((p["dt"] for p in pairs), default=0.0),
    }


def region_metrics(ref: Series, test: Series) -> dict[str, Any]:
    """Interval counts, edges and events of the two contact regions (module notes)."""
    g = common_grid(ref.t, test.t)
    rr = regions_on_grid(g, ref.t, ref.regions)
    rt = regions_on_grid(g, test.t, test.regions)
    near = _near_events(g, ref, test)
    m = {
        "provenance": {ref.label: dict(ref.provenance), test.label: dict(test.provenance)},
        **_count_check(g, near, rr, rt),
        **_edge_check(g, near, rr, rt),
        **_event_check(ref, test, float(g[0]), float(g[-1])),
    }
    first = m["first_mismatch"]
    names = {
        ref.label: [e[1] for e in m["events_ref"]],
        test.label: [e[1] for e in m["events_test"]],
    }
    m["where"] = {
        "count_mismatch": ""
        if first is None
        else f"first at t = {first['t']:.4g}: {first['count_ref']} vs {first['count_test']} "
        f"intervals",
        "edge_max_abs": _edge_where(m),
        "event_max_steps": _event_where(m, names),
    }
    return m


def _edge_where(m: dict[str, Any]) -> str:
    if m["worst_edge"] is None:
        return ""
    e = m["edges"][m["worst_edge"]]
    return f"{m['worst_edge']}, t = {e['t_at_max']:.4g}" + (
        f" (within one step of an event; away from events {m['edge_max_abs_away']:.3g})"
        if e["near_event"]
        else ""
    )


def _event_where(m: dict[str, Any], names: dict[str, list[str]]) -> str:
    if not m["sequence_ok"]:
        return "event sequences differ: " + "; ".join(
            f"{lab}: {', '.join(k) or 'none'}" for lab, k in names.items()
        )
    if not m["event_pairs"]:
        return ""
    p = max(m["event_pairs"], key=lambda q: q["steps"])
    return f"{p['kind_ref']} at t = {p['t_ref']:.4g} vs {p['t_test']:.4g}"
