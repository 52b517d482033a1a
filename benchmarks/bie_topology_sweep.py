"""Robustness of the fast scheme through topology changes: the a0 x dt outcome table.

Runs ``bie_solver.solve(a0, t_end=15, dt=dt)`` over the grid of the contact-region issue
(a0 from 0.3 to 50, dt from 0.005 to 0.1 and the default) in a process pool and prints,
per run: status, wall time, the topologies visited, the events, min pressure and gap
against their tolerances (levels accepted at the resolution limit of a fresh separation,
``stats["unresolved_levels"]``, are held to that limit and counted) and the load error.  It then
checks that the event sequence is
the same for neighbouring step sizes and that each event time agrees within two steps
(the larger of the two).  It measures and prints; ``tests/test_stress_bie_topology.py``
asserts the same criteria.

    python benchmarks/bie_topology_sweep.py [--quick] [--jobs N] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import bie_solver
from bie_solver.fast import DEFAULT_DT
from comparison.executor import init_worker

A0S = (0.3, 0.5, 1, 2, 3, 5, 7, 9, 10, 11, 12, 13, 14, 15, 17, 20, 25, 30, 40, 50)
DTS = (None, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1)
QUICK_A0S = (2, 10, 15, 20)
QUICK_DTS = (None, 0.02, 0.05)
T_END = 15.0


def run_one(a0: float, dt: float | None, t_end: float = T_END) -> dict:
    """One run reduced to what the table and the checks need (plain JSON)."""
    t0 = time.perf_counter()
    try:
        # bie_solver.solve uses one BLAS thread by default (docs/threads.md), and the
        # pool's workers start with one (comparison.executor.init_worker)
        res = bie_solver.solve(float(a0), t_end, dt=dt)
    except bie_solver.SolverError as exc:
        return {
            "a0": a0,
            "dt": dt,
            "dt_asked": dt,
            "ok": False,
            "error": str(exc),
            "wall_s": time.perf_counter() - t0,
        }
    st = res.stats
    p_scale = [3.0 / (2 * math.pi * a**2) for a in res.a]
    # levels accepted at the resolution limit of a fresh separation (bie_solver.fast
    # UNRESOLVED) are held to that limit instead, and counted
    unresolved = {int(round(t / st["dt"])) for t, _ in st["unresolved_levels"]}
    p_ok = all(
        p >= -(1e-3 if n in unresolved else 1e-6) * s
        for n, (p, s) in enumerate(zip(st["per_step_min_pressure"], p_scale))
    )
    g_ok = all(
        g >= -2 * max(r, 1e-12) for g, r in zip(st["per_step_min_gap"], st["per_step_residual"])
    )
    return {
        "a0": a0,
        "dt": st["dt"],
        "dt_asked": dt,
        "ok": True,
        "wall_s": time.perf_counter() - t0,
        "steps": st["steps"],
        "events": [list(e) for e in st["events"]],
        "topologies": st["topology_steps"],
        "min_pressure_ok": p_ok,
        "min_gap_ok": g_ok,
        "unresolved_levels": len(unresolved),
        "min_pressure": st["min_pressure"],
        "min_gap": st["min_gap"],
        "equilibrium_error": st["equilibrium_error"],
        "unknowns_max": st["unknowns_max"],
        "a_end": float(res.a[-1]),
        # a rings=None run enlarges its basis where a step's region is not resolved
        "rings": st["rings"],
        "ring_increases": st.get("ring_increases", []),
    }


def visible(events: list, dt: float) -> list:
    """The events a run of step ``dt`` can see: a ring that separates and whose piece
    vanishes again within two steps (measured at a0 = 12, dt = 1/60: a ring at r = 0.96
    lives 0.026 before the centre opens) is below that step's resolution, so the pair is
    dropped and the net change (the centre opening) stays."""
    out = list(events)
    for i, e in enumerate(events):
        if e[1] != "ring-separates":
            continue
        later = [f for f in events[i + 1 :] if f[1] == "interval-vanishes" and f[0] - e[0] < 2 * dt]
        if later and e in out and later[0] in out:
            out.remove(e)
            out.remove(later[0])
    return out


def compare_events(runs: list[dict]) -> list[dict]:
    """Neighbouring step sizes of one a0: same event kinds, times within two steps (both
    runs' events as the coarser run can resolve them, :func:`visible`)."""
    out = []
    ok = sorted((r for r in runs if r["ok"]), key=lambda r: r["dt"])
    for fine, coarse in zip(ok[:-1], ok[1:]):
        # both at the coarser run's resolution
        ef, ec = visible(fine["events"], coarse["dt"]), visible(coarse["events"], coarse["dt"])
        kf, kc = [e[1] for e in ef], [e[1] for e in ec]
        tol = 2 * max(fine["dt"], coarse["dt"])
        dts = [abs(e[0] - f[0]) for e, f in zip(ef, ec)] if kf == kc else []
        lead = _leading_agreement(ef, ec, tol)
        out.append(
            {
                "a0": fine["a0"],
                "dt_fine": fine["dt"],
                "dt_coarse": coarse["dt"],
                "same_kinds": kf == kc,
                "max_dt_event": max(dts, default=0.0),
                "tolerance": tol,
                "ok": lead == len(ef) == len(ec),
                "kinds_fine": kf,
                "kinds_coarse": kc,
                # how far the two agree: at large a0 the transient amplifies the step
                # error (docs/methods.md, "Defaults, accuracy, failures"), so a pair that
                # differs shares its first events and parts at some time
                "leading_agree": lead,
                "t_first_difference": min(
                    [e[0] for e in (ef[lead : lead + 1] + ec[lead : lead + 1])], default=None
                ),
            }
        )
    return out


def _leading_agreement(ef: list, ec: list, tol: float) -> int:
    """Number of leading events of the same kind within ``tol`` of each other (the pair
    agrees when that is all of both runs' events)."""
    n = 0
    while n < min(len(ef), len(ec)) and ef[n][1] == ec[n][1] and abs(ef[n][0] - ec[n][0]) <= tol:
        n += 1
    return n


def _logged(log: str | None, cases: list) -> list[dict]:
    """Runs of ``cases`` already in the JSON-lines ``log`` (a rerun resumes from them)."""
    if not log or not os.path.exists(log):
        return []
    wanted = set(cases)
    with open(log) as fh:
        rows = [json.loads(line) for line in fh if line.strip()]
    return [r for r in rows if (r["a0"], r.get("dt_asked")) in wanted]


def sweep(a0s, dts, jobs: int, log: str | None = None, cheap_first: bool = False) -> list[dict]:
    """Every (a0, dt) run; with ``log``, each result is appended to that JSON-lines file
    as it completes (a long sweep leaves its finished part behind), and the runs already
    in it are not run again."""
    cases = [(a0, dt) for a0 in a0s for dt in dts]
    out = _logged(log, cases)
    done = {(r["a0"], r.get("dt_asked")) for r in out}
    cases = [c for c in cases if c not in done]
    # the slowest (large a0, small dt) first, so the pool's tail is short; or the cheapest
    # first, so that a sweep stopped early has covered most of the grid
    cases.sort(key=lambda c: (1 if cheap_first else -1) * c[0] / (c[1] or DEFAULT_DT))

    def keep(r):
        out.append(r)
        if log:
            with open(log, "a") as fh:
                fh.write(json.dumps(r) + "\n")

    if jobs <= 1:
        for c in cases:
            keep(run_one(*c))
        return out
    with ProcessPoolExecutor(jobs, initializer=init_worker) as pool:
        for fut in as_completed([pool.submit(run_one, *c) for c in cases]):
            keep(fut.result())
    return out


def print_table(results: list[dict], pairs: list[dict]) -> None:
    print(
        f"{'a0':>5} {'dt':>8} {'status':>6} {'wall':>7} {'p>=0':>5} {'gap>=0':>6} "
        f"{'load err':>9}  events (t kind)"
    )
    for r in sorted(results, key=lambda r: (r["a0"], r.get("dt") or 0)):
        dt = r.get("dt") or r["dt"]
        if not r["ok"]:
            print(f"{r['a0']:>5} {dt!s:>8} {'ERROR':>6} {r['wall_s']:7.1f}  {r['error']}")
            continue
        ev = ", ".join(f"{e[0]:.3f} {e[1]}" for e in r["events"]) or "-"
        if r.get("unresolved_levels"):
            ev += f"  [{r['unresolved_levels']} level(s) at the resolution limit]"
        for t, m in r.get("ring_increases", []):
            ev += f"  [basis enlarged to {m} at t = {t:.4g}]"
        print(
            f"{r['a0']:>5} {r['dt']:8.5f} {'ok':>6} {r['wall_s']:7.1f} "
            f"{'yes' if r['min_pressure_ok'] else 'NO':>5} "
            f"{'yes' if r['min_gap_ok'] else 'NO':>6} {r['equilibrium_error']:9.1e}  {ev}"
        )
    print()
    bad = [p for p in pairs if not p["ok"]]
    print(
        f"neighbouring step sizes: {len(pairs) - len(bad)} of {len(pairs)} pairs agree "
        f"(same event kinds, times within two steps)"
    )
    for p in bad:
        print(
            f"  a0 = {p['a0']}: dt {p['dt_fine']:.4g} vs {p['dt_coarse']:.4g}: "
            f"{p['kinds_fine']} vs {p['kinds_coarse']}, max |dt_event| "
            f"{p['max_dt_event']:.3g} > {p['tolerance']:.3g}; the first {p['leading_agree']} "
            f"agree, the first difference at t = {p['t_first_difference'] or float('nan'):.4g}"
        )
    errors = sum(not r["ok"] for r in results)
    total = sum(r["wall_s"] for r in results)
    print(f"{len(results)} runs, {errors} SolverErrors, sum of run times {total:.0f} s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a0 in {2, 10, 15, 20}, 3 steps")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--json", help="write the raw results here")
    ap.add_argument(
        "--log", help="append each finished run to this JSON-lines file (a rerun resumes)"
    )
    ap.add_argument("--cheap-first", action="store_true", help="run the cheapest cases first")
    ap.add_argument("--dt", nargs="+", help="only these steps ('default' for the default)")
    ap.add_argument("--a0", type=float, nargs="+", help="only these a0 (default: the grid)")
    args = ap.parse_args(argv)
    a0s, dts = (QUICK_A0S, QUICK_DTS) if args.quick else (A0S, DTS)
    if args.a0:
        a0s = tuple(args.a0)
    if args.dt:
        dts = tuple(None if d == "default" else float(d) for d in args.dt)
    t0 = time.perf_counter()
    results = sweep(a0s, dts, args.jobs, args.log, args.cheap_first)
    pairs = [p for a0 in a0s for p in compare_events([r for r in results if r["a0"] == a0])]
    print_table(results, pairs)
    print(f"wall time of the sweep: {time.perf_counter() - t0:.0f} s with {args.jobs} jobs")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"results": results, "pairs": pairs}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
