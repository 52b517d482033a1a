"""Errata of the source paper (docs/errata.md) that no other test checks directly.

Each test recomputes what the erratum claims from something independent of the claim:
the Hertz closed form, the project's thermal kernel (itself checked against brute-force
quadrature in test_bie_kernels.py), the scales of ``fem_reference.Parameters`` or the
converged reference solution in tests/data.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, special

import fem_reference as fr
from bie_solver import thermal_kernels as tk
from bie_solver.paper import C_T
from comparison.mapping import parameters_for_a0

EULER_GAMMA = 0.5772156649015329


def _L(r: float, s: float) -> float:
    """The ring kernel of eq. (1.4): L = (2 s / (r + s)) K(m), m = 4 r s / (r + s)^2."""
    return 2.0 * s / (r + s) * special.ellipk(4.0 * r * s / (r + s) ** 2)


def test_erratum_1_boussinesq_needs_one_over_pi():
    """u_e = ((1 - nu)/(pi mu)) int p L ds reproduces the Hertz approach and profile
    (Delta(0) - r^2/(2R) under the Hertz pressure; eq. (1.6) with R, erratum 8); the printed
    form without 1/pi is pi times too large."""
    prm = fr.Parameters(**parameters_for_a0(5.0))
    a, mu, nu = prm.hertz_radius, prm.shear_modulus, prm.nu
    p0 = 3.0 * prm.load / (2.0 * math.pi * a * a)
    for r in (0.0, 0.3 * a, 0.7 * a):
        # s = a sin(phi) takes the square root off the edge; the log singularity at s = r
        # is a break point
        def f(phi, r=r):
            return p0 * a * math.cos(phi) ** 2 * _L(r, a * math.sin(phi))

        pts = [math.asin(r / a)] if r > 0 else None
        integral = integrate.quad(
            f, 0.0, math.pi / 2, points=pts, limit=200, epsabs=0, epsrel=1e-10
        )[0]
        u = (1.0 - nu) / (math.pi * mu) * integral
        assert u == pytest.approx(prm.hertz_approach - r * r / (2.0 * prm.radius), rel=1e-8)


def _dfact(n: int) -> int:
    return math.prod(range(n, 0, -2)) if n > 0 else 1


def _paper_F1(R: float, A: float, coefficient) -> float:
    """F1(R, A) of section 2 of the paper, with the coefficient C(i, j) given."""
    small = R < A
    total = 0.0
    for i in range(1, 90):
        x, y = (A, R) if small else (R, A)
        h = (-x * x) ** i * sum(
            coefficient(i, j) ** 2 * (y / x) ** (2 * j) / ((i - j + 1) if small else (j + 1))
            for j in range(i + 1)
        )
        total += _dfact(2 * i + 1) / (_dfact(2 * i + 2) * math.factorial(i) * i) * h
    if small:
        return math.log(A / 2) + (R * R / (A * A) + EULER_GAMMA) / 2 + total
    return math.log(R / 2) + (1 + EULER_GAMMA) / 2 + total


def _printed(i: int, j: int) -> float:
    return i / (math.factorial(i - j) * math.factorial(j))


def _disk_over_F1(r, a, u, coefficient) -> float:
    """int_0^u int_{|s|<a} Phi(rho^2/(4v)) dA dv/v over u A^2 F1(R, A)."""
    A, R = a / (2 * math.sqrt(u)), r / (2 * math.sqrt(u))
    return float(tk.disp_disk(r, a, 0.0, u)) / (u * A * A * _paper_F1(R, A, coefficient))


@pytest.mark.parametrize(
    "r, a, u", [(0.0, 1.0, 0.3), (0.5, 1.0, 1.0), (0.9, 1.0, 0.5), (1.5, 1.0, 1.0), (0.3, 0.8, 2.0)]
)
def test_erratum_3_series_coefficient_is_the_binomial(r, a, u):
    """With C(i, j) = i! / ((i-j)! j!) the paper's F1 is the project's disk kernel:
    int_0^u int_disk Phi(rho^2/(4v)) dA dv/v = -8 pi u A^2 F1(R, A), A = a/(2 sqrt u),
    R = r/(2 sqrt u), inside (R < A) and outside (R >= A) the disk."""
    assert _disk_over_F1(r, a, u, math.comb) == pytest.approx(-8 * math.pi, rel=1e-10)


def test_erratum_3_printed_coefficient_misses_the_kernel():
    """The printed i / ((i-j)! j!) differs from the binomial from i = 3 on: 0.2% to 1.4%."""
    for r, a, u in ((0.0, 1.0, 0.3), (0.9, 1.0, 0.5), (1.5, 1.0, 1.0)):
        assert abs(_disk_over_F1(r, a, u, _printed) / (-8 * math.pi) - 1) > 2e-3


def test_erratum_4_thermal_constant_from_the_scales():
    """The factor of the thermal term, delta f V mu a_cr / (4 pi (1 - nu)), is 1/(4 beta)
    for any material (the FE package's own a_cr); the paper's rounded 0.16 is 0.22% more."""
    for a0, speed in ((5.0, 0.1), (12.0, 0.7)):
        prm = fr.Parameters(**parameters_for_a0(a0, speed=speed))
        c = (
            prm.distortivity
            * prm.heating
            * prm.shear_modulus
            * prm.a_cr
            / (4 * math.pi * (1 - prm.nu))
        )
        assert c == pytest.approx(C_T, rel=1e-12)
    assert 0.16 / C_T - 1 == pytest.approx(0.0022, abs=1e-4)


def test_scales_of_the_right_hand_side_and_the_temperature():
    """mu a_cr / ((1 - nu) P) times Delta(0) is 3/(8 a0) (right-hand side of eq. (1.10)),
    and f V P / (4 lambda pi^1.5 a_cr) over T0 is 2/(3 pi^1.5) (eq. (1.13) from (1.2))."""
    prm = fr.Parameters(**parameters_for_a0(7.0))
    scale = prm.shear_modulus * prm.a_cr / ((1 - prm.nu) * prm.load)
    assert scale * prm.hertz_approach == pytest.approx(3 / (8 * prm.a0), rel=1e-12)
    t_factor = prm.heating * prm.load / (4 * prm.conductivity * math.pi**1.5 * prm.a_cr)
    assert t_factor / prm.T0 == pytest.approx(2 / (3 * math.pi**1.5), rel=1e-12)


def test_erratum_5_the_linear_law_is_in_four_times_our_time_unit():
    """The converged a0 = 5 solution falls at about 1.5 a_cr per k t / a_cr^2 over most of
    the transient: near the Hertz-shape rate 8/(3 beta) = 1.70, not the paper's 0.425."""
    ref = json.loads((Path(__file__).parent / "data" / "bie_reference_a0_5.json").read_text())
    t, a = np.array(ref["t"]), np.array(ref["a"])
    mid = (t >= 0.2) & (t <= 2.0)
    slope = np.polyfit(t[mid], a[mid], 1)[0]
    print(f"\nmean slope of a(t), a0 = 5, t in [0.2, 2]: {slope:.4f} a_cr per k t/a_cr^2")
    assert abs(slope / (-8 / (3 * 1.566)) - 1) < 0.15
    assert abs(slope / -0.425 - 1) > 2.0
    assert abs(slope / 4 / -0.425 - 1) < 0.15  # in the unit 4 k t / a_cr^2


def test_paper_22_percent_claim():
    """The Hertz-shape steady radius beta/2 = 0.783 against the exact limit a_cr: 22% low."""
    import importlib

    import bie_solver

    hs = importlib.import_module("bie_solver.hertz_model")
    exact = bie_solver.steady_radius(math.inf)
    approx = hs.steady_radius_hertz_shape(math.inf)
    assert approx == pytest.approx(0.783, abs=1e-12)
    assert 1 - approx / exact == pytest.approx(0.217, abs=1e-3)
