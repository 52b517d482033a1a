"""Stress grid of both solvers (issue 6): what passes, what breaks, and how long it takes.

    python benchmarks/stress_grid.py [--quick] [--only bie|fem] [--out FILE.md]

Every case runs once, serially, in this process (timings do not share the cores), and is
judged by the per-step properties of ``tests/test_stress_bie.py`` / ``test_stress_fem.py``
with the same stated tolerances:

* BIE: finite a, b, Delta0, T; load equilibrium <= 1e-10; p >= -1e-8 (3/(2 pi a^2));
  gap >= -1e-4 x the Hertz approach 3/(8 a0); for t_end >= 50 also
  |a(t_end)/steady_radius(a0) - 1| < 0.5 %.
* FE: finite series; |sum lambda / P - 1| <= 1e-10; lambda_j >= 0 where w_j > 0
  (``multiplier_min``); 0 <= b < a; for t_end >= 50 |a/steady_radius - 1| < 4 % (level 0)
  / 1 % (level 1).

A case is ``ok``, ``CHECK`` (ran, but a property failed: that is a wrong result),
``SolverError`` / ``InputError`` (a clear, named refusal) or ``CRASH`` (any other
exception: a defect).  The table is printed; nothing is asserted.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings

import numpy as np

SETTLE_TOL = 5e-3
FE_SETTLE = {0: 0.04, 1: 0.01, 2: 0.01}


# ------------------------------------------------------------------------- the checks
def bie_checks(res, a0):
    import bie_solver

    s = res.stats
    bad = []
    for name in ("a", "b", "delta0"):
        if not np.all(np.isfinite(getattr(res, name))):
            bad.append(f"{name} not finite")
    for r, T in res.temperature.items():
        if not np.all(np.isfinite(T)):
            bad.append(f"T({r:g}) not finite")
    eq = s.get(
        "per_step_equilibrium_error",
        [s.get("equilibrium_error", s.get("equilibrium_residual_max"))],
    )
    pm = np.asarray(
        s.get("per_step_min_pressure", [s.get("min_pressure", s.get("pressure_min", 0.0))])
    )
    gm = np.asarray(s.get("per_step_min_gap", [s.get("min_gap", s.get("gap_min", 0.0))]))
    if max(eq) > 1e-10:
        bad.append(f"equilibrium {max(eq):.1e}")
    pscale = 3 / (2 * math.pi * float(np.min(res.a)) ** 2)
    if pm.min() < -1e-8 * pscale:
        bad.append(f"p_min {pm.min() / pscale:.1e}")
    hz = 3 / (8 * a0)
    if gm.min() < -1e-4 * hz:
        bad.append(f"gap {gm.min() / hz:.1e} hz")
    note = f"gap {gm.min() / hz:+.1e} hz"
    if res.t[-1] >= 50:
        a_inf = bie_solver.steady_radius(a0)
        err = res.a[-1] / a_inf - 1
        note += f", a_end/a_inf-1 {err:+.2e}"
        if abs(err) >= SETTLE_TOL:
            bad.append(f"not settled ({err:+.2%})")
    return bad, note


def fem_checks(res, prm, level):
    bad = []
    for name in ("a", "b", "approach", "force", "multiplier_min"):
        if not np.all(np.isfinite(getattr(res, name))):
            bad.append(f"{name} not finite")
    for _r, T in res.temperature.items():
        if not np.all(np.isfinite(T)):
            bad.append("T not finite")
    eq = float(np.max(np.abs(res.force / prm.load - 1)))
    if eq > 1e-10:
        bad.append(f"equilibrium {eq:.1e}")
    if np.min(res.multiplier_min) < 0:
        bad.append(f"lambda_min {np.min(res.multiplier_min):.2e} N")
    if not (np.all(res.b >= 0) and np.all(res.b < res.a)):
        bad.append("b outside [0, a)")
    note = f"a_end {res.a[-1] / prm.a_cr:.4f}"
    if res.t[-1] / prm.time_scale >= 50:
        from bie_solver import steady_radius

        err = res.a[-1] / prm.a_cr / steady_radius(prm.a0) - 1
        note += f", a_end/a_inf-1 {err:+.2e}"
        if abs(err) >= FE_SETTLE.get(level, 0.01):
            bad.append(f"not settled ({err:+.2%})")
    return bad, note


# ---------------------------------------------------------------------------- the grid
def bie_cases(quick: bool):
    long_a0 = [0.3, 2.0, 5.0, 10.0] if quick else [0.3, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0]
    for a0 in long_a0:
        yield "a0 sweep", dict(a0=a0, t_end=50.0, dt=0.1)
    dts = [(1e-4, 0.02), (1e-3, 0.5), (0.01, 3.0), (0.1, 50.0), (0.5, 50.0)]
    for dt, t_end in dts[1:] if quick else dts:
        yield "dt sweep", dict(a0=5.0, t_end=t_end, dt=dt)
    for rings in [4, 8, 14, 40, 400] if quick else [4, 8, 14, 24, 40, 100, 400]:
        yield "rings sweep", dict(a0=5.0, t_end=3.0, dt=0.05, rings=rings)
    for rings in [4, 40] if quick else [4, 40, 100, 400]:
        yield "paper rings", dict(a0=5.0, t_end=1.0, dt=0.05, rings=rings, method="paper")
    if not quick:
        yield "paper long", dict(a0=5.0, t_end=50.0, dt=0.1, rings=40, method="paper")
        yield "paper annulus", dict(a0=10.0, t_end=6.0, dt=0.05, rings=40, method="paper")


def fem_cases(quick: bool):
    for level in [0, 1] if quick else [0, 1, 2]:
        yield "level", dict(a0=5.0, t_end=2.0, level=level, dt=0.05)
    for dt, t_end in [(1e-3, 0.05), (0.5, 10.0), (1.0, 10.0)] + ([] if quick else [(2.0, 20.0)]):
        yield "dt extreme", dict(a0=5.0, t_end=t_end, level=0, dt=dt)
    for ro in [5.0, 20.0] if quick else [3.0, 5.0, 20.0, 100.0]:
        yield (
            "domain r_out=z_out [a_h]",
            dict(a0=5.0, t_end=1.0, level=0, dt=0.05, r_out=ro, z_out=ro),
        )
    for rx in [0, 3] if quick else [0, 1, 3, 4]:
        yield "aspect (r_extra)", dict(a0=5.0, t_end=1.0, level=0, dt=0.05, r_extra=rx)
    for g in [4.0] if quick else [1.2, 4.0, 8.0]:
        yield "far grading (GROWTH)", dict(a0=5.0, t_end=1.0, level=0, dt=0.05, growth=g)
    for a0 in [2.0, 5.0] if quick else [0.3, 2.0, 5.0, 10.0]:
        yield "long run", dict(a0=a0, t_end=50.0, level=0, dt=0.1)
    if not quick:
        yield "long run", dict(a0=5.0, t_end=50.0, level=1, dt=0.1)
        yield "annulus", dict(a0=10.0, t_end=6.0, level=1, dt=0.02)


def run_bie(kw):
    import bie_solver

    res = bie_solver.solve(temperature_radii=(0.0,), **kw)
    bad, note = bie_checks(res, kw["a0"])
    extra = f"steps {res.stats['steps']}"
    if np.any(res.b > 0):
        extra += f", annulus b_max {res.b.max():.3f}"
    return bad, f"{note}; {extra}"


def run_fem(kw):
    import fem_reference as fr
    from comparison.mapping import parameters_for_a0
    from fem_reference import model

    kw = dict(kw)
    prm = fr.Parameters(**parameters_for_a0(kw.pop("a0")))
    ts, ah = prm.time_scale, prm.hertz_radius
    growth = kw.pop("growth", None)
    for k in ("r_out", "z_out"):
        if k in kw:
            kw[k] *= ah
    old = getattr(model, "GROWTH", None)
    if growth is not None:
        model.GROWTH = growth
    try:
        res = fr.solve(
            prm, t_end=kw.pop("t_end") * ts, dt=kw.pop("dt") * ts, temperature_radii=[0.0], **kw
        )
    finally:
        if growth is not None:
            model.GROWTH = old
    bad, note = fem_checks(res, prm, kw.get("level", 2))
    note += f"; unknowns {res.stats['unknowns']}, steps {res.stats['steps']}"
    if np.any(res.b > 0):
        note += f", annulus b_max {res.b.max() / prm.a_cr:.3f}"
    return bad, note


def run_case(solver, group, kw):
    import bie_solver
    import fem_reference

    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            bad, note = (run_bie if solver == "bie" else run_fem)(kw)
        status = "ok" if not bad else "CHECK: " + "; ".join(bad)
        warn = [str(w.message) for w in caught if not issubclass(w.category, DeprecationWarning)]
        if warn:
            note += f"; warned: {warn[0][:60]}"
    except (bie_solver.SolverError, fem_reference.SolverError) as exc:
        status, note = "SolverError", str(exc)[:110]
    except (bie_solver.InputError, fem_reference.InputError) as exc:
        status, note = "InputError", str(exc)[:110]
    except Exception as exc:  # noqa: BLE001 - the grid records every failure
        status, note = "CRASH", f"{type(exc).__name__}: {str(exc)[:100]}"
    return {
        "solver": solver,
        "group": group,
        "case": _fmt(kw),
        "status": status,
        "wall_s": time.perf_counter() - t0,
        "note": note,
    }


def _fmt(kw):
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in kw.items())


def table(rows) -> str:
    lines = ["| solver | group | case | status | wall [s] | note |", "|---|---|---|---|---:|---|"]
    for r in rows:
        lines.append(
            f"| {r['solver']} | {r['group']} | {r['case']} | {r['status']} | "
            f"{r['wall_s']:.1f} | {r['note'].replace('|', '/')} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced grid (a few minutes)")
    ap.add_argument("--only", choices=("bie", "fem"), default=None)
    ap.add_argument("--out", default=None, help="also write the Markdown table here")
    args = ap.parse_args(argv)
    rows = []
    t0 = time.perf_counter()
    for solver, cases in (("bie", bie_cases), ("fem", fem_cases)):
        if args.only and solver != args.only:
            continue
        for group, kw in cases(args.quick):
            row = run_case(solver, group, kw)
            rows.append(row)
            print(
                f"[{time.perf_counter() - t0:7.1f} s] {solver} {group}: {row['case']} -> "
                f"{row['status']} ({row['wall_s']:.1f} s)",
                file=sys.stderr,
                flush=True,
            )
    text = table(rows)
    counts = {}
    for r in rows:
        key = r["status"].split(":")[0]
        counts[key] = counts.get(key, 0) + 1
    summary = f"\n{len(rows)} cases in {time.perf_counter() - t0:.0f} s: " + ", ".join(
        f"{v} {k}" for k, v in sorted(counts.items())
    )
    print(text + summary)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text + "\n" + summary + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
