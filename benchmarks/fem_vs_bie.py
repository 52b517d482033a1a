"""FE reference against the BIE fast solution: a0 = 5, t in [0, 3] (k t / a_cr^2).

    python benchmarks/fem_vs_bie.py [--levels 2 3] [--a0 5] [--t-end 3]

Prints, per FE level: wall time (and per phase), unknowns, contact nodes, steps, the maximum
relative difference of a(t) and of T(0, t) (t >= 0.3, where T is not tiny) against
``bie_solver.solve(a0, t_end, method="fast")`` on the FE time grid (BIE interpolated
linearly), and the relative L2 difference of p(r) at t = 0.5, 1, 2, and the relative error of T(0,
t) at
the first three FE steps against a BIE run at a quarter of the FE step (the frictional
flux is switched on at t = 0 and T grows like sqrt(t); see ``fem_reference.heat.step_plan``;
the 1-D asymptote ``8 sqrt(t) / (pi^1.5 a0^2)`` is not the reference here: p(0) grows as
the contact shrinks, +2% at t = 0.04).  Measures
only; nothing is asserted.  To measure an older ``fem_reference`` put its package folder
first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import os
import time

# single-threaded BLAS: on the shared 2-core machine threaded BLAS in the per-step dense
# products oversubscribes the cores (measured: level 2 took 2-3x longer with threads)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def _l2(r1, p1, r2, p2):
    """Relative L2 (weight r) difference of two pressure profiles, on a fine common grid."""
    hi = max(r1[p1 > 0].max(initial=0), r2[p2 > 0].max(initial=0)) * 1.02
    x = np.linspace(0.0, hi, 2001)
    f1 = np.interp(x, r1, p1, right=0.0)
    f2 = np.interp(x, r2, p2, right=0.0)
    return float(np.sqrt(np.trapezoid((f1 - f2) ** 2 * x, x) / np.trapezoid(f2**2 * x, x)))


def _first_steps(bie_solver, a0, d, k=3):
    """Relative T(0, t) difference at the first k FE steps against a BIE run at a quarter
    of the FE step (nested), where T grows like sqrt(t) from the switch-on of the flux."""
    t = np.asarray(d["t"][1 : k + 1])
    dt = float(t[0])
    fine = bie_solver.solve(a0, k * dt, method="fast", dt=dt / 4, temperature_radii=(0.0,))
    ref = np.interp(t, fine.t, fine.temperature[0.0])
    return np.asarray(d["T_center"][1 : k + 1]) / ref - 1


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--a0", type=float, default=5.0)
    ap.add_argument("--t-end", dest="t_end", type=float, default=3.0)
    args = ap.parse_args(argv)

    import bie_solver
    import fem_reference as fr
    from comparison.mapping import fem_to_dimensionless, parameters_for_a0

    times = [t for t in (0.5, 1.0, 2.0) if t <= args.t_end]
    w0 = time.perf_counter()
    bie = bie_solver.solve(
        args.a0, args.t_end, method="fast", temperature_radii=(0.0,), pressure_times=tuple(times)
    )
    print(
        f"BIE fast: {time.perf_counter() - w0:.1f} s wall, {bie.stats.get('steps')} steps, "
        f"{bie.stats.get('rings')} rings"
    )
    kw = parameters_for_a0(args.a0)
    prm = fr.Parameters(**kw)
    ts = prm.time_scale
    print(f"material {kw}")
    print(
        "level  wall_s  setup  precomp  steps_s  unknowns nodes  steps  max|da/a|  at t   "
        "max|dT/T|  L2 p(" + ", ".join(f"{t:g}" for t in times) + ")  "
        "T(0) vs BIE(dt/4) at steps 1,2,3  coeffs"
    )
    for level in args.levels:
        res = fr.solve(
            prm,
            args.t_end * ts,
            level=level,
            temperature_radii=[0.0],
            pressure_times=[t * ts for t in times],
        )
        d = fem_to_dimensionless(res, kw)
        t = d["t"]
        a_b = np.interp(t, bie.t, bie.a)
        rel = np.abs(d["a"] / a_b - 1)
        T_b = np.interp(t, bie.t, bie.temperature[0.0])
        m = t >= 0.3
        relT = np.abs(d["T_center"][m] / T_b[m] - 1)
        l2 = []
        for tq in times:
            rf, pf = d["pressure"][min(d["pressure"], key=lambda x: abs(x - tq))]
            rb, pb = bie.pressure[tq]
            l2.append(_l2(np.asarray(rf), np.asarray(pf), np.asarray(rb), np.asarray(pb)))
        s = res.stats
        print(
            f"{level:5d}  {s['wall_s']:6.1f}  {s['wall_setup_s']:5.1f}  "
            f"{s['wall_precompute_s']:7.1f}"
            f"  {s['wall_steps_s']:7.1f}  {s['unknowns']:6d}  {s['contact_nodes']:5d}  "
            f"{s['steps']:5d}"
            f"  {rel.max():9.2e}  {t[rel.argmax()]:5.2f}  {relT.max():9.2e}  "
            + "  ".join(f"{x:.2e}" for x in l2)
            + "  "
            + " ".join(f"{x:+.2%}" for x in _first_steps(bie_solver, args.a0, d))
            + f"  {s.get('step_coefficients', 2)}",
            flush=True,
        )


if __name__ == "__main__":
    main()
