"""Scalar metrics on the common grid: a(t), b(t) and the annulus timing, T(r,t), the
approach increments and the pressure profiles.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .constants import B_EPS, N_R, T_TINY
from .grid import _local_step, common_grid, on_grid
from .series import Series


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
