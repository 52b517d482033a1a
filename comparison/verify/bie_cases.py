"""Integral-equation cases: the Carslaw-Jaeger kernel, the critical eigenvalue, the
isothermal limit and the Hertz-shape model (docs/verification.md). Each ``run_*`` returns
:func:`~comparison.verify.case.result`; ``tests/test_bie_kernels.py``,
``tests/test_bie_steady.py``, ``tests/test_bie_fast.py`` and ``tests/test_hertz_shape.py``
assert the same quantities.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import bie_solver
from bie_solver import hertz_model as hs
from bie_solver import steady
from bie_solver import thermal_kernels as tk
from comparison.verify.case import result
from comparison.verify.quantity import q_abs, q_bound, q_rel, q_window
from comparison.verify.references import (
    BETA_FIVE_DIGITS,
    BETA_PAPER,
    carslaw_jaeger_centre_dimensionless,
)

__all__ = [
    "BETA_PAPER",
    "CJ_POINTS",
    "run_carslaw_jaeger_kernel",
    "run_critical_eigenvalue",
    "run_hertz_shape_limit",
    "run_hertz_shape_slope",
    "run_isothermal_hertz",
]

#: (disk radius a [a_cr], time t [a_cr^2/k]) of the kernel check: early, unit, late, wide
CJ_POINTS = ((1.0, 0.01), (1.0, 1.0), (0.3, 5.0), (4.0, 2.0))
#: refinement levels of the eigenvalue study
EIGEN_LEVELS = (8, 16, 32, 64, 128)


def run_carslaw_jaeger_kernel(out_dir: Path | None = None) -> dict:
    """The temperature coefficient of a uniform unit flux on a disk, at the centre."""
    qs = []
    for a, t in CJ_POINTS:
        computed = 2 / (3 * math.pi**1.5) * float(tk.temp_coefficient(0.0, 0.0, a, 0.0, t))
        ref = float(carslaw_jaeger_centre_dimensionless(1.0, a, t))
        qs.append(q_rel(f"T(0, t) [T0], a = {a:g}, t = {t:g}", ref, computed, 1e-12))
    return result(qs)


def run_critical_eigenvalue(out_dir: Path | None = None) -> dict:
    """beta = pi / Lambda_1 by the spectral Galerkin method, N = 8..128, and collocation."""
    lam = np.array([steady.critical_eigenpair(n).lam for n in EIGEN_LEVELS])
    diffs = np.abs(np.diff(lam))
    orders = np.log2(diffs[:-1] / diffs[1:])
    richardson = lam[-1] + (lam[-1] - lam[-2]) / (2.0 ** orders[-1] - 1.0)
    beta = math.pi / richardson
    pc = steady.critical_eigenpair(EIGEN_LEVELS[-1]).p_center
    lam_c = steady.eigenvalue_collocation(EIGEN_LEVELS[-1])
    qs = [
        q_abs(
            f"beta = pi / Lambda_1 (Richardson), vs the paper's {BETA_PAPER}",
            BETA_PAPER,
            beta,
            5e-4,
            given=True,
        ),
        # the fifth digit: docs/verification.md, "Anchors"
        q_abs("beta to five digits", BETA_FIVE_DIGITS, beta, 5e-5, given=True),
        q_abs("Lambda_1, Galerkin vs collocation (N = 128)", lam_c, lam[-1], 1e-8),
        q_window("observed order (N = 32, 64, 128)", orders[-1], 3.3, 4.7, 4.0),
        q_bound("|Lambda_1(128) - Lambda_1(64)|", diffs[-1], 1e-7),
        q_abs(
            "bie_solver.critical_eigenvalue() vs Richardson",
            beta,
            steady.critical_eigenvalue(),
            1e-7,
        ),
        # Hertz would give 1.5
        q_abs(
            "centre pressure of the a0 -> inf steady state [P/(pi a^2)]",
            1.908,
            pc,
            1e-3,
            given=True,
        ),
    ]
    return result(
        qs,
        {
            "levels": list(EIGEN_LEVELS),
            "lambda": lam.tolist(),
            "diffs": diffs.tolist(),
            "orders": orders.tolist(),
            "richardson": richardson,
            "beta": beta,
            "collocation": lam_c,
        },
    )


def run_isothermal_hertz(out_dir: Path | None = None) -> dict:
    """The fast scheme without heating (thermal=False) stays at the Hertz solution."""
    a0 = 4.0
    res = bie_solver.solve(
        a0=a0, t_end=1.0, method="fast", dt=0.25, rings=8, thermal=False, pressure_times=(1.0,)
    )
    r, p = res.pressure[1.0]
    ph = 3 / (2 * math.pi * a0**2) * np.sqrt(np.clip(1 - r**2 / a0**2, 0, None))
    l2 = float(np.sqrt(np.trapezoid((p - ph) ** 2 * r, r) / np.trapezoid(ph**2 * r, r)))
    k = int(np.argmax(np.abs(res.a / a0 - 1)))
    qs = [
        q_rel("a(t) [a_cr], worst step", a0, res.a[k], 1e-3, f"t = {res.t[k]:g}"),
        q_bound("Delta0(t) / Delta0_Hertz, max |. - 1|", np.max(np.abs(res.delta0 - 1)), 1e-3),
        q_bound("p(r) at t = 1, relative L2", l2, 1e-2),
        q_bound("inner radius b (a disk: 0)", float(np.abs(res.b).max()), 0.0),
    ]
    return result(
        qs, {"r": np.asarray(r).tolist(), "p": np.asarray(p).tolist(), "hertz": ph.tolist()}
    )


def run_hertz_shape_slope(out_dir: Path | None = None) -> dict:
    """Early on the Hertz-shape model follows a(t) = a0 - 8 t / (3 beta) (erratum 5)."""
    fine = bie_solver.hertz_shape(5.0, 0.2, dt=0.001)
    coarse = bie_solver.hertz_shape(5.0, 0.2, dt=0.002)
    slope = (fine.a[1:] - 5.0) / fine.t[1:]
    exact = hs.initial_slope()
    err = float(np.abs(slope - exact).max())
    err_c = float(np.abs((coarse.a[1:] - 5.0) / coarse.t[1:] - exact).max())
    qs = [
        q_abs("initial slope -8/(3 beta) [a_cr per k t/a_cr^2]", -1.703, exact, 5e-4, given=True),
        q_bound("max |discrete slope + 8/(3 beta)|, dt = 0.001", err, 5e-7),
        q_window("error ratio dt = 0.002 / 0.001 (second order: 4)", err_c / err, 3.5, 4.5, 4.0),
        q_abs("slope in the paper's unit 4 k t/a_cr^2", -0.425, slope[-1] / 4, 1e-3, given=True),
    ]
    return result(qs, {"t": fine.t.tolist(), "a": fine.a.tolist(), "slope": exact})


def run_hertz_shape_limit(out_dir: Path | None = None) -> dict:
    """The model's steady radius: root of 1/a^3 - 2/(beta a^2) = 1/a0^3, -> beta/2."""
    a0s = (5.0, 10.0, 20.0, 40.0)
    gaps = [BETA_PAPER / 2 - hs.steady_radius_hertz_shape(a0) for a0 in a0s]
    qs = [
        q_rel(
            "a_inf(a0 = inf) = beta/2",
            BETA_PAPER / 2,
            hs.steady_radius_hertz_shape(math.inf),
            1e-15,
        ),
        q_abs(
            "a_inf(a0 = 100), paper: 0.783",
            0.783,
            hs.steady_radius_hertz_shape(100.0),
            5e-4,
            given=True,
        ),
    ]
    for (lo, g_lo), (hi, g_hi) in zip(zip(a0s, gaps), zip(a0s[1:], gaps[1:])):
        qs.append(
            q_window(
                f"order of beta/2 - a_inf in a0, {lo:g} -> {hi:g}",
                math.log2(g_lo / g_hi),
                2.7,
                3.3,
                3.0,
            )
        )
    a = hs.steady_radius_hertz_shape(7.0)
    qs.append(
        q_rel(
            "root residual 1/a^3 - 2/(beta a^2) at a0 = 7",
            7.0**-3,
            a**-3 - 2 / (BETA_PAPER * a * a),
            1e-12,
        )
    )
    qs.append(q_bound("min(beta/2 - a_inf) > 0 (approached from below): -min", -min(gaps), 0.0))
    return result(qs, {"a0": list(a0s), "gap": gaps})
