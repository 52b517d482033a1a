"""Influence coefficients of bie_solver against brute-force adaptive quadrature."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy import integrate, special

from bie_solver import thermal_kernels as tk
from bie_solver.elastic import disk_potential, ring_displacement
from bie_solver.thermal_hankel import HankelHistory, h_fun
from comparison.verify import bie_cases
from comparison.verify.case import failures


def _elastic_brute(r, a_in, a_out):
    """(1/(2 pi)) ∫∫_ring dA / rho by nested adaptive quadrature (theta outer, s inner).

    For fixed theta != 0 the s-integrand is smooth (closest approach at s = r cos theta);
    the 2-D singularity at s = r, theta = 0 leaves a log singularity in theta at 0.
    """

    def inner(th):
        # s = c + d sinh(w) maps the near-singular peak 1/sqrt((s-c)^2 + d^2) to a smooth one
        c, d = r * np.cos(th), r * np.sin(th)
        if d == 0.0:
            return a_out - a_in if r == 0.0 else np.inf
        f = lambda w: c + d * np.sinh(w)
        return integrate.quad(
            f,
            np.arcsinh((a_in - c) / d),
            np.arcsinh((a_out - c) / d),
            epsabs=0,
            epsrel=1e-13,
            limit=200,
        )[0]

    val = 2 * integrate.quad(inner, 0.0, np.pi, epsabs=0, epsrel=1e-12, limit=200)[0]
    return val / (2 * np.pi)


@pytest.mark.parametrize(
    "r,a_in,a_out",
    [
        (0.0, 0.0, 1.0),
        (0.3, 0.0, 1.0),
        (0.5, 0.25, 0.75),
        (1.7, 0.4, 1.1),
        (0.05, 0.9, 1.0),
        (2.0, 1.9, 2.1),
        (0.0, 1.0, 1.5),
        (3.0, 0.0, 0.5),
    ],
)
def test_ring_displacement_matches_quadrature(r, a_in, a_out):
    got = ring_displacement(r, a_in, a_out)
    ref = _elastic_brute(r, a_in, a_out)
    assert abs(got - ref) <= 1e-9 * abs(ref), (got, ref)


def test_ring_displacement_exact_at_edges_and_axis():
    # r = 0: (1/(2 pi)) * 2 pi (a_out - a_in); at r = a: F0 = 2 a exactly.
    assert ring_displacement(0.0, 0.5, 2.0) == pytest.approx(1.5, rel=1e-15)
    assert disk_potential(1.3, 1.3) == pytest.approx(2.6, rel=1e-15)
    for r in (0.4, 1.2):  # edges of the ring: finite and continuous from both sides
        v = ring_displacement(r, 0.4, 1.2)
        assert np.isfinite(v)
        for eps in (1e-9, -1e-9):
            assert ring_displacement(r + eps, 0.4, 1.2) == pytest.approx(v, abs=1e-7)
    ref = _elastic_brute(1.2, 0.4, 1.2)
    assert ring_displacement(1.2, 0.4, 1.2) == pytest.approx(ref, rel=1e-9)


def test_ring_displacement_broadcasts_and_sums():
    r = np.linspace(0, 3, 7)[:, None]
    edges = np.linspace(0, 2, 9)
    parts = ring_displacement(r, edges[:-1][None, :], edges[1:][None, :])
    assert parts.shape == (7, 8)
    np.testing.assert_allclose(parts.sum(axis=1), ring_displacement(r[:, 0], 0.0, 2.0), rtol=1e-13)


# ------------------------------------------------------------------ thermal coefficients


def _disk_chords(r, a, ph):
    """rho-interval of the ray (r, 0) + rho (cos ph, sin ph) inside |x| < a."""
    b = r * np.cos(ph)
    disc = b * b - (r * r - a * a)
    if disc <= 0:
        return []
    lo, hi = -b - np.sqrt(disc), -b + np.sqrt(disc)
    return [(max(lo, 0.0), hi)] if hi > 0 else []


def _ring_chords(r, a1, a2, ph):
    out = []
    for lo, hi in _disk_chords(r, a2, ph):
        hole = _disk_chords(r, a1, ph) if a1 > 0 else []
        if not hole:
            out.append((lo, hi))
            continue
        l1, h1 = hole[0]
        if l1 > lo:
            out.append((lo, l1))
        if hi > h1:
            out.append((h1, hi))
    return out


def _thermal_brute(r, a1, a2, u1, u2, kind):
    """Defining integral of c (kind 'disp') or d ('temp') by nested adaptive quadrature.

    Polar coordinates (rho, ph) about the field point, so the self-ring singularity is
    absorbed by the Jacobian; ph and the time u = v^2 by adaptive quad; the radial
    integral exactly: ∫ rho Phi(rho^2/(4u)) drho = 4u [i0e(lo^2/(8u)) - i0e(hi^2/(8u))]
    (Phi = -2 d/dx[exp(-x/2) I0(x/2)], checked in test_phi_antiderivative) and
    ∫ rho exp(-rho^2/(4u)) drho = 2u [exp(-lo^2/(4u)) - exp(-hi^2/(4u))].
    """

    def radial(ph, u):
        tot = 0.0
        for lo, hi in _ring_chords(r, a1, a2, ph):
            if kind == "disp":  # / u from du/u
                tot += 4.0 * (special.i0e(lo * lo / (8 * u)) - special.i0e(hi * hi / (8 * u)))
            else:  # / u^(3/2)
                tot += 2.0 / np.sqrt(u) * (np.exp(-lo * lo / (4 * u)) - np.exp(-hi * hi / (4 * u)))
        return tot

    def over_time(ph):
        f = lambda v: radial(ph, v * v) * 2 * v  # u = v^2 resolves the u -> 0 layer
        return integrate.quad(f, np.sqrt(u1), np.sqrt(u2), epsabs=0, epsrel=1e-12, limit=200)[0]

    brk = [0.0, np.pi]
    for a in (a1, a2):
        if 0 < a < r:
            brk.append(np.pi - np.arcsin(a / r))  # tangent directions
    if a1 <= r <= a2:
        brk.append(np.pi / 2)
    brk = sorted(set(brk))
    return 2 * sum(
        integrate.quad(over_time, lo, hi, epsabs=0, epsrel=1e-11, limit=200)[0]
        for lo, hi in itertools.pairwise(brk)
    )


def test_phi_is_kummer_and_has_the_antiderivative():
    x = np.array([0.0, 0.01, 0.7, 3.0, 12.0, 60.0, 250.0])
    np.testing.assert_allclose(tk.phi(x), special.hyp1f1(1.5, 2.0, -x), rtol=1e-12)
    # ∫_0^X Phi = 2 [1 - i0e(X/2)]  (the radial primitive used by every route)
    for X in (0.5, 4.0, 40.0):
        q = integrate.quad(lambda s: special.hyp1f1(1.5, 2.0, -s), 0, X, epsrel=1e-13)[0]
        assert q == pytest.approx(2 * (1 - special.i0e(X / 2)), rel=1e-11)
    # ∫_0^inf Phi = 2 (docs/formulation.md)
    assert 2 * (1 - special.i0e(1e12)) == pytest.approx(2.0, rel=1e-5)


def test_psi_table_matches_quadrature():
    ys = np.array([1e-6, 1e-2, 0.5, 3.999, 4.0, 4.001, 9.0, 77.0, 1e3, 3e5, 2e8, 1e10, 1e12])
    ref = np.array(
        [
            integrate.quad(
                lambda s: tk.phi(np.exp(s)),
                np.log(y),
                np.log(y) + 80,
                epsabs=0,
                epsrel=1e-13,
                limit=400,
            )[0]
            for y in ys
        ]
    )
    np.testing.assert_allclose(tk.psi(ys), ref, rtol=1e-12)


_H, _DT = 0.125, 0.01
_CASES = [  # (r, a_in, a_out, u1, u2): self ring, neighbours, far, axis, edges, history
    (0.5 * _H, 0.0, _H, 0.0, _DT),
    (0.5 * _H, 0.0, _H, _DT, 2 * _DT),
    (1.5 * _H, _H, 2 * _H, 0.0, _DT),
    (19.5 * _H, 19 * _H, 20 * _H, 0.0, _DT),
    (39.5 * _H, 39 * _H, 40 * _H, 0.0, _DT),
    (39.5 * _H, 38 * _H, 39 * _H, 0.0, _DT),
    (40.5 * _H, 39 * _H, 40 * _H, 0.0, _DT),
    (0.5 * _H, 39 * _H, 40 * _H, 0.0, _DT),
    (39.5 * _H, 0.0, _H, 0.0, _DT),
    (9.5 * _H, 29 * _H, 30 * _H, _DT, 2 * _DT),
    (0.0, 0.0, 0.1, 0.0, 1e-3),
    (0.0, 0.2, 0.3, 0.0, 1e-3),
    (0.25, 0.25, 0.5, 0.0, 0.01),
    (0.5, 0.25, 0.5, 0.0, 0.01),
    (2.5 * _H, 2 * _H, 3 * _H, 2.99, 3.0),
    (0.49, 0.0, 0.5, 0.0, 1e-4),
    (1.2, 1.0, 1.5, 0.3, 2.5),
]


@pytest.mark.parametrize("kind", ["disp", "temp"])
def test_thermal_coefficients_match_brute_force(kind):
    fn = tk.disp_coefficient if kind == "disp" else tk.temp_coefficient
    worst = 0.0
    for case in _CASES:
        ref = _thermal_brute(*case, kind)
        got = float(fn(*case))
        assert ref > 0
        worst = max(worst, abs(got - ref) / ref)
        assert abs(got - ref) <= 1e-8 * ref, (kind, case, got, ref)
    print(f"{kind}: worst relative error {worst:.1e}")


def test_ring_matrix_equals_pointwise_coefficients():
    r = (np.arange(6) + 0.5) * 0.3
    edges = np.arange(7) * 0.3
    for u1, u2 in ((0.0, 0.02), (0.02, 0.04)):
        c = tk.disp_ring_matrix(r, edges, u1, u2)
        d = tk.temp_ring_matrix(r, edges, u1, u2)
        np.testing.assert_allclose(
            c,
            tk.disp_coefficient(r[:, None], edges[None, :-1], edges[None, 1:], u1, u2),
            rtol=1e-12,
        )
        np.testing.assert_allclose(
            d,
            tk.temp_coefficient(r[:, None], edges[None, :-1], edges[None, 1:], u1, u2),
            rtol=1e-12,
        )


def test_h_function_is_integral_of_w_erfc():
    for W in (1e-3, 0.04, 0.06, 0.8, 3.0, 9.0):
        ref = integrate.quad(lambda w: w * special.erfc(w), 0, W, epsabs=0, epsrel=1e-13)[0]
        assert h_fun(np.array([W]))[0] == pytest.approx(ref, rel=1e-12)


def test_hankel_history_matches_spatial_coefficients():
    """Past-interval coefficients by the Hankel route (used for history sums) agree with
    the spatial route (itself checked against brute force above)."""
    dt = 0.01
    r = np.array([0.0, 0.0625, 2.4375, 4.9375, 5.0625])
    for a1, a2 in ((0.0, 0.125), (2.375, 2.5), (4.875, 5.0)):
        hist = HankelHistory(dt, 200, 7.5, temperature=True)
        hist.push(np.array([a1, a2]), np.array([1.0]))
        for lag in (1, 3, 150):
            hist.count = lag  # steps 2..lag carry zero pressure
            c_ref = tk.disp_coefficient(r, a1, a2, lag * dt, (lag + 1) * dt)
            t_ref = tk.temp_coefficient(r, a1, a2, lag * dt, (lag + 1) * dt) * 2 / (3 * np.pi**1.5)
            # relative 1e-8; values below 1e-12 of the largest one (Gaussian tails of the
            # temperature kernel, down to 1e-139) are checked absolutely against that scale
            np.testing.assert_allclose(
                hist.displacement(r), c_ref, rtol=1e-8, atol=1e-12 * np.abs(c_ref).max()
            )
            np.testing.assert_allclose(
                hist.temperature(r), t_ref, rtol=1e-8, atol=1e-12 * np.abs(t_ref).max()
            )


def test_current_interval_self_ring_early_time_is_8_pi_u():
    """∫_0^inf Phi = 2: deep inside a ring c(u) = 8 pi u - O(u^(3/2)) as u -> 0 (the
    algebraic tail Phi ~ x^(-3/2) of the heat from outside the ring is missing)."""
    us = np.array([1e-4, 1e-5, 1e-6])
    c = np.array([float(tk.disp_coefficient(1.0, 0.5, 1.5, 0.0, u)) for u in us])
    dev = 8 * np.pi * us - c
    assert np.all(dev > 0) and np.all(dev / (8 * np.pi * us) < 0.02)
    order = np.log(dev[1] / dev[2]) / np.log(us[1] / us[2])
    assert 1.45 < order < 1.55, order


@pytest.mark.slow
def test_self_ring_current_interval_by_triple_quadrature():
    """Fully brute force: scipy hyp1f1 integrated over (u, s, theta) by nested quad."""
    r, a1, a2, u2 = 0.1875, 0.125, 0.25, 0.01

    def at_u(u):
        def over_s(s):
            f = lambda th: special.hyp1f1(
                1.5, 2.0, -(r * r + s * s - 2 * r * s * np.cos(th)) / (4 * u)
            )
            return s * 2 * integrate.quad(f, 0, np.pi, epsabs=1e-15, epsrel=1e-11, limit=200)[0]

        return integrate.quad(over_s, a1, a2, points=[r], epsabs=0, epsrel=1e-11, limit=200)[0] / u

    ref = integrate.quad(
        lambda v: at_u(v * v) * 2 * v, 0, np.sqrt(u2), epsabs=0, epsrel=1e-10, limit=100
    )[0]
    assert float(tk.disp_coefficient(r, a1, a2, 0.0, u2)) == pytest.approx(ref, rel=1e-8)


def test_history_on_moving_grids_equals_sum_of_own_grid_coefficients():
    """Past pressures live on past grids: the Hankel history must equal the sum of the
    spatial coefficients of each step's own rings at the right lags."""
    rng = np.random.default_rng(3)
    dt, n = 0.02, 6
    radii = [2.0, 1.9, 1.8, 1.75]
    hist = HankelHistory(dt, 10, 3.0, temperature=True)
    stored = []
    for a in radii:
        edges = np.linspace(0.0, a, n + 1)
        p = rng.uniform(0.0, 0.2, n)
        hist.push(edges, p)
        stored.append((edges, p))
    r = (np.arange(n) + 0.5) * 1.7 / n  # midpoints of the next step's grid
    level = len(stored) + 1
    c_ref = np.zeros(n)
    t_ref = np.zeros(n)
    for j, (edges, p) in enumerate(stored, start=1):
        u1, u2 = (level - j) * dt, (level - j + 1) * dt
        c_ref += tk.disp_ring_matrix(r, edges, u1, u2) @ p
        t_ref += tk.temp_ring_matrix(r, edges, u1, u2) @ p * 2 / (3 * np.pi**1.5)
    np.testing.assert_allclose(hist.displacement(r), c_ref, rtol=1e-9)
    np.testing.assert_allclose(hist.temperature(r), t_ref, rtol=1e-9)


def test_uniform_disk_centre_temperature_is_carslaw_jaeger():
    """Carslaw & Jaeger (docs/verification.md): T(0,t) = (16/3) p sqrt(t) [1/sqrt(pi) - ierfc(a /
    (2 sqrt(t)))] for a uniform flux p on a disk of radius a (T in T0, lengths a_cr, t in
    a_cr^2/k), at four (a, t) pairs to 1e-12: the dossier's case bie-carslaw-jaeger."""
    res = bie_cases.run_carslaw_jaeger_kernel()
    assert len(res["quantities"]) == 4
    assert not failures(res), failures(res)
