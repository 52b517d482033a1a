"""Work-precision of the fast and the paper scheme, a0 = 5, t in [0, 3] (issue 2).

Prints, in one run, for both schemes: max relative error of a(t) over t in [0, 3] against
the converged reference ``tests/data/bie_reference_a0_5.json`` (made by
``benchmarks/bie_reference.py``: Richardson over dt and rings), wall time, steps, rings,
and the error and time ratios at equal time steps.  Errors are taken at t = 0, 0.1, ..., 3
(every step size used divides 0.1).  Timings are wall-clock on this machine, one run each;
compare ratios, not absolute numbers.

    python benchmarks/bie_fast_vs_paper.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import bie_solver

REF = Path(__file__).resolve().parent.parent / "tests" / "data" / "bie_reference_a0_5.json"
A0, T_END = 5.0, 3.0
FAST = [(0.1, 8), (0.05, 10), (0.025, 12), (None, None), (0.0125, 16)]
PAPER = [(0.1, 20), (0.05, 40), (0.025, 80)]


def max_error(res, ref_t, ref_a):
    """Max relative error of a(t) at t = 0, 0.1, ..., t_end; (error, time of the max)."""
    tk = np.round(np.arange(0, int(round(T_END / 0.1)) + 1) * 0.1, 10)
    dt = res.t[1] - res.t[0]
    dref = ref_t[1] - ref_t[0]
    ia = np.rint(tk / dt).astype(int)
    ib = np.rint(tk / dref).astype(int)
    if np.max(np.abs(res.t[ia] - tk)) > 1e-9 or np.max(np.abs(ref_t[ib] - tk)) > 1e-9:
        raise ValueError("time step must divide 0.1")
    e = np.abs(res.a[ia] - ref_a[ib]) / ref_a[ib]
    k = int(np.argmax(e))
    return float(e[k]), float(tk[k])


def run(method, dt, rings):
    t0 = time.perf_counter()
    res = bie_solver.solve(a0=A0, t_end=T_END, method=method, dt=dt, rings=rings)
    return res, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the finest paper run")
    args = ap.parse_args(argv)
    ref = json.loads(REF.read_text())
    ref_t, ref_a = np.array(ref["t"]), np.array(ref["a"])
    est = float(np.max(np.array(ref["error_estimate"]) / ref_a))
    print(f"reference: {REF.name}, a0 = {A0}, max relative error estimate {est:.1e}")
    print(
        f"{'scheme':7s} {'dt':>7s} {'rings':>5s} {'steps':>5s} {'wall s':>7s} "
        f"{'max rel err a':>13s} {'at t':>5s}"
    )
    rows = {}
    for method, table in (("fast", FAST), ("paper", PAPER[:2] if args.quick else PAPER)):
        for dt, rings in table:
            res, wall = run(method, dt, rings)
            err, tmax = max_error(res, ref_t, ref_a)
            st = res.stats
            dtu = float(res.t[1] - res.t[0])
            label = "default" if dt is None else ""
            print(
                f"{method:7s} {dtu:7.4f} {st['rings']:5d} {st['steps']:5d} {wall:7.2f} "
                f"{err:13.2e} {tmax:5.1f} {label}",
                flush=True,
            )
            rows[(method, round(dtu, 6))] = (err, wall, st["rings"])
    print("\nratios at equal dt (paper / fast):")
    for (method, dtu), (err_p, wall_p, rings_p) in rows.items():
        if method != "paper" or ("fast", dtu) not in rows:
            continue
        err_f, wall_f, rings_f = rows[("fast", dtu)]
        print(
            f"  dt = {dtu:.4f}: error {err_p / err_f:8.1f}x, wall {wall_p / wall_f:6.2f}x "
            f"(paper {rings_p} rings, fast {rings_f} modes)"
        )
    perr = [rows[k][0] for k in sorted(rows, reverse=True) if k[0] == "paper"]
    if len(perr) >= 3:
        # independent check of the reference: the paper scheme's error against it falls
        # like dt (its design order) -- it converges to the same a(t)
        ratios = [perr[i] / perr[i + 1] for i in range(len(perr) - 1)]
        print(
            "\npaper error ratio per halving of dt (and doubling of rings):",
            ", ".join(f"{x:.2f}" for x in ratios),
            "(first order: 2)",
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
