"""Wall and CPU time of the fast BIE scheme on a0 = 20 to t = 15 at its defaults.

The case of issue 9's cost target (30 s or less on the project machine): a disk, a disk
plus a ring, two annuli and an annulus in one run.  Prints the wall and CPU time, the
steps, linear solves, the wall and CPU time per topology (``stats["topology_wall_s"]``,
``stats["topology_cpu_s"]``; on a shared machine the CPU time is the comparable one) and,
with ``--profile``, the cProfile top entries by own time (the profiler inflates the times;
the ratios between entries are what it tells).  Run it with one BLAS thread, as the
solver's timings in the docs are:

    OPENBLAS_NUM_THREADS=1 python benchmarks/bie_a0_20.py [--a0 20] [--t-end 15] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import sys
import time

import bie_solver


def run(a0: float, t_end: float):
    """Solve once; returns (result, wall seconds, CPU seconds)."""
    w0, c0 = time.perf_counter(), time.process_time()
    res = bie_solver.solve(a0, t_end=t_end)
    return res, time.perf_counter() - w0, time.process_time() - c0


def report(res, wall: float, cpu: float, a0: float, t_end: float) -> None:
    st = res.stats
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"a0 = {a0:g} to t = {t_end:g} (dt = {res.t[1] - res.t[0]:.6g}, {st['rings']} "
        f"functions): wall {wall:.1f} s, CPU {cpu:.1f} s, load average {load:.1f}"
    )
    print(f"steps {st['steps']}, solves {st['solves']}, far updates {st['far_updates']}")
    print(
        f"near xi grid: {st['xi_nodes']} nodes at the start, {st['xi_nodes_last']} at the "
        f"end, {st['xi_regrids']} part re-grids (bie_solver.fast_history)"
    )
    print(f"{'topology':>16} {'steps':>6} {'wall s':>8} {'CPU s':>8} {'CPU ms/step':>12}")
    for topo, n in st["topology_steps"].items():
        w, c = st["topology_wall_s"][topo], st["topology_cpu_s"][topo]
        print(f"{topo:>16} {n:6d} {w:8.2f} {c:8.2f} {1e3 * c / n:12.2f}")
    print("events:", ", ".join(f"{k} t={t:.4f} r={r:.4f}" for t, k, r in st["events"]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a0", type=float, default=20.0)
    ap.add_argument("--t-end", type=float, default=15.0)
    ap.add_argument("--profile", action="store_true", help="cProfile top 10 by own time")
    ap.add_argument("--top", type=int, default=10, help="entries of the profile shown")
    args = ap.parse_args(argv)
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        res, wall, cpu = run(args.a0, args.t_end)
        prof.disable()
    else:
        res, wall, cpu = run(args.a0, args.t_end)
    report(res, wall, cpu, args.a0, args.t_end)
    if args.profile:
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(args.top)
        print("profile (wall times inflated by the profiler):")
        print(buf.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
