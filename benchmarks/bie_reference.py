"""Converged reference a(t) for a0 = 5, t in [0, 3], computed by the project itself.

Method (Richardson over dt and over rings, both with the fast scheme):

1. Time: three runs with ``dt = 0.025, 0.0125, 0.00625`` at ``rings = 22`` and a wide far
   xi grid (``xi_far = 640``).  At every output time ``t_k = 0.025 k`` the observed order
   ``p(t) = log2(|a1 - a2| / |a2 - a3|)`` is computed and clipped to ``[1.2, 3]`` (the scheme
   is second order once the initial layer has passed; near ``t = 0`` the observed order is
   about 1.5), and ``a_dt = a3 + (a3 - a2) / (2^p - 1)``.
2. Rings: two runs at ``dt = 0.0125`` with ``rings = 14, 22``; the error in rings decays like
   ``M^-4`` (tests/test_bie_fast.py), so ``a_M = a22 + (a22 - a14) / ((22/14)^4 - 1)`` and
   the correction ``a_M - a22`` is added to ``a_dt``.
3. The error estimate per time is the sum of the two absolute corrections (a bound, since
   each correction overestimates the remaining error of its own extrapolation).

Run ``python benchmarks/bie_reference.py [--out tests/data/bie_reference_a0_5.json]``;
it takes a few minutes on 2 cores.  The gold file in ``tests/data`` was made by this script.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import bie_solver

A0 = 5.0
T_END = 3.0
T_OUT = 0.025
DTS = (0.025, 0.0125, 0.00625)
M_FINE, M_COARSE = 22, 14
XI_FAR = 640.0


def _run(dt: float, rings: int) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    res = bie_solver.solve(a0=A0, t_end=T_END, method="fast", dt=dt, rings=rings, xi_far=XI_FAR)
    step = int(round(T_OUT / dt))
    return res.a[::step], time.perf_counter() - t0


def reference() -> dict:
    """Compute the reference series and its error estimate (see module docstring)."""
    runs = {}
    walls = {}
    for dt in DTS:
        runs[(dt, M_FINE)], walls[f"dt={dt},rings={M_FINE}"] = _run(dt, M_FINE)
    runs[(DTS[1], M_COARSE)], walls[f"dt={DTS[1]},rings={M_COARSE}"] = _run(DTS[1], M_COARSE)
    a1, a2, a3 = (runs[(dt, M_FINE)] for dt in DTS)
    d12, d23 = np.abs(a1 - a2), np.abs(a2 - a3)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log2(d12 / d23)
    p = np.where(np.isfinite(p), np.clip(p, 1.2, 3.0), 2.0)
    corr_t = (a3 - a2) / (2.0**p - 1.0)
    a_dt = a3 + corr_t
    ac, af = runs[(DTS[1], M_COARSE)], runs[(DTS[1], M_FINE)]
    corr_m = (af - ac) / ((M_FINE / M_COARSE) ** 4 - 1.0)
    a_ref = a_dt + corr_m
    t = np.arange(a_ref.size) * T_OUT
    return {
        "a0": A0,
        "t_end": T_END,
        "time_unit": "k t / a_cr^2",
        "length_unit": "a_cr",
        "method": "fast scheme, Richardson over dt (observed order, clipped to [1.2, 3]) "
        "and over rings (order 4); see benchmarks/bie_reference.py",
        "levels": {"dt": list(DTS), "rings": [M_COARSE, M_FINE], "xi_far": XI_FAR},
        "t": t.tolist(),
        "a": a_ref.tolist(),
        "error_estimate": (np.abs(corr_t) + np.abs(corr_m)).tolist(),
        "observed_dt_order": p.tolist(),
        "wall_s": walls,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the JSON here")
    args = ap.parse_args(argv)
    ref = reference()
    err = np.array(ref["error_estimate"]) / np.array(ref["a"])
    print(
        f"reference a(t), a0 = {A0}: {len(ref['t'])} times, max relative error estimate "
        f"{err.max():.2e}; a(1) = {ref['a'][40]:.8f}, a(2) = {ref['a'][80]:.8f}, "
        f"a(3) = {ref['a'][120]:.8f}"
    )
    print(
        "observed dt order at t = 0.5, 1, 2, 3:",
        [round(ref["observed_dt_order"][k], 2) for k in (20, 40, 80, 120)],
    )
    print("wall:", {k: round(v, 1) for k, v in ref["wall_s"].items()})
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(ref, indent=1))
        print("wrote", args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
