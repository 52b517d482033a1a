"""Regime map of the contact topology over a0 (``crosscheck map``).

For log-spaced ``a0`` the BIE fast scheme (default dt and basis) runs until the contact is
a disk again within ``tol`` (1%) of ``bie_solver.steady_radius(a0)``, or until ``t_max``.
Units: time ``k t / a_cr^2``, lengths ``a_cr``.

*Topology* of one time level (:func:`topology`), from its region (sorted intervals
``(r_in, r_out)``, ``r_in = 0`` for a central disk): ``disk``, ``annulus``,
``disk+k ring(s)``, ``k annuli`` (``no contact`` for an empty region).

*Settle time*: the first level from which every later level of the run is a disk within
``tol`` of the steady radius (None: not settled by the end of the run).

*Strategy* (``bie_solver.solve`` takes a fixed ``t_end`` and cannot continue a run):
a first run to :func:`first_t_end` (from settle times measured once); if it has not settled,
the decay ``|a - a_s| ~ C t^-q`` fitted on its tail predicts the settle time
(:func:`predict_settle`) and the run is redone to 1.2 times that (at least 1.5 times the
last ``t_end``, capped at ``t_max``); a third attempt, if needed, runs to ``t_max``.
Measured: a0 = 0.3 settles at t = 0.13 but a run to t = 40 costs 35 s (the history sum grows
like sqrt(steps)), and a0 = 50 to t = 40 costs 6-12 min, most of it in the ring phase
(t = 10 to 22), so running every a0 to ``t_max`` wastes time and a second attempt is
costly: the first guess is generous, and the runs start largest a0 first.

Every run (an ``a0`` with its ``t_max``, ``tol`` and :data:`STRATEGY`, keyed with the solver
code version) goes through :func:`comparison.sweep.run_sweep` on any executor, so an
interrupted map resumes; a run that raises is recorded as failed with its message. FE
spot-checks (:func:`fem_run`) compare the topology sequence and event times at a few a0.
Output (:func:`write_map`): ``regime_map.png``, ``events.csv``/``events.md``, ``map.md``,
``map.html`` and ``map.json``.
"""

from __future__ import annotations

import base64
import csv
import html
import itertools
import json
import math
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import bie_solver
from comparison.adapters import run_fem
from comparison.convergence import case_code_version
from comparison.io import jsonable
from comparison.sweep import run_sweep

__all__ = [
    "EVENT_KINDS",
    "FEATURES",
    "MapStudy",
    "bracket",
    "compare_fem",
    "default_a0s",
    "fem_run",
    "first_t_end",
    "map_run",
    "predict_settle",
    "run_map",
    "segments",
    "settle_time",
    "thresholds",
    "topology",
    "write_map",
]

#: defaults of the study (dimensionless: a_cr, k t / a_cr^2)
A0_MIN, A0_MAX, POINTS, T_MAX, TOL = 0.3, 50.0, 25, 40.0, 0.01
#: part of the run keys: bump it when the settle strategy of :func:`map_run` changes
STRATEGY = "extend-v3"
#: FE spot-checks: target a0 (the nearest map points are used; the first point showing
#: each threshold's feature is added), mesh level (level 1: 2-40 s per check, measured)
FE_TARGETS, FE_LEVEL = (1.0, 3.0), 1
#: event kinds of the solvers' contract, in plotting order
EVENT_KINDS = (
    "centre-opens",
    "centre-closes",
    "ring-separates",
    "contact-appears",
    "interval-vanishes",
    "merge",
)


# ------------------------------------------------------------------------ topology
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


# ------------------------------------------------------------------- settling strategy
def _settled(regions, a, a_steady: float, tol: float) -> np.ndarray:
    disk = np.array([_shape(r) == (True, 1) for r in regions])
    return disk & (np.abs(np.asarray(a, float) - a_steady) <= tol * a_steady)


def settle_time(t, regions, a, a_steady: float, tol: float = TOL) -> float | None:
    """First time from which every later level is a disk within ``tol`` of ``a_steady``."""
    ok = _settled(regions, a, a_steady, tol)
    if not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(t[0] if bad.size == 0 else t[bad[-1] + 1])


#: 1% settle times (a0, t) of the fast scheme's defaults, measured by the default map
#: (basis ceil(a0) above a0 = 14; a0 = 40 had not settled by t = 40): only the first guess
#: of ``t_end``, every run is checked and extended if needed. From a0 = 26 on the annulus
#: lives to t ~ 30 and the guess exceeds t_max = 40: those runs go to t_max at once (a
#: second attempt would repeat the ring phase, 250-650 s on shared cores)
SETTLE_GUESS = (
    (0.3, 0.13),
    (0.46, 0.43),
    (0.70, 1.35),
    (1.08, 3.72),
    (1.65, 7.93),
    (2.04, 10.2),
    (3.13, 13.5),
    (4.79, 15.0),
    (7.34, 15.9),
    (11.2, 17.8),
    (13.9, 20.2),
    (17.2, 21.6),
    (21.3, 24.9),
    (26.4, 38.3),
    (50.0, 36.2),
)


def first_t_end(a0: float, t_max: float, tol: float = TOL) -> float:
    """First ``t_end``: :data:`SETTLE_GUESS` interpolated in log a0, 15% + 0.25 margin.

    The tail decays like ``|a - a_s| ~ 1/t``, so the guess scales with ``TOL / tol``.
    """
    x, y = zip(*SETTLE_GUESS)
    est = float(np.interp(math.log(a0), np.log(x), y)) * (TOL / tol)
    return min(t_max, _round_up(1.15 * est + 0.25))


def _round_up(t: float, unit: float = 0.25) -> float:
    # a whole number of quarter units keeps the default dt = 1/60 exact
    return math.ceil(t / unit - 1e-9) * unit


def predict_settle(t, a, a_steady: float, tol: float, t_from: float = 0.0) -> float | None:
    """Time at which ``|a - a_s| / a_s`` reaches ``tol``, from a power-law fit
    ``C t^-q`` on the last 40% of the levels after ``t_from`` (the last event).

    None when the tail does not decay (q <= 0.1) or changes sign.
    """
    t, a = np.asarray(t, float), np.asarray(a, float)
    dev = (a - a_steady) / a_steady
    tail = (t > max(t_from, 0.6 * t[-1])) & (t > 0)
    if tail.sum() < 4 or np.any(dev[tail] == 0) or len(set(np.sign(dev[tail]))) > 1:
        return None
    q = -np.polyfit(np.log(t[tail]), np.log(np.abs(dev[tail])), 1)[0]
    if not q > 0.1:
        return None
    return float(t[-1] * (abs(dev[-1]) / tol) ** (1.0 / q))


def _next_t_end(res, a_steady: float, tol: float, t_prev: float, t_max: float) -> float:
    events = res.stats.get("events") or []
    t_from = max((e[0] for e in events), default=0.0)
    guess = predict_settle(res.t, res.a, a_steady, tol, t_from)
    nxt = t_max if guess is None else max(1.2 * guess, 1.5 * t_prev)
    # not worth stopping just short of t_max: the settle check would then need t_max anyway
    return t_max if nxt >= 0.7 * t_max else _round_up(nxt)


# ------------------------------------------------------------------------- sweep tasks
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


# ------------------------------------------------------------------------ comparisons
def _sequence(segs: list[dict], t_stop: float) -> list[str]:
    return [s["topology"] for s in segs if s["t_start"] <= t_stop]


def _pair(tb: list[float], tf: list[float]) -> list[tuple]:
    """Pair two lists of event times greedily by the smallest difference (an event one
    solver has and the other has not must not shift the pairing of the rest); the
    unpaired come back with None on the other side, everything in time order."""
    pairs, free_b, free_f = [], set(range(len(tb))), set(range(len(tf)))
    for _, i, j in sorted((abs(x - y), i, j) for i, x in enumerate(tb) for j, y in enumerate(tf)):
        if i in free_b and j in free_f:
            free_b.discard(i)
            free_f.discard(j)
            pairs.append((tb[i], tf[j]))
    pairs += [(tb[i], None) for i in free_b] + [(None, tf[j]) for j in free_f]
    return sorted(pairs, key=lambda p: p[0] if p[0] is not None else p[1])


def compare_fem(bie: dict, fem: dict) -> dict:
    """Topology sequence and event times of the FE against the BIE on the FE's window.

    Events of one kind are paired by :func:`_pair`; a pair agrees when
    ``|t_fe - t_bie|`` is at most one step of the coarser solver, ``max(dt_bie, dt_fe)``;
    an unpaired event disagrees.
    """
    t_stop = fem["t"][-1]
    seq_b, seq_f = _sequence(bie["segments"], t_stop), _sequence(fem["segments"], t_stop)
    step = max(bie["dt"], fem["dt"])
    pairs = []
    for kind in EVENT_KINDS:
        tb = [e[0] for e in bie["events"] if e[1] == kind and e[0] <= t_stop]
        tf = [e[0] for e in fem["events"] if e[1] == kind]
        pairs += [
            {
                "kind": kind,
                "t_bie": x,
                "t_fem": y,
                "agree": x is not None and y is not None and abs(x - y) <= step,
            }
            for x, y in _pair(tb, tf)
        ]
    pairs.sort(key=lambda e: e["t_bie"] if e["t_bie"] is not None else e["t_fem"])
    ok = seq_b == seq_f and all(e["agree"] for e in pairs)
    return {
        "sequence_bie": seq_b,
        "sequence_fem": seq_f,
        "sequence_agree": seq_b == seq_f,
        "events": pairs,
        "step": step,
        "agree": bool(ok),
        "t_end": t_stop,
    }


# ------------------------------------------------------------------------- thresholds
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


# ------------------------------------------------------------------------------ study
@dataclass
class MapStudy:
    """Everything one ``crosscheck map`` produced (times in k t/a_cr^2, lengths a_cr)."""

    settings: dict
    points: list  # {"a0", "result" | None, "error", "wall_s"}
    thresholds: dict
    refined: list = field(default_factory=list)  # bisection points, same format
    fem: list = field(default_factory=list)  # {"a0", "spec", "result", "error", "check"}
    summary: str = ""
    wall_s: float = 0.0


def default_a0s(n: int = POINTS, lo: float = A0_MIN, hi: float = A0_MAX) -> list[float]:
    """``n`` log-spaced a0 in ``[lo, hi]`` (rounded to 4 significant digits: stable keys)."""
    return [float(f"{x:.4g}") for x in np.geomspace(lo, hi, n)]


def _spec(a0: float, t_max: float, tol: float, t_first: float | None = None) -> dict:
    s = {"a0": float(a0), "t_max": float(t_max), "tol": float(tol), "strategy": STRATEGY}
    if t_first is not None:
        s["t_first"] = float(t_first)
    return s


def _sweep(fn, specs, store, executor, code, progress, label):

    rep = run_sweep(
        fn, specs, store, executor, code=code, task=f"regime_map:{label}", progress=progress
    )
    return rep, [
        {
            "a0": s["a0"],
            "result": r,
            "error": rep.errors.get(i, ""),
            "wall_s": (rep.records[i] or {}).get("wall_s"),
        }
        for i, (s, r) in enumerate(zip(specs, rep.results))
    ]


def _feature_time(res: dict, name: str) -> float:
    return min(s["t_start"] for s in res["segments"] if FEATURES[name]([s]))


def _refine(study: MapStudy, rounds: int, store, executor, code, progress) -> None:
    """Geometric bisection of each bracket; a probe is one run to 1.5 times (plus 1) the
    time the feature first shows at ``hi``, where it would show if present."""
    for _ in range(rounds):
        todo = {
            n: b
            for n, b in study.thresholds.items()
            if b["lo"] and b["hi"] and not b.get("refine_stop")
        }
        if not todo:
            return
        known = {p["a0"]: p["result"] for p in study.points + study.refined if p["result"]}
        specs = [
            _spec(float(f"{math.sqrt(b['lo'] * b['hi']):.4g}"), t, study.settings["tol"], t)
            for n, b in todo.items()
            for t in [_round_up(1.5 * _feature_time(known[b["hi"]], n) + 1.0)]
        ]
        _, pts = _sweep(map_run, specs, store, executor, code, progress, "probe")
        for (name, b), p in zip(todo.items(), pts):
            study.refined.append(dict(p, threshold=name))
            b["refined"] = b.get("refined", 0) + 1
            if p["result"] is None:
                b["refine_stop"] = f"probe failed at a0 = {p['a0']:.4g}: {_short(p['error'])}"
            elif p["a0"] in (b["lo"], b["hi"]):
                b["refine_stop"] = "bracket narrower than 4 significant digits"
            else:
                b["hi" if FEATURES[name](p["result"]["segments"]) else "lo"] = p["a0"]


def _fem_points(points: list[dict], targets: Sequence[float], ths: dict) -> list[dict]:
    """The map points nearest to ``targets`` and the first point showing each feature
    (there the FE has events to compare, not only a disk)."""
    ok = [p for p in points if p["result"] is not None]
    chosen = (
        {min(ok, key=lambda p: abs(math.log(p["a0"] / x)))["a0"] for x in targets} if ok else set()
    )
    chosen |= {b["hi"] for b in ths.values() if b["hi"] is not None}
    return [p for p in ok if p["a0"] in chosen]


def _fem_t_end(res: dict) -> float:
    # through the BIE's events plus one time unit, at least 2, at most the BIE run
    last = max((e[0] for e in res["events"]), default=0.0)
    return min(res["t_end"], _round_up(max(2.0, last + 1.0)))


def _run_fem_checks(study, store, executor, code, progress, level) -> None:
    pts = _fem_points(study.points + study.refined, study.settings["fem_targets"], study.thresholds)
    specs = [{"a0": p["a0"], "t_end": _fem_t_end(p["result"]), "level": level} for p in pts]
    if not specs:
        return
    _, out = _sweep(fem_run, specs, store, executor, code, progress, "fem")
    for p, s, o in zip(pts, specs, out):
        chk = compare_fem(p["result"], o["result"]) if o["result"] else None
        study.fem.append(
            {
                "a0": s["a0"],
                "spec": s,
                "result": o["result"],
                "error": o["error"],
                "check": chk,
                "wall_s": o["wall_s"],
            }
        )


def _add_steady(points: list[dict]) -> None:
    # a failed run stored no a_steady; the right panel still draws the curve there

    for p in points:
        p["a_steady"] = (
            p["result"]["a_steady"] if p["result"] else float(bie_solver.steady_radius(p["a0"]))
        )


def run_map(
    a0s: Sequence[float],
    store,
    executor=None,
    *,
    t_max: float = T_MAX,
    tol: float = TOL,
    fem: bool = True,
    fem_targets: Sequence[float] = FE_TARGETS,
    fem_level: int = FE_LEVEL,
    refine: int = 0,
    code: str | None = None,
    progress=None,
) -> MapStudy:
    """Run the map (and the FE spot-checks, and ``refine`` bisection rounds).

    Parameters
    ----------
    a0s : sequence of float
        Map points, a(0)/a_cr.
    store : path
        Sweep folder (``<store>/bie``, ``/probe``, ``/fem`` hold the records).
    executor : executor or None
        From :mod:`comparison.executor`; None: serial.
    t_max, tol : float
        Last time [k t/a_cr^2] and the settle tolerance (relative).
    fem, fem_targets, fem_level
        FE spot-checks at the map points nearest to the targets, on that mesh level.
    refine : int
        Bisection rounds per threshold (each is one probe run per threshold).
    code : str or None
        Code version in the keys; None: the solver sources and the SI mapping.
    """

    t0, store = time.perf_counter(), Path(store)
    code = case_code_version() if code is None else code
    settings = {
        "a0": [float(x) for x in a0s],
        "t_max": t_max,
        "tol": tol,
        "fem": fem,
        "fem_targets": list(fem_targets),
        "fem_level": fem_level,
        "refine": refine,
        "strategy": STRATEGY,
        "code": code,
    }
    # largest a0 first: the costly runs start at once and the cheap ones fill the workers
    # afterwards instead of two long runs ending the map on their own
    order = sorted(a0s, reverse=True)
    rep, pts = _sweep(
        map_run,
        [_spec(x, t_max, tol) for x in order],
        store / "bie",
        executor,
        code,
        progress,
        "map_run",
    )
    pts.sort(key=lambda p: p["a0"])
    _add_steady(pts)
    study = MapStudy(settings, pts, thresholds(pts), summary=rep.summary())
    if refine:
        _refine(study, refine, store / "probe", executor, code, progress)
    if fem:
        _run_fem_checks(study, store / "fem", executor, code, progress, fem_level)
    study.wall_s = time.perf_counter() - t0
    return study


# ------------------------------------------------------------------------------ output
#: fixed colours of the common topologies (others get the next colour of tab10)
COLOURS = {
    "disk": "#a6cee3",
    "annulus": "#fdbf6f",
    "disk+1 ring": "#b2df8a",
    "disk+2 rings": "#33a02c",
    "2 annuli": "#fb9a99",
    "3 annuli": "#e31a1c",
    "no contact": "#ffffff",
}
MARKERS = dict(zip(EVENT_KINDS, ("v", "^", "D", "o", "x", "s")))


def _f(v, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, fmt) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _short(error: str) -> str:
    """The error without its lists of tried regions, ``(kind: pressure ...; ...)`` (the full
    text is in 'Failed runs'); a parenthesis without a colon, ``(gap -7e-05)``, stays."""

    head = re.sub(r" \([^()]*:[^()]*\)", "", error)
    return head if len(head) <= 160 else head[:157] + "..."


def event_rows(study: MapStudy) -> list[dict]:
    """One row per map point: topology sequence, event times per kind, settling, cost."""
    rows = []
    for p in sorted(study.points, key=lambda p: p["a0"]):
        r, row = p["result"], {"a0": _f(p["a0"])}
        if r is None:
            rows.append(dict(row, status=f"failed: {_short(p['error'])}"))
            continue
        row.update(
            status="settled" if r["settle_t"] is not None else "not settled",
            topologies=" > ".join(s["topology"] for s in r["segments"]),
        )
        for kind in EVENT_KINDS:
            row[kind] = "; ".join(_f(e[0], ".3f") for e in r["events"] if e[1] == kind)
        row.update(
            settle_t=_f(r["settle_t"], ".3g"),
            t_end=_f(r["t_end"], ".3g"),
            a_final=_f(r["a_final"], ".5f"),
            a_steady=_f(r["a_steady"], ".5f"),
            rel_final_pct=_f(100 * r["rel_final"], ".3f"),
            attempts=" > ".join(_f(x["t_end"], ".3g") for x in r["attempts"]),
            wall_s=_f(r["wall_s"], ".3g"),
        )
        rows.append(row)
    return rows


EVENT_COLUMNS = [
    "a0",
    "status",
    "topologies",
    *EVENT_KINDS,
    "settle_t",
    "t_end",
    "a_final",
    "a_steady",
    "rel_final_pct",
    "attempts",
    "wall_s",
]


def threshold_rows(study: MapStudy) -> list[list[str]]:
    a_max = max((p["a0"] for p in study.points if p["result"]), default=None)
    rows = []
    for name, b in study.thresholds.items():
        if b["hi"] is None:
            where = f"not seen up to a0 = {_f(a_max)}"
        elif b["lo"] is None:
            where = f"at or below a0 = {_f(b['hi'])} (the first point already shows it)"
        else:
            where = f"{_f(b['lo'])} < a0* <= {_f(b['hi'])}"
        notes = [
            f"bisection rounds {b['refined']}" if b.get("refined") else "",
            b.get("refine_stop", ""),
            "failed runs inside: " + ", ".join(map(_f, b["failed_between"]))
            if b["failed_between"]
            else "",
            "absent again at a0 = " + ", ".join(map(_f, b["absent_above"]))
            if b["absent_above"]
            else "",
        ]
        rows.append([name, where, "; ".join(n for n in notes if n) or "-"])
    return rows


def _fem_rows(study: MapStudy) -> list[list[str]]:
    rows = []
    for c in study.fem:
        if c["check"] is None:
            rows.append(
                [
                    _f(c["a0"]),
                    str(c["spec"]["level"]),
                    _f(c["spec"]["t_end"]),
                    "-",
                    "-",
                    "-",
                    f"FE failed: {c['error']}",
                    "-",
                ]
            )
            continue
        k = c["check"]
        ev = (
            "; ".join(
                f"{e['kind']} {_f(e['t_bie'], '.3f')} / {_f(e['t_fem'], '.3f')}"
                for e in k["events"]
            )
            or "none"
        )
        rows.append(
            [
                _f(c["a0"]),
                str(c["spec"]["level"]),
                _f(k["t_end"], ".3g"),
                c["result"]["regions_source"],
                " > ".join(k["sequence_bie"]),
                " > ".join(k["sequence_fem"]),
                f"{ev} (step {k['step']:.3g})",
                "yes" if k["agree"] else "NO",
            ]
        )
    return rows


# ----------------------------------------------------------------------------- figure
def _column_edges(x: np.ndarray) -> np.ndarray:
    """Edges halfway (in log a0) between the sorted map points."""
    lx = np.log(x)
    half = np.diff(lx) / 2 if x.size > 1 else np.array([0.1])
    mid = np.concatenate([[lx[0] - half[0]], lx[:-1] + half, [lx[-1] + half[-1]]])
    return np.exp(mid)


def _draw_columns(ax, pts: list[dict], t_top: float, colour) -> None:
    from matplotlib.patches import Rectangle

    edges = _column_edges(np.array([p["a0"] for p in pts]))
    for p, lo, hi in zip(pts, edges[:-1], edges[1:]):
        if p["result"] is None:
            ax.add_patch(
                Rectangle(
                    (lo, 0.0), hi - lo, t_top, facecolor="0.85", hatch="//", edgecolor="0.5", lw=0
                )
            )
            continue
        for s in p["result"]["segments"]:
            ax.add_patch(
                Rectangle(
                    (lo, s["t_start"]),
                    hi - lo,
                    s["t_stop"] - s["t_start"],
                    facecolor=colour(s["topology"]),
                    lw=0,
                )
            )


def _failure_time(error: str) -> float | None:
    """The time a SolverError names (``... at t = 6.35 ...``), if it names one."""

    m = re.search(r"at t = ([0-9.]+(?:e[-+]?\d+)?)", error or "")
    return float(m.group(1)) if m else None


def _draw_events(ax, pts: list[dict]) -> list:
    """Markers at every event; a line through each kind's first time per a0, broken where a
    point lacks it (so no curve bridges a failed or event-free a0)."""
    handles = []
    x = [p["a0"] for p in pts]
    for kind in EVENT_KINDS:
        times = [
            [e[0] for e in p["result"]["events"] if e[1] == kind] if p["result"] else []
            for p in pts
        ]
        if not any(times):
            continue
        ax.plot(x, [t[0] if t else np.nan for t in times], "-", color="k", lw=0.7, alpha=0.6)
        xs = [(a0, te) for a0, ts in zip(x, times) for te in ts]
        handles.append(
            ax.plot(
                *zip(*xs),
                MARKERS[kind],
                color="k",
                mfc="none",
                ms=6,
                ls="none",
                label=f"event: {kind}",
            )[0]
        )
    settle = [
        (p["a0"], p["result"]["settle_t"])
        for p in pts
        if p["result"] and p["result"]["settle_t"] is not None
    ]
    if settle:
        handles.append(
            ax.plot(
                *zip(*settle),
                "_",
                color="#6a3d9a",
                ms=12,
                mew=2,
                ls="none",
                label="settled: disk within tol of a_s",
            )[0]
        )
    fails = [(p["a0"], _failure_time(p["error"])) for p in pts if p["result"] is None]
    fails = [f for f in fails if f[1] is not None]
    if fails:
        handles.append(
            ax.plot(
                *zip(*fails),
                "X",
                color="#d62728",
                ms=8,
                ls="none",
                label="solver stopped (SolverError) at t",
            )[0]
        )
    return handles


def _draw_radii(ax, ax2, pts: list[dict], tol: float) -> None:
    """Radii on the steady curve's scale; a run that has not settled (an annulus of radius
    10 at a0 = 40) is drawn at the top edge with its value, not allowed to flatten the
    curve. The relative difference is linear within +-1% and logarithmic beyond."""
    x = [p["a0"] for p in pts]
    top = 1.15 * max(p["a_steady"] for p in pts)
    ax.plot(
        x,
        [p["a_steady"] for p in pts],
        "-",
        color="k",
        lw=1.2,
        label="steady radius (bie_solver.steady_radius)",
    )
    for settled, style in ((True, "o"), (False, "s")):
        sel = [p for p in pts if p["result"] and (p["result"]["settle_t"] is not None) == settled]
        if not sel:
            continue
        a0s, af = [p["a0"] for p in sel], [p["result"]["a_final"] for p in sel]
        kw = {"mfc": "C0" if settled else "none", "color": "C0", "ms": 5, "clip_on": False}
        ax.plot(
            a0s,
            np.minimum(af, top),
            style,
            **kw,
            label="final a, settled" if settled else "final a at t_max, not settled",
        )
        for xv, av, p in zip(a0s, af, sel):
            if av > top:
                last = p["result"]["segments"][-1]["topology"]
                ax.annotate(
                    f"a = {av:.3g} ({last})",
                    (xv, top),
                    xytext=(-4, -12),
                    textcoords="offset points",
                    ha="right",
                    fontsize=7,
                )
        ax2.plot(a0s, [100 * p["result"]["rel_final"] for p in sel], style, **kw)
    for y in (-100 * tol, 100 * tol):
        ax2.axhline(y, color="0.5", ls="--", lw=0.8)
    ax.set_ylim(0.0, top)
    ax.set_ylabel("radius [a_cr]")
    ax.legend(fontsize=8, loc="lower right")
    ax2.set_yscale("symlog", linthresh=1.0)
    from matplotlib.ticker import FuncFormatter

    ax2.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax2.set_ylabel("a_final / a_s - 1 [%]")
    ax2.set_xlabel("a0 = a(0)/a_cr")
    for a in (ax, ax2):
        a.set_xscale("log")
        a.grid(True, which="both", alpha=0.3)


def _plain_ticks(ax, which: str) -> None:
    """Decimal labels at 1-2-5 steps on log axes (the default 3x10^-1 labels overlap)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    for name in which:
        axis = ax.xaxis if name == "x" else ax.yaxis
        lo, hi = sorted(ax.get_xlim() if name == "x" else ax.get_ylim())
        steps = [m * 10.0**e for e in range(-3, 4) for m in (1, 2, 5)]
        ticks = [v for v in steps if lo <= v <= hi]
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_major_formatter(fmt)
        axis.set_minor_formatter(NullFormatter())


def plot_map(study: MapStudy, path) -> Path:
    """Left: topology over (a0, t) with the event curves; right: steady and final radius."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    pts = sorted(study.points, key=lambda p: p["a0"])
    # top: the longest run (a failed point's column is drawn to it as well)
    t_top = max((p["result"]["t_end"] for p in pts if p["result"]), default=study.settings["t_max"])
    names = list(
        dict.fromkeys(s["topology"] for p in pts if p["result"] for s in p["result"]["segments"])
    )
    extra = iter(plt.get_cmap("tab10").colors)
    colours = {n: COLOURS.get(n) or next(extra) for n in names}
    fig = plt.figure(figsize=(14, 6), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=(1.6, 1), height_ratios=(2, 1))
    ax = fig.add_subplot(gs[:, 0])
    _draw_columns(ax, pts, t_top, colours.get)
    handles = [Patch(facecolor=colours[n], edgecolor="0.6", label=n) for n in names]
    if any(p["result"] is None for p in pts):
        handles.append(Patch(facecolor="0.85", hatch="//", edgecolor="0.5", label="run failed"))
    handles += _draw_events(ax, pts)
    edges = _column_edges(np.array([p["a0"] for p in pts]))
    ax.set(
        xscale="log",
        xlim=(edges[0], edges[-1]),
        ylim=(0.0, 1.02 * t_top),
        xlabel="a0 = a(0)/a_cr",
        ylabel="t [k t / a_cr^2]",
        title="contact topology over time (white: after the run's end)",
    )
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 6),
        fontsize=8,
        title="left panel: topology (colour), events (markers)",
        title_fontsize=8,
    )
    ax_r = fig.add_subplot(gs[0, 1])
    ax_d = fig.add_subplot(gs[1, 1], sharex=ax_r)
    _draw_radii(
        ax_r, ax_d, [p for p in pts if p.get("a_steady") is not None], study.settings["tol"]
    )
    ax_r.set_title("steady radius and final computed radius")
    ax_r.tick_params(labelbottom=False)
    for a, which in ((ax, "x"), (ax_d, "x")):
        _plain_ticks(a, which)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ------------------------------------------------------------------------------ pages
def _definitions(study: MapStudy) -> list[str]:
    st = study.settings
    return [
        "Units: time k t / a_cr^2, lengths a_cr; a0 = a(0)/a_cr (the Hertz radius).",
        (
            "Topology of a time level, from the solver's region (sorted intervals (r_in, r_out), "
            "r_in = 0 for a central disk): disk, annulus, disk+k ring(s), k annuli."
        ),
        (
            f"Settled: from that level on, every level of the run is a disk within "
            f"{100 * st['tol']:g}% of bie_solver.steady_radius(a0)."
        ),
        (
            f"Strategy ({st['strategy']}): first t_end 1.15 x (+0.25) the settle time measured "
            f"once near that a0 (SETTLE_GUESS); if not settled, a power-law fit of |a - a_s| on "
            f"the tail predicts the settle time and the run is redone to 1.2 times that "
            f"(>= 1.5 x the last t_end); then to t_max = {st['t_max']:g}. The attempts column "
            "lists the t_end used."
        ),
        (
            "Thresholds: 'centre opens' = some level is an annulus or annuli; 'separated ring' = "
            "some level has two or more intervals; 'two annuli' = two or more intervals with the "
            "centre open. Bracketed between neighbouring map points (assuming every larger a0 "
            "shows the feature; exceptions are listed)."
        ),
        "FE spot-checks: the map points nearest to a0 = "
        + ", ".join(f"{x:g}" for x in st["fem_targets"])
        + " and the first point showing each "
        f"feature, on mesh level {st['fem_level']}, "
        "through the BIE's last event plus 1 (at least t = 2). Events of one kind are paired "
        "by the nearest time and agree within one step of the coarser solver; an event only "
        "one solver has is a disagreement.",
    ]


def _cost_text(study: MapStudy) -> str:
    walls = [p["wall_s"] for p in study.points if p["wall_s"]]
    how = study.settings.get("executor", "")
    return (
        f"Wall time of this invocation {study.wall_s:.1f} s ({how}); "
        f"BIE map: {study.summary}; sum of the run times {sum(walls):.1f} s, longest "
        f"{max(walls, default=0.0):.1f} s. Stored runs are reused when the solver code is "
        f"unchanged ({study.settings['code']})."
    )


def _blocks(study: MapStudy, figure: str) -> list[tuple]:
    st = study.settings
    failed = [f"a0 = {_f(p['a0'])}: {p['error']}" for p in study.points if p["result"] is None]
    blocks = [
        ("h1", "Regime map of the contact topology"),
        (
            "p",
            (
                f"BIE fast scheme (defaults) at {len(st['a0'])} log-spaced a0 in "
                f"[{_f(min(st['a0']))}, {_f(max(st['a0']))}], until settled or t = "
                f"{st['t_max']:g}."
            ),
        ),
        ("p", _cost_text(study)),
        ("h2", "Thresholds (smallest a0 showing the feature)"),
        ("table", ["feature", "bracket", "notes"], threshold_rows(study)),
        (
            "img",
            figure,
            (
                "Left: topology over a0 and t (log axes), event times, settle "
                "time. Right: steady radius against a0 with the final radius of "
                "each run, and their relative difference."
            ),
        ),
        ("h2", "Event times per a0 (k t / a_cr^2)"),
        (
            "table",
            EVENT_COLUMNS,
            [[r.get(c, "") for c in EVENT_COLUMNS] for r in event_rows(study)],
        ),
        ("h2", "Failed runs"),
        ("ul", failed or ["none"]),
    ]
    if study.refined:
        blocks += [
            ("h2", "Bisection probes"),
            (
                "table",
                ["threshold", "a0", "shows it", "error"],
                [
                    [
                        p["threshold"],
                        _f(p["a0"]),
                        "-"
                        if p["result"] is None
                        else ("yes" if FEATURES[p["threshold"]](p["result"]["segments"]) else "no"),
                        p["error"] or "-",
                    ]
                    for p in study.refined
                ],
            ),
        ]
    if st["fem"]:
        blocks += [
            ("h2", "FE spot-checks"),
            (
                "table",
                [
                    "a0",
                    "level",
                    "t_end",
                    "FE regions",
                    "BIE topologies",
                    "FE topologies",
                    "events kind t_bie / t_fe",
                    "agree",
                ],
                _fem_rows(study),
            ),
        ]
    return blocks + [("h2", "Definitions"), ("ul", _definitions(study))]


def _md_cell(text) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


def render_markdown(blocks: list[tuple]) -> str:
    out = []
    for b in blocks:
        if b[0] in ("h1", "h2"):
            out += [("# " if b[0] == "h1" else "## ") + b[1], ""]
        elif b[0] == "p":
            out += [b[1], ""]
        elif b[0] == "ul":
            out += [f"- {x}" for x in b[1]] + [""]
        elif b[0] == "img":
            out += [f"![regime map]({b[1]})", "", f"*{b[2]}*", ""]
        else:
            out += ["| " + " | ".join(b[1]) + " |", "|" + "---|" * len(b[1])]
            out += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in b[2]] + [""]
    return "\n".join(out)


def render_html(blocks: list[tuple], folder) -> str:
    """One self-contained page (the figure embedded as base64 PNG)."""

    e = html.escape
    out = [
        (
            "<!DOCTYPE html><html><head><meta charset='utf-8'><title>crosscheck map</title>"
            "<style>body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto}"
            "table{border-collapse:collapse;font-size:85%}td,th{border:1px solid #ccc;"
            "padding:2px 6px;text-align:left}th{background:#f0f0f0}img{max-width:100%}"
            "</style></head><body>"
        )
    ]
    for b in blocks:
        if b[0] in ("h1", "h2", "p"):
            out.append(f"<{b[0]}>{e(b[1])}</{b[0]}>")
        elif b[0] == "ul":
            out.append("<ul>" + "".join(f"<li>{e(x)}</li>" for x in b[1]) + "</ul>")
        elif b[0] == "img":
            data = base64.b64encode((Path(folder) / b[1]).read_bytes()).decode("ascii")
            out.append(
                f"<figure><img alt='regime map' src='data:image/png;base64,{data}'>"
                f"<figcaption>{e(b[2])}</figcaption></figure>"
            )
        else:
            out.append(
                "<table><tr>"
                + "".join(f"<th>{e(h)}</th>" for h in b[1])
                + "</tr>"
                + "".join(
                    "<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>" for r in b[2]
                )
                + "</table>"
            )
    return "\n".join(out + ["</body></html>"])


def _json_doc(study: MapStudy) -> dict:
    def strip(r):  # the series stay in the store; the JSON is the summary
        return None if r is None else {k: v for k, v in r.items() if k not in ("t", "a", "b")}

    return jsonable(
        {
            "units": {"time": "k t / a_cr^2", "length": "a_cr"},
            "settings": study.settings,
            "summary": study.summary,
            "wall_s": study.wall_s,
            "thresholds": study.thresholds,
            "points": [dict(p, result=strip(p["result"])) for p in study.points],
            "refined": [dict(p, result=strip(p["result"])) for p in study.refined],
            "fem": [dict(c, result=strip(c["result"])) for c in study.fem],
        },
        nonfinite="text",
    )


def write_map(study: MapStudy, out) -> dict:
    """``regime_map.png``, ``events.csv``, ``events.md``, ``map.md``, ``map.html``,
    ``map.json`` in ``out``; returns their paths by name."""

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "figure": plot_map(study, out / "figures" / "regime_map.png"),
        "csv": out / "events.csv",
        "events_md": out / "events.md",
        "md": out / "map.md",
        "html": out / "map.html",
        "json": out / "map.json",
    }
    rows = event_rows(study)
    with open(paths["csv"], "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=EVENT_COLUMNS)
        w.writeheader()
        w.writerows({c: r.get(c, "") for c in EVENT_COLUMNS} for r in rows)
    table = ("table", EVENT_COLUMNS, [[r.get(c, "") for c in EVENT_COLUMNS] for r in rows])
    paths["events_md"].write_text(
        render_markdown([("h1", ("Event times per a0 (k t / a_cr^2)")), table]), encoding="utf-8"
    )
    blocks = _blocks(study, "figures/regime_map.png")
    paths["md"].write_text(render_markdown(blocks), encoding="utf-8")
    paths["html"].write_text(render_html(blocks, out), encoding="utf-8")
    paths["json"].write_text(json.dumps(_json_doc(study), indent=1), encoding="utf-8")
    return paths
