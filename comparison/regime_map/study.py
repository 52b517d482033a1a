"""The study: the map points through :func:`comparison.sweep.run_sweep` (resumable),
the bisection probes of the thresholds and the FE spot-checks (:func:`run_map`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import bie_solver
from comparison.convergence import case_code_version
from comparison.sweep import run_sweep

from .compare import compare_fem
from .defaults import A0_MAX, A0_MIN, FE_LEVEL, FE_TARGETS, POINTS, STRATEGY, T_MAX, TOL
from .settle import _round_up
from .tasks import fem_run, map_run
from .text import _short
from .thresholds import FEATURES, thresholds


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
