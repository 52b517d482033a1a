"""FE reference against the BIE fast solution: a0 = 5, t in [0, 3] (k t / a_cr^2), both FE
meshes side by side in one run.

    python benchmarks/fem_vs_bie.py [--levels 1 2 3] [--meshes tensor surface] [--a0 5]
                                    [--t-end 3] [--ref-dt 0.005] [--ref-rings 28]
                                    [--fe-dt DT] [--scheme bdf2|bdf3|backward_euler]

Prints, per FE mesh kind (``fem_reference.model.MESH``: ``tensor`` the graded tensor
product, ``surface`` the surface-graded mesh, docs/fem-mesh.md) and level: unknowns,
contact nodes, the contact node spacing (a_cr), wall and CPU time (and per phase), the
maximum relative difference of a(t) over *all* FE time levels (node-crossing spikes
included) and of T(0, t) (t >= 0.3, where T is not tiny) against a fine BIE fast run
(``--ref-dt``, ``--ref-rings``; measured: dt 0.005 against the default step moves a(t) by
8e-4, 28 rings against 14 by 5e-5), the relative L2 difference of p(r) at t = 0.5, 1, 2
against the default BIE fast run, and the relative error of T(0, t) at the first three FE
steps against a BIE run at a quarter of the FE step (the frictional flux is switched on at
t = 0 and T grows like sqrt(t); see ``fem_reference.heat.step_plan``).  Then the new/old
ratios of wall time, CPU time and error at each level.  The load average (``uptime``) is
printed before and after: the machine is shared, so compare ratios within one run and the
CPU times (one BLAS thread).  ``--fe-dt`` gives every FE level one step (a_cr^2/k) instead
of its default (``0.01 * 2^(2 - level)`` for BDF2, twice that for BDF3); ``--scheme`` the
FE's heat integrator.  Measures only; nothing is asserted.
"""

from __future__ import annotations

import argparse
import math
import os
import time

# single-threaded BLAS: on the shared 2-core machine threaded BLAS in the per-step dense
# products oversubscribes the cores (measured: level 2 took 2-3x longer with threads)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from fem_reference.heat import TIME_SCHEMES  # noqa: E402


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


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _run(fr, model, mesh, level, prm, args, times):
    """One FE run on mesh kind ``mesh``: (result, CPU seconds)."""
    model.MESH = mesh  # the solver reads the kind at call time (default_geometry)
    c0 = time.process_time()
    res = fr.solve(
        prm,
        args.t_end * prm.time_scale,
        level=level,
        dt=None if args.fe_dt is None else args.fe_dt * prm.time_scale,
        **({} if args.scheme is None else {"scheme": args.scheme}),
        temperature_radii=[0.0],
        pressure_times=[t * prm.time_scale for t in times],
    )
    return res, time.process_time() - c0


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--meshes", nargs="+", default=["tensor", "surface"])
    ap.add_argument("--a0", type=float, default=5.0)
    ap.add_argument("--t-end", dest="t_end", type=float, default=3.0)
    ap.add_argument("--ref-dt", dest="ref_dt", type=float, default=0.005)
    ap.add_argument("--ref-rings", dest="ref_rings", type=int, default=28)
    ap.add_argument("--fe-dt", dest="fe_dt", type=float, default=None)
    ap.add_argument("--scheme", choices=sorted(TIME_SCHEMES), help="default: the solver's")
    args = ap.parse_args(argv)
    if args.fe_dt is not None and not (math.isfinite(args.fe_dt) and args.fe_dt > 0):
        ap.error(f"--fe-dt must be a positive step in a_cr^2/k, got {args.fe_dt!r}")

    import bie_solver
    import fem_reference as fr
    from comparison.mapping import fem_to_dimensionless, parameters_for_a0
    from fem_reference import model

    print(f"load average at start: {_load()}")
    times = [t for t in (0.5, 1.0, 2.0) if t <= args.t_end]
    w0 = time.perf_counter()
    bie = bie_solver.solve(
        args.a0, args.t_end, method="fast", temperature_radii=(0.0,), pressure_times=tuple(times)
    )
    ref = bie_solver.solve(
        args.a0,
        args.t_end,
        method="fast",
        dt=args.ref_dt,
        rings=args.ref_rings,
        temperature_radii=(0.0,),
    )
    print(
        f"BIE fast: default {bie.stats.get('steps')} steps, {bie.stats.get('rings')} rings; "
        f"reference dt = {args.ref_dt:g}, {args.ref_rings} rings "
        f"({time.perf_counter() - w0:.1f} s wall for both)"
    )
    kw = parameters_for_a0(args.a0)
    prm = fr.Parameters(**kw)
    print(f"material {kw}")
    head = (
        "mesh     level  wall_s  cpu_s  setup  precomp  steps_s  unknowns nodes  h/a_cr  "
        "steps  max|da/a|  at t   max|dT/T|  L2 p(" + ", ".join(f"{t:g}" for t in times) + ")"
        "  T(0) vs BIE(dt/4) at steps 1,2,3"
    )
    print(head)
    rows = {}
    for level in args.levels:
        for mesh in args.meshes:
            res, cpu = _run(fr, model, mesh, level, prm, args, times)
            d = fem_to_dimensionless(res, kw)
            t = d["t"]
            rel = np.abs(d["a"] / np.interp(t, ref.t, ref.a) - 1)
            m = t >= 0.3
            relT = np.abs(d["T_center"][m] / np.interp(t[m], ref.t, ref.temperature[0.0]) - 1)
            l2 = []
            for tq in times:
                rf, pf = d["pressure"][min(d["pressure"], key=lambda x: abs(x - tq))]
                rb, pb = bie.pressure[tq]
                l2.append(_l2(np.asarray(rf), np.asarray(pf), np.asarray(rb), np.asarray(pb)))
            s = res.stats
            spacing = _spacing(res, prm)
            rows[mesh, level] = (s["wall_s"], cpu, rel.max())
            print(
                f"{mesh:8s} {level:5d}  {s['wall_s']:6.1f}  {cpu:5.1f}  {s['wall_setup_s']:5.1f}  "
                f"{s['wall_precompute_s']:7.1f}  {s['wall_steps_s']:7.1f}  {s['unknowns']:8d}  "
                f"{s['contact_nodes']:4d}  {spacing:.4f}  {s['steps']:5d}  {rel.max():9.2e}  "
                f"{t[rel.argmax()]:5.2f}  {relT.max():9.2e}  "
                + "  ".join(f"{x:.2e}" for x in l2)
                + "  "
                + " ".join(f"{x:+.2%}" for x in _first_steps(bie_solver, args.a0, d)),
                flush=True,
            )
    if len(args.meshes) == 2:
        old, new = args.meshes
        print(f"ratios {new}/{old} per level: wall, cpu, max|da/a|")
        for level in args.levels:
            (wo, co, eo), (wn, cn, en) = rows[old, level], rows[new, level]
            print(f"  level {level}: {wn / wo:.2f}  {cn / co:.2f}  {en / eo:.2f}")
    print(f"load average at end: {_load()}")


def _spacing(res, prm) -> float:
    """Largest node spacing of the contact candidates [a_cr] (the radii of a pressure
    snapshot; uniform on the surface mesh's band)."""
    r = np.asarray(next(iter(res.pressure.values()))[0], float)
    return float(np.diff(r).max() / prm.a_cr)


if __name__ == "__main__":
    main()
