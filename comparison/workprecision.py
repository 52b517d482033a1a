"""Work-precision study: run time against the error of a(t), scaling exponents.

Error measure: ``max |a(t_i) - a_ref(t_i)| / a_ref(t_i)`` over each run's own time levels
``t_i`` in ``[0, t_end]`` (the plans keep them on the reference's grid).

Reference (documented in every output): the BIE fast scheme on three levels (dt halved per
level, the spectral size M fixed high, or multiplied by ``ref_rings_factor``), extrapolated
pointwise in t by Richardson with the order observed on the sup-norm differences,
``p = log2(|a2 - a1|_inf / |a3 - a2|_inf)``; its time error is estimated as
``|a_ref - a3|_inf / min(a_ref)`` (the correction it applied) and its spatial error by a
run with fewer unknowns at the coarsest reference dt. Both must be well below the errors
the reference is used to measure.

Measured side by side in one process, serially (no other task shares the cores):
BIE paper and BIE fast on ladders of (dt, rings), FE on levels with dt refined with h.
Ratios: fast vs paper at equal error (log-log interpolation on each lower envelope);
FE at 1% vs BIE fast at 1%. Scaling: wall time of BIE against steps (rings fixed) and
rings (dt fixed), FE against unknowns, fitted log-log exponents.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from comparison.convergence import case_code_version, run_case
from comparison.order_fit import loglog_slope
from comparison.sweep import run_sweep
from comparison.workprecision_output import bench_markdown, plot_bench, write_bench

__all__ = [
    "PLANS",
    "WPPlan",
    "bench_markdown",
    "envelope",
    "max_rel_error",
    "plot_bench",
    "ratio_at_equal_error",
    "reference",
    "run_workprecision",
    "time_at_error",
    "write_bench",
]


@dataclass
class WPPlan:
    """Runs of one work-precision case (dimensionless dt).

    ``ref``: (dt, rings) of the coarsest of the three reference levels; each next level
    halves dt and multiplies rings by ``ref_rings_factor`` (1: the fast scheme's M stays
    fixed and only dt is extrapolated). ``ref_rings_check``: a run at the reference's
    coarsest dt with fewer rings; its difference to the reference's first level bounds
    the spatial error left in the reference. ``fast`` / ``paper``: (dt, rings) ladders.
    ``fem``: (level, dt) pairs. ``steps_scan``: (rings, [dt, ...]); ``rings_scan``:
    (dt, [rings, ...]).
    """

    a0: float
    t_end: float
    ref: tuple = (0.02, 28)
    ref_rings_factor: float = 1.0
    ref_rings_check: int | None = None
    fast: list = field(default_factory=list)
    paper: list = field(default_factory=list)
    fem: list = field(default_factory=list)
    steps_scan: tuple | None = None
    rings_scan: tuple | None = None
    solver_prefix: str = "bie"  # "synthetic" in tests


#: the shipped study (crosscheck bench), from measured costs: the fast scheme costs about
#: 0.02 s per step at M = 14 (linear in M and in the steps), the paper scheme about
#: 0.1 s per step at 40 rings, FE level 2 about 0.13 s per step, level 3 about 1 s.
_FAST = [(0.5, 4), (0.25, 5), (0.2, 6), (0.1, 8), (0.05, 11), (0.025, 14), (0.0125, 20)]
_PAPER = [(0.2, 10), (0.1, 20), (0.05, 40), (0.025, 60)]
_FEM = [(0, 0.05), (1, 0.025), (2, 0.025), (2, 0.0125)]
PLANS: dict[str, WPPlan] = {
    "a0=5": WPPlan(
        5.0,
        3.0,
        ref=(0.0125, 28),
        ref_rings_check=20,
        fast=_FAST,
        paper=_PAPER,
        fem=_FEM,
        steps_scan=(14, [0.1, 0.05, 0.025, 0.0125]),
        rings_scan=(0.05, [8, 11, 16, 22]),
    ),
    "a0=2": WPPlan(
        2.0, 2.0, ref=(0.0125, 28), ref_rings_check=20, fast=_FAST, paper=_PAPER, fem=_FEM
    ),
}
QUICK_PLANS: dict[str, WPPlan] = {
    "a0=5": WPPlan(
        5.0,
        3.0,
        ref=(0.05, 14),
        ref_rings_check=10,
        fast=_FAST[:5],
        paper=_PAPER[:2],
        fem=[(0, 0.05)],
        steps_scan=(8, [0.2, 0.1, 0.05]),
        rings_scan=(0.1, [6, 8, 11]),
    ),
    "a0=2": WPPlan(
        2.0,
        2.0,
        ref=(0.05, 14),
        ref_rings_check=10,
        fast=_FAST[:5],
        paper=_PAPER[:2],
        fem=[(0, 0.05)],
    ),
}


# ------------------------------------------------------------------------ error measures
def reference(results: Sequence[dict]) -> dict:
    """Pointwise Richardson extrapolation of a(t) from three levels (coarse to fine).

    Each level must halve dt, so the coarse time grid is a subset of the finer ones.
    Returns ``t``, ``a`` (extrapolated), ``p`` (observed order), ``est_rel_error``.
    """
    if len(results) != 3:
        raise ValueError("reference needs three levels")
    t = np.asarray(results[0]["t"], float)
    a = [np.interp(t, np.asarray(r["t"], float), np.asarray(r["a"], float)) for r in results]
    d32 = np.max(np.abs(a[1] - a[0]))
    d21 = np.max(np.abs(a[2] - a[1]))
    if d21 == 0.0 or d32 == 0.0:
        p = math.inf
        a_ref = a[2]
    else:
        p = math.log(d32 / d21, 2.0)
        if not p > 0.3:
            raise ValueError(f"reference ladder does not converge (observed order {p:.3g})")
        a_ref = a[2] + (a[2] - a[1]) / (2.0**p - 1.0)
    est = float(np.max(np.abs(a_ref - a[2])) / np.min(np.abs(a_ref)))
    return {"t": t, "a": a_ref, "p": p, "est_rel_error": est}


def max_rel_error(result: dict, ref: dict) -> float:
    """``max |a(t_i) - a_ref(t_i)| / a_ref(t_i)`` over the run's own time levels ``t_i``.

    The reference is interpolated linearly in t, which is exact where ``t_i`` is one of its
    nodes (the shipped plans keep every dt a multiple of the reference's). Interpolating
    the *run* instead would charge it for the linear interpolation of the square-root /
    ``t ln t`` initial layer between its own steps, which is not an error of its values.
    """
    t = np.asarray(result["t"], float)
    a = np.asarray(result["a"], float)
    inside = t <= ref["t"][-1] * (1 + 1e-12)
    a_ref = np.interp(t[inside], ref["t"], ref["a"])
    return float(np.max(np.abs(a[inside] - a_ref) / np.abs(a_ref)))


def envelope(times: Sequence[float], errors: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Lower envelope (Pareto front): sorted by time, keeping only points that lower the error."""
    order = np.argsort(times)
    t_out, e_out = [], []
    for i in order:
        if errors[i] > 0 and (not e_out or errors[i] < e_out[-1]):
            t_out.append(float(times[i]))
            e_out.append(float(errors[i]))
    return np.array(t_out), np.array(e_out)


def time_at_error(times: Sequence[float], errors: Sequence[float], target: float) -> float | None:
    """Run time at which the envelope reaches ``target`` (log-log interpolation).

    None if the curve never gets that accurate; the fastest time if it is more accurate
    than ``target`` everywhere (a bound, marked by the caller).
    """
    t, e = envelope(times, errors)
    if e.size == 0 or e.min() > target:
        return None
    if e[0] <= target:
        return float(t[0])
    k = int(np.nonzero(e <= target)[0][0])
    x = (math.log(target) - math.log(e[k - 1])) / (math.log(e[k]) - math.log(e[k - 1]))
    return float(math.exp(math.log(t[k - 1]) + x * (math.log(t[k]) - math.log(t[k - 1]))))


def ratio_at_equal_error(slow: tuple, fast: tuple, target: float | None = None) -> dict:
    """``time_slow / time_fast`` at one error level, interpolated on both envelopes.

    ``target`` None: the geometric mean of the error range both curves cover.
    """
    ts, es = envelope(*slow)
    tf, ef = envelope(*fast)
    if ts.size == 0 or tf.size == 0:
        return {"target": target, "ratio": None, "why": "empty curve"}
    lo, hi = max(es.min(), ef.min()), min(es.max(), ef.max())
    if target is None:
        if lo > hi:
            if ef.max() < es.min():
                # the fast curve is better everywhere: at the slow curve's best error the
                # fast one needs at most its cheapest run
                return {
                    "target": float(es.min()),
                    "ratio": None,
                    "ratio_lower_bound": float(ts[-1] / tf[0]),
                    "why": "error ranges do not overlap (fast better everywhere)",
                }
            return {"target": None, "ratio": None, "why": "error ranges do not overlap"}
        target = math.sqrt(lo * hi)
    a, b = time_at_error(ts, es, target), time_at_error(tf, ef, target)
    inside = lo <= target <= hi
    if a is None or b is None:
        return {"target": target, "ratio": None, "why": "target not reached by both"}
    return {
        "target": target,
        "ratio": a / b,
        "t_slow": a,
        "t_fast": b,
        "interpolated": bool(inside),
    }


# ----------------------------------------------------------------------------- running
def _bie_spec(plan: WPPlan, method: str, dt: float, rings: int) -> dict:
    spec = {
        "solver": f"bie-{method}",
        "a0": plan.a0,
        "t_end": plan.t_end,
        "dt": dt,
        "rings": rings,
        "times": [],
        "pressure_times": [],
        "temperature": False,
    }
    if plan.solver_prefix != "bie":
        spec.update(solver=plan.solver_prefix, variant=method)
    return spec


def _fem_spec(plan: WPPlan, level: int, dt: float) -> dict:
    return {
        "solver": "fem",
        "a0": plan.a0,
        "t_end": plan.t_end,
        "dt": dt,
        "level": level,
        "times": [],
        "pressure_times": [],
        "temperature": False,
    }


def run_workprecision(
    plan: WPPlan,
    store,
    executor=None,
    *,
    code: str | None = None,
    progress=None,
    with_fem: bool = True,
) -> dict:
    """Run one case (serially by default: timings must not share the cores)."""

    groups: dict[str, list[dict]] = {}
    dt0, r0 = plan.ref
    groups["ref"] = [
        _bie_spec(plan, "fast", dt0 / 2**k, int(round(r0 * plan.ref_rings_factor**k)))
        for k in range(3)
    ]
    if plan.ref_rings_check:
        groups["ref_check"] = [_bie_spec(plan, "fast", dt0, plan.ref_rings_check)]
    groups["fast"] = [_bie_spec(plan, "fast", dt, nr) for dt, nr in plan.fast]
    groups["paper"] = [_bie_spec(plan, "paper", dt, nr) for dt, nr in plan.paper]
    if with_fem and plan.fem:
        groups["fem"] = [_fem_spec(plan, lv, dt) for lv, dt in plan.fem]
    if plan.steps_scan:
        nr, dts = plan.steps_scan
        groups["steps_scan"] = [_bie_spec(plan, "fast", dt, nr) for dt in dts]
    if plan.rings_scan:
        dt, rings = plan.rings_scan
        groups["rings_scan"] = [_bie_spec(plan, "fast", dt, nr) for nr in rings]
    flat = [(g, s) for g, specs in groups.items() for s in specs]
    rep = run_sweep(
        run_case,
        [s for _, s in flat],
        store,
        executor,
        code=case_code_version() if code is None else code,
        task="workprecision:run_case",
        progress=progress,
    )
    res: dict[str, list] = {g: [] for g in groups}
    for (g, s), r in zip(flat, rep.results):
        res[g].append((s, r))
    out: dict = {
        "a0": plan.a0,
        "t_end": plan.t_end,
        "summary": rep.summary(),
        "failures": [rep.errors[i] for i in rep.failed],
    }
    if any(r is None for _, r in res["ref"]):
        raise RuntimeError(f"reference runs failed: {out['failures']}")
    ref = reference([r for _, r in res["ref"]])
    spatial = None
    if res.get("ref_check") and res["ref_check"][0][1] is not None:
        first = res["ref"][0][1]
        spatial = max_rel_error(
            res["ref_check"][0][1],
            {"t": np.asarray(first["t"], float), "a": np.asarray(first["a"], float)},
        )
    out["reference"] = {
        "p": ref["p"],
        "est_rel_error": ref["est_rel_error"],
        "t": ref["t"].tolist(),
        "a": ref["a"].tolist(),
        "rings_check": plan.ref_rings_check,
        "rings_check_diff": spatial,
        "levels": [{"dt": s["dt"], "rings": s["rings"]} for s, _ in res["ref"]],
        "wall_s": [r["stats"].get("wall_s") for _, r in res["ref"]],
    }
    rows = []
    for g in ("paper", "fast", "fem"):
        for s, r in res.get(g, []):
            if r is None:
                continue
            st = r["stats"]
            rows.append(
                {
                    "a0": plan.a0,
                    "solver": "fem" if g == "fem" else f"bie-{g}",
                    "dt": s["dt"],
                    "rings": s.get("rings"),
                    "level": s.get("level"),
                    "steps": st.get("steps"),
                    "unknowns": st.get("unknowns"),
                    "wall_s": float(st.get("wall_s", math.nan)),
                    "error": max_rel_error(r, ref),
                }
            )
    out["rows"] = rows
    curve = {
        k: (
            [r["wall_s"] for r in rows if r["solver"] == k],
            [r["error"] for r in rows if r["solver"] == k],
        )
        for k in ("bie-paper", "bie-fast", "fem")
    }
    out["curves"] = curve
    out["ratios"] = {
        "paper_over_fast_equal_error": ratio_at_equal_error(curve["bie-paper"], curve["bie-fast"]),
        "fem_over_fast_at_1pct": ratio_at_equal_error(curve["fem"], curve["bie-fast"], 1e-2),
        "paper_over_fast_at_1pct": ratio_at_equal_error(
            curve["bie-paper"], curve["bie-fast"], 1e-2
        ),
    }
    out["targets"] = {
        "fast_1e-3_s": time_at_error(*curve["bie-fast"], 1e-3),
        "fast_1e-4_s": time_at_error(*curve["bie-fast"], 1e-4),
        "fem_3e-3_s": time_at_error(*curve["fem"], 3e-3),
        "fem_1e-2_s": time_at_error(*curve["fem"], 1e-2),
        "fast_1e-2_s": time_at_error(*curve["bie-fast"], 1e-2),
    }
    scal = {}
    for g, xkey in (("steps_scan", "steps"), ("rings_scan", "rings")):
        pts = [
            (r["stats"].get(xkey, s.get(xkey)), r["stats"].get("wall_s"))
            for s, r in res.get(g, [])
            if r is not None
        ]
        pts = [(x, y) for x, y in pts if x and y and y > 0]
        if len(pts) >= 3:
            # the coarsest point carries fixed overheads: fit the finest three
            xs, ys = zip(*pts[-3:])
            scal[f"bie_fast_wall_vs_{xkey}"] = loglog_slope(xs, ys)[0]
            scal[f"bie_fast_wall_vs_{xkey}_points"] = pts
    # FE levels run with different dt: compare the cost per step (the setup and the
    # contact-node precompute are per run, but they scale with the unknowns as well)
    fem_pts = [
        (r["unknowns"], r["wall_s"] / r["steps"])
        for r in rows
        if r["solver"] == "fem" and r["unknowns"] and r["steps"]
    ]
    if len({x for x, _ in fem_pts}) >= 2:
        xs, ys = zip(*fem_pts)
        scal["fem_wall_per_step_vs_unknowns"] = loglog_slope(xs, ys)[0]
        scal["fem_wall_per_step_vs_unknowns_points"] = fem_pts
    out["scaling"] = scal
    return out
