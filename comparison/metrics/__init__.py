"""Agreement metrics between two dimensionless solutions, and the verdict per quantity.

Everything here is dimensionless (time ``k t / a_cr^2``, length ``a_cr``, pressure
``P / a_cr^2``, temperature ``T0``, approach ``Delta(0)``). The first series passed to
:func:`compare` is the reference (the integral-equation solution); relative differences
are taken with respect to it.

Rules (also printed in the report):

* **Common time grid**: inside the overlap ``[0, min(t_end)]``, the time levels both solvers
  share (at least ``MIN_SHARED`` and a fifth of the coarser grid), so neither is
  interpolated; otherwise the levels of the solver with fewer levels, the other solver
  interpolated with monotone cubics (PCHIP; linear for b(t)). Linear interpolation across
  the sqrt(t)-like start of T(0,t) alone puts a 1% "difference" on T at the first level of
  non-nested grids (dt 1/60 against 0.01).
* **a(t)**: ``|a_test - a_ref| / a_ref`` on that grid; max and RMS.
* **b(t)**: max ``|b_test - b_ref|`` [a_cr]. Opening/closing times of the annulus are read
  off each solver's own levels (first level with ``b > B_EPS`` after one with ``b <= B_EPS``,
  and back); the timing agrees when both have the same events and each pair differs by at
  most one time step (the larger local step of the two solvers).
* **T(r,t)**: relative difference only where the reference is not tiny, i.e.
  ``|T_ref| >= T_TINY * max_t |T_ref|`` (5% of its peak over the run); the absolute
  difference normalised by that peak is reported everywhere beside it.
* **Delta0**: the half-space's approach grows without bound (``ln t``) and a truncated FE
  body has its own elastic compliance, so only increments ``Delta0(t) - Delta0(0)`` are
  compared, and only when the scene gives ``approach_abs``.
* **p(r)**: at each requested time, both profiles (zero outside their support) on a common
  uniform radial grid of ``N_R`` points over ``[0, max a]``; relative L2 difference with the
  area weight ``r dr``, and the signed relative difference of the peak value.
* **Contact regions** (any shape: a sorted tuple of disjoint intervals ``(r_in, r_out)``
  per level, ``r_in = 0.0`` for a central disk). On the common grid each solver's region is
  its own level there (shared levels), else its edges interpolated linearly between the
  bracketing levels when those have the same number of intervals, else its nearest level.
  *Count*: the number of intervals must agree at every level except within one step (the
  larger local step of the two solvers) of an event of either solver; reported: the
  disagreeing levels and the first one. *Edges*: where the counts agree, edges are matched
  by order (edge ``2k-1`` inner, ``2k`` outer edge of interval ``k``); per edge the max
  ``|r_test - r_ref|`` [a_cr] over all those levels (judged), and beside it the max away
  from events (an edge born at an event grows like ``sqrt(t - t_e)``, so next to the event
  its difference mostly reflects the event times). *Events* ``(t, kind, r)``: the same kinds
  in the same order (events of one step ordered by kind, :func:`canonical_order`), each
  pair of times compared in steps of the larger local step of the two solvers (infinitely
  many steps when the sequences differ).
* **Regions of older results**: a result without ``regions`` (stored before the solvers
  reported them) gets them from ``a`` and ``b`` (a disk if ``b <= B_EPS``, else the
  annulus ``(b, a)``), split by the gap ``stats["separated_ring"]`` where the fast BIE
  scheme recorded one; a result without ``stats["events"]`` gets its events read off its
  regions by :func:`region_events`. A present ``regions`` field is always used as it is,
  and each series records where its regions and events came from (``provenance``), which
  the report prints.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from comparison.io import jsonable

B_EPS = 1e-9  # b above this [a_cr] counts as an open annulus
T_TINY = 0.05  # T counts as tiny below this fraction of the reference's peak
N_R = 401  # points of the common radial grid
MIN_SHARED = 10  # shared time levels needed to compare on them alone

#: the event kinds of the solvers' ``stats["events"]`` contract, in the order used to sort
#: simultaneous events at the same radius
EVENT_KINDS = (
    "centre-opens",
    "centre-closes",
    "ring-separates",
    "contact-appears",
    "interval-vanishes",
    "merge",
)
Region = tuple[tuple[float, float], ...]
Event = tuple[float, str, float]

#: tolerance key -> (metric group, metric name)
CHECKS: dict[str, tuple[str, str]] = {
    "radius_rel": ("radius", "max_rel"),
    "radius_rms_rel": ("radius", "rms_rel"),
    "inner_radius_abs": ("inner_radius", "max_abs"),
    "temperature_rel": ("temperature", "max_rel"),
    "pressure_rel_l2": ("pressure", "max_rel_l2"),
    "pressure_peak_rel": ("pressure", "max_abs_peak_rel"),
    "approach_abs": ("approach", "max_abs_increment"),
    "region_count": ("regions", "count_mismatch"),
    "edge_abs": ("regions", "edge_max_abs"),
    "event_time_steps": ("regions", "event_max_steps"),
}


@dataclass
class Series:
    """One solver's dimensionless solution (the neutral form metrics and reports use).

    ``t`` in k t/a_cr^2; ``a``, ``b`` and the edges of ``regions`` in a_cr; ``events`` as
    ``(t, kind, r)`` with ``kind`` in :data:`EVENT_KINDS`. Without ``regions`` they are
    derived from ``a`` and ``b`` (see the module notes); without ``events`` they come from
    ``stats["events"]``, else from the regions. ``provenance`` says which, per field.
    """

    label: str
    t: np.ndarray
    a: np.ndarray
    b: np.ndarray | None = None
    delta0: np.ndarray | None = None
    temperature: dict[float, np.ndarray] = field(default_factory=dict)
    pressure: dict[float, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    regions: list[Region] | None = None
    events: list[Event] | None = None
    provenance: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        self._init_regions()
        self._init_events()

    def _init_regions(self) -> None:
        """The solver's regions, checked; without them the documented fallback."""
        if self.regions is None:
            self.regions, how = regions_from_radii(self.a, self.b, self.stats.get("separated_ring"))
            self.provenance.setdefault("regions", how)
        else:
            self.regions = [
                check_region(reg, f"{self.label}: regions[{i}]")
                for i, reg in enumerate(self.regions)
            ]
            self.provenance.setdefault("regions", "solver")
        if len(self.regions) != len(self.t):
            raise ValueError(
                f"{self.label}: {len(self.regions)} regions for {len(self.t)} "
                "time levels (one region per level expected)"
            )

    def _init_events(self) -> None:
        """Events given, else ``stats["events"]``, else read off the regions."""
        if self.events is None and self.stats.get("events") is not None:
            self.events = self.stats["events"]
        if self.events is None:
            self.events = region_events(self.t, self.regions)
            self.provenance.setdefault("events", "derived from the regions")
        else:
            self.events = [
                _event(e, f"{self.label}: events[{i}]") for i, e in enumerate(self.events)
            ]
            self.provenance.setdefault("events", "solver")

    @classmethod
    def from_result(cls, label: str, res) -> Series:
        """From a bie_solver Result, a dimensionless FE result, or a dict of the same keys."""
        get = (
            (lambda k, d=None: res.get(k, d))
            if isinstance(res, dict)
            else (lambda k, d=None: getattr(res, k, d))
        )

        def arr(x):
            return None if x is None else np.asarray(x, dtype=float)

        pressure = {}
        for tp, rp in (get("pressure") or {}).items():
            r, p = (rp["r"], rp["p"]) if isinstance(rp, dict) else rp
            pressure[float(tp)] = (arr(r), arr(p))
        return cls(
            label=label,
            t=arr(get("t")),
            a=arr(get("a")),
            b=arr(get("b")),
            delta0=arr(get("delta0")),
            temperature={float(r): arr(v) for r, v in (get("temperature") or {}).items()},
            pressure=pressure,
            stats=dict(get("stats") or {}),
            regions=get("regions"),
            events=get("events"),
            provenance=dict(get("provenance") or {}),
        )

    def to_json(self) -> dict[str, Any]:
        """Plain lists; keys of the dicts as repr strings of floats.

        ``regions``: one list per level of ``[r_in, r_out]`` pairs; ``events``: a list of
        ``[t, kind, r]``.
        """

        def lst(x):
            return None if x is None else np.asarray(x, dtype=float).tolist()

        return {
            "label": self.label,
            "t": lst(self.t),
            "a": lst(self.a),
            "b": lst(self.b),
            "delta0": lst(self.delta0),
            "temperature": {repr(r): lst(v) for r, v in self.temperature.items()},
            "pressure": {
                repr(tp): {"r": lst(r), "p": lst(p)} for tp, (r, p) in self.pressure.items()
            },
            "regions": [[list(iv) for iv in reg] for reg in self.regions],
            "events": [list(e) for e in self.events],
            "provenance": dict(self.provenance),
            "stats": jsonable(self.stats),
        }


# ------------------------------------------------------------------------------ regions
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


# ---------------------------------------------------------------------------- time grid
def common_grid(t_ref: np.ndarray, t_test: np.ndarray) -> np.ndarray:
    """The time levels on which two series are compared (see the module notes).

    The levels both solvers share (equal within ``1e-9 t_end``) inside the overlap
    ``[0, min t_end]``, when there are at least :data:`MIN_SHARED` of them and at least
    a fifth of the coarser grid; otherwise the coarser solver's levels in the overlap.
    """
    t_ref, t_test = np.asarray(t_ref, float), np.asarray(t_test, float)
    t_lo, t_hi = max(t_ref[0], t_test[0]), min(t_ref[-1], t_test[-1])
    eps = 1e-9 * max(abs(t_hi), 1.0)
    coarse, fine = (t_ref, t_test) if len(t_ref) <= len(t_test) else (t_test, t_ref)
    g = coarse[(coarse >= t_lo - eps) & (coarse <= t_hi + eps)]
    j = np.clip(np.searchsorted(fine, g), 1, len(fine) - 1)
    near = np.minimum(np.abs(fine[j] - g), np.abs(fine[j - 1] - g))
    shared = g[near <= eps]
    if len(shared) >= max(MIN_SHARED, len(g) // 5):
        return shared
    return g


def on_grid(g: np.ndarray, t: np.ndarray, y: np.ndarray, smooth: bool = True) -> np.ndarray:
    """Series ``y(t)`` on the levels ``g``: exact at shared levels, else interpolated.

    Smooth series use monotone cubic (PCHIP) interpolation, an order of magnitude closer
    than straight lines except in the first interval of a sqrt(t)-like start (which is why
    shared levels are preferred); ``smooth=False`` (b(t), which jumps when
    an annulus opens) interpolates linearly.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if not smooth or len(t) < 3:
        return np.interp(g, t, y)
    from scipy.interpolate import PchipInterpolator

    out = PchipInterpolator(t, y, extrapolate=False)(g)
    # snap exactly onto the data at shared levels (PCHIP reproduces them to round-off)
    j = np.clip(np.searchsorted(t, g), 0, len(t) - 1)
    hit = np.abs(t[j] - g) <= 1e-9 * max(abs(t[-1]), 1.0)
    out[hit] = y[j[hit]]
    return out


def radius_metrics(ref: Series, test: Series) -> dict[str, Any]:
    """Max and RMS relative difference of a(t) on the common grid (series included)."""
    g = common_grid(ref.t, test.t)
    ar = on_grid(g, ref.t, ref.a)
    at = on_grid(g, test.t, test.a)
    rel = np.abs(at - ar) / np.abs(ar)
    k = int(np.argmax(rel))
    return {
        "max_rel": float(rel[k]),
        "t_at_max": float(g[k]),
        "rms_rel": float(np.sqrt(np.mean(rel**2))),
        "grid_points": len(g),
        "grid_t": g.tolist(),
        "rel_diff": rel.tolist(),
        "signed_rel_diff": ((at - ar) / np.abs(ar)).tolist(),
    }


def annulus_events(t: np.ndarray, b: np.ndarray) -> list[tuple[str, float]]:
    """Opening and closing times of the annulus on a series' own levels."""
    open_ = np.asarray(b) > B_EPS
    ev = []
    for i in range(1, len(t)):
        if open_[i] and not open_[i - 1]:
            ev.append(("open", float(t[i])))
        elif open_[i - 1] and not open_[i]:
            ev.append(("close", float(t[i])))
    return ev


def _local_step(t: np.ndarray, at: float) -> float:
    i = int(np.clip(np.searchsorted(t, at), 1, len(t) - 1))
    return float(t[i] - t[i - 1])


def inner_radius_metrics(ref: Series, test: Series) -> dict[str, Any]:
    """|b_test - b_ref| and the agreement of the annulus' opening/closing times."""
    g = common_grid(ref.t, test.t)
    br = on_grid(g, ref.t, ref.b, smooth=False)
    bt = on_grid(g, test.t, test.b, smooth=False)
    diff = np.abs(bt - br)
    t_hi = g[-1]
    ev_r = [e for e in annulus_events(ref.t, ref.b) if e[1] <= t_hi]
    ev_t = [e for e in annulus_events(test.t, test.b) if e[1] <= t_hi]
    pairs, timing_ok = [], len(ev_r) == len(ev_t)
    for (kr, tr), (kt, tt) in zip(ev_r, ev_t):
        step = max(_local_step(ref.t, tr), _local_step(test.t, tt))
        ok = kr == kt and abs(tt - tr) <= step * (1 + 1e-9)
        timing_ok &= ok
        pairs.append({"kind": kr, "t_ref": tr, "t_test": tt, "dt_allowed": step, "ok": bool(ok)})
    return {
        "max_abs": float(diff.max()),
        "t_at_max": float(g[int(np.argmax(diff))]),
        "b_max_ref": float(br.max()),
        "b_max_test": float(bt.max()),
        "events_ref": ev_r,
        "events_test": ev_t,
        "event_pairs": pairs,
        "timing_ok": bool(timing_ok),
    }


def temperature_metrics(ref: Series, test: Series) -> dict[str, Any]:
    """T(r,t) relative difference where the reference is not tiny, per radius and worst."""
    out: dict[str, Any] = {
        "rule": f"relative difference where |T_ref| >= {T_TINY:g} max|T_ref|",
        "radii": {},
    }
    worst = 0.0
    for r in sorted(set(ref.temperature) & set(test.temperature)):
        g = common_grid(ref.t, test.t)
        tr = on_grid(g, ref.t, ref.temperature[r])
        tt = on_grid(g, test.t, test.temperature[r])
        peak = float(np.max(np.abs(tr)))
        mask = np.abs(tr) >= T_TINY * peak if peak > 0 else np.zeros_like(tr, bool)
        rel = np.abs(tt[mask] - tr[mask]) / np.abs(tr[mask]) if mask.any() else np.array([0.0])
        t_max = float(g[mask][int(np.argmax(rel))]) if mask.any() else None
        entry = {
            "max_rel": float(rel.max()),
            "t_at_max": t_max,
            "points_judged": int(mask.sum()),
            "max_abs_over_peak": float(np.max(np.abs(tt - tr)) / peak) if peak > 0 else 0.0,
            "peak_ref": peak,
            "final_ref": float(tr[-1]),
            "final_test": float(tt[-1]),
            "judged_t": g[mask].tolist(),
            "judged_signed_rel": ((tt[mask] - tr[mask]) / np.abs(tr[mask])).tolist(),
        }
        out["radii"][repr(r)] = entry
        worst = max(worst, entry["max_rel"])
    if out["radii"]:
        out["max_rel"] = worst
    return out


def approach_metrics(ref: Series, test: Series) -> dict[str, Any]:
    """Difference of the increments Delta0(t) - Delta0(0) (see the module notes)."""
    g = common_grid(ref.t, test.t)
    dr = on_grid(g, ref.t, ref.delta0) - ref.delta0[0]
    dt_ = on_grid(g, test.t, test.delta0) - test.delta0[0]
    return {
        "max_abs_increment": float(np.max(np.abs(dt_ - dr))),
        "final_increment_ref": float(dr[-1]),
        "final_increment_test": float(dt_[-1]),
    }


def _nearest(d: dict, t: float):
    if not d:
        return None
    k = min(d, key=lambda x: abs(x - t))
    return k, d[k]


def pressure_pair(r1, p1, r2, p2, n: int = N_R) -> dict[str, float]:
    """Relative L2 (area weight ``r dr``) and peak difference of two radial profiles."""

    def support(r, p):
        nz = np.nonzero(np.asarray(p) > 0)[0]
        return float(r[nz[-1]]) if len(nz) else float(r[-1])

    rmax = max(support(r1, p1), support(r2, p2))
    # a profile that stops at its last contact node is zero beyond its grid
    rr = np.linspace(0.0, rmax * (1 + 1e-9), n)
    q1 = np.interp(rr, r1, p1, right=0.0)
    q2 = np.interp(rr, r2, p2, right=0.0)
    num = np.trapezoid((q2 - q1) ** 2 * rr, rr)
    den = np.trapezoid(q1**2 * rr, rr)
    peak1, peak2 = float(q1.max()), float(q2.max())
    return {
        "rel_l2": float(np.sqrt(num / den)),
        "peak_ref": float(np.max(p1)),
        "peak_test": float(np.max(p2)),
        "peak_rel": (float(np.max(p2)) - float(np.max(p1))) / float(np.max(p1)),
        "r_peak_ref": float(np.asarray(r1)[int(np.argmax(p1))]),
        "r_peak_test": float(np.asarray(r2)[int(np.argmax(p2))]),
        "grid_peak_ref": peak1,
        "grid_peak_test": peak2,
    }


def pressure_metrics(ref: Series, test: Series, times) -> dict[str, Any]:
    """Per requested time: the snapshot of each solver nearest to it, compared."""
    out: dict[str, Any] = {"times": {}}
    for tq in times:
        a, b = _nearest(ref.pressure, tq), _nearest(test.pressure, tq)
        if a is None or b is None:
            continue
        m = pressure_pair(a[1][0], a[1][1], b[1][0], b[1][1])
        m.update(t_ref=float(a[0]), t_test=float(b[0]))
        out["times"][repr(float(tq))] = m
    if out["times"]:
        out["max_rel_l2"] = max(m["rel_l2"] for m in out["times"].values())
        out["max_abs_peak_rel"] = max(abs(m["peak_rel"]) for m in out["times"].values())
    return out


# ------------------------------------------------------------------------------ compare
def compare(
    ref: Series,
    test: Series,
    tolerances: dict[str, float],
    *,
    pressure_times=(),
    want_radius: bool = True,
) -> dict[str, Any]:
    """All metrics the two series support, and the verdict against ``tolerances``.

    Returns
    -------
    dict
        ``metrics`` (groups as in the module notes) and ``verdict``: per tolerance key,
        ``value``, ``tolerance``, ``pass`` and ``excess`` (value/tolerance - 1 when failed),
        plus the annulus timing check whenever either solver opens an annulus, and
        ``overall`` ("pass"/"fail"; "not judged" when no tolerance applies).
    """
    metrics: dict[str, Any] = {"reference": ref.label, "test": test.label}
    if want_radius:
        metrics["radius"] = radius_metrics(ref, test)
        if ref.b is not None and test.b is not None:
            metrics["inner_radius"] = inner_radius_metrics(ref, test)
        metrics["regions"] = region_metrics(ref, test)
    if ref.temperature and test.temperature:
        metrics["temperature"] = temperature_metrics(ref, test)
    if pressure_times and ref.pressure and test.pressure:
        metrics["pressure"] = pressure_metrics(ref, test, pressure_times)
    if "approach_abs" in tolerances and ref.delta0 is not None and test.delta0 is not None:
        metrics["approach"] = approach_metrics(ref, test)
    return {"metrics": metrics, "verdict": verdict(metrics, tolerances)}


def verdict(metrics: dict[str, Any], tolerances: dict[str, float]) -> dict[str, Any]:
    """Judge every metric that has a tolerance; a tolerance without its metric is reported."""
    checks: dict[str, Any] = {}
    for key, tol in tolerances.items():
        group, name = CHECKS[key]
        value = metrics.get(group, {}).get(name)
        if value is None:
            checks[key] = {
                "value": None,
                "tolerance": tol,
                "pass": None,
                "note": f"not measured (no {group} output from both solvers)",
            }
            continue
        ok = bool(value <= tol)
        checks[key] = {
            "value": value,
            "tolerance": tol,
            "pass": ok,
            "excess": _excess(value, tol, ok),
            "where": _where(metrics[group], name),
        }
        if checks[key]["excess"] is None:  # no ratio to print: say what was measured
            checks[key]["note"] = f"{value:g} where at most {tol:g} is allowed" + (
                f" ({checks[key]['where']})" if checks[key]["where"] else ""
            )
    ir = metrics.get("inner_radius")
    if ir and (ir["events_ref"] or ir["events_test"]):
        checks["annulus_timing"] = {
            "value": f"{len(ir['events_ref'])} vs {len(ir['events_test'])} events",
            "tolerance": "same events, each within one time step",
            "pass": ir["timing_ok"],
            "excess": 0.0 if ir["timing_ok"] else None,
        }
    judged = [c["pass"] for c in checks.values() if c["pass"] is not None]
    overall = "not judged" if not judged else ("pass" if all(judged) else "fail")
    return {
        "checks": checks,
        "overall": overall,
        "failed": [k for k, c in checks.items() if c["pass"] is False],
    }


def _excess(value: float, tol: float, ok: bool) -> float | None:
    """value/tol - 1 of a failed check; None when that ratio means nothing (a tolerance
    of 0, as for region_count, or an unmatched event sequence, whose value is inf)."""
    if ok:
        return 0.0
    return value / tol - 1.0 if tol > 0 and np.isfinite(value) else None


def _where(m: dict[str, Any], name: str) -> str:
    """Where a worst value occurs, for messages ("t = 2.58", "r = 0.0, t = 0.01")."""
    if isinstance(m.get("where"), dict):
        return m["where"].get(name, "")
    if "t_at_max" in m:
        return f"t = {m['t_at_max']:.4g}"
    if "radii" in m:
        r, e = max(m["radii"].items(), key=lambda kv: kv[1]["max_rel"])
        return f"r = {r}, t = {e['t_at_max']:.4g}" if e.get("t_at_max") is not None else f"r = {r}"
    if "times" in m:
        key = "rel_l2" if name == "max_rel_l2" else "peak_rel"
        t, _ = max(m["times"].items(), key=lambda kv: abs(kv[1][key]))
        return f"t = {t}"
    return ""


# --------------------------------------------------------------------------- claims aids
def linear_slope(t, a, a_inf: float | None = None) -> dict[str, float] | None:
    """Least-squares slope of a(t) over the first half of the drop towards ``a_inf``.

    Rule: points with ``a >= a0 - (a0 - a_inf)/2`` (``a_inf`` default: the last value);
    the paper's "nearly linear" stretch. None when fewer than three points qualify.
    """
    t, a = np.asarray(t, float), np.asarray(a, float)
    a_inf = float(a[-1]) if a_inf is None else float(a_inf)
    below = np.nonzero(a < a[0] - 0.5 * (a[0] - a_inf))[0]
    sel = np.zeros(len(a), bool)
    sel[: below[0] if len(below) else len(a)] = True  # the contiguous initial stretch
    if sel.sum() < 3:
        return None
    c = np.polyfit(t[sel], a[sel], 1)
    return {"slope": float(c[0]), "t_window": float(t[sel][-1]), "points": int(sel.sum())}
