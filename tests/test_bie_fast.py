"""Tests of the fast integral-equation scheme (``method="fast"``, issue 2).

Every test compares against something computed independently (adaptive quadrature of a
defining integral, the Hertz closed form, a refinement ladder) and can fail.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import integrate
from scipy import special as sp

import bie_solver
from bie_solver import fast_disk as fd
from bie_solver import fast_steps as fs
from bie_solver import hankel as hk
from bie_solver.errors import SolverError
from comparison.verify import bie_cases
from comparison.verify.case import failures

C_T = 1.0 / (4.0 * 1.566)


def _observed_order(h, q, n_fit=3):
    """Slope of log|q_{k+1} - q_k| against log h_k on the finest ``n_fit`` differences."""
    h = np.asarray(h, float)
    d = np.abs(np.diff(np.asarray(q, float)))
    x = np.log(h[:-1])[-n_fit:]
    y = np.log(d)[-n_fit:]
    return float(np.polyfit(x, y, 1)[0])


# ---------------------------------------------------------------- building blocks


@pytest.mark.parametrize("L", [0, 1, 3])
def test_lag_weights_match_adaptive_quadrature(L):
    dt = 0.03
    xi = np.array([1e-3, 0.4, 1.9, 2.2, 7.0, 25.0])
    C, B = hk.lag_weights(xi, dt, 4, "erfc")
    Ce, _ = hk.lag_weights(xi, dt, 4, "erf")
    for j, x in enumerate(xi):
        ker = lambda v: math.erfc(x * math.sqrt(v))
        kt = lambda v: x * math.exp(-x * x * v) / math.sqrt(math.pi * v)
        for kern, tab in ((ker, C), (kt, Ce)):
            right = integrate.quad(
                lambda v: kern(v) * ((L + 1) * dt - v) / dt,
                L * dt,
                (L + 1) * dt,
                epsabs=0,
                epsrel=1e-12,
                limit=200,
            )[0]
            left = (
                0.0
                if L == 0
                else integrate.quad(
                    lambda v: kern(v) * (v - (L - 1) * dt) / dt,
                    (L - 1) * dt,
                    L * dt,
                    epsabs=0,
                    epsrel=1e-12,
                    limit=200,
                )[0]
            )
            ref = right + left
            assert tab[L, j] == pytest.approx(ref, rel=1e-9, abs=1e-14 * dt), (L, x)


def _L(r, s):
    """Ring kernel (2 s/(r+s)) K(m), with K through ellipkm1(1 - m) (accurate near s = r)."""
    return 2 * s / (r + s) * sp.ellipkm1(((r - s) / (r + s)) ** 2)


@pytest.mark.parametrize("k", [0, 1, 3, 6])
def test_disk_basis_closed_forms_match_quadrature(k):
    """Boussinesq inside/outside and the Hankel transform of P_2k(w)/w on the unit disk."""
    M = k + 1
    for r in (0.15, 0.6, 0.97):  # inside: s = sin(th), phi ds = P_2k(cos th) dth
        f = lambda th: sp.eval_legendre(2 * k, math.cos(th)) * _L(r, math.sin(th))
        th = math.asin(r)  # log singularity: integrate each side separately
        v = (
            sum(
                integrate.quad(f, lo, hi, limit=400, epsabs=1e-14, epsrel=1e-13)[0]
                for lo, hi in ((0, th), (th, math.pi / 2))
            )
            / math.pi
        )
        w = math.sqrt(1 - r * r)
        assert fd.elastic_inside(M, np.array([w]))[0, k] == pytest.approx(v, abs=1e-9)
    for rho in (1.02, 1.7):
        f = lambda th: sp.eval_legendre(2 * k, math.cos(th)) * _L(rho, math.sin(th))
        v = integrate.quad(f, 0, math.pi / 2, limit=400, epsabs=1e-13)[0] / math.pi
        assert fd.elastic_outside(M, np.array([rho]))[0, k] == pytest.approx(v, abs=1e-9)
    for x in (0.5, 4.0, 40.0):
        f = lambda th: (
            sp.eval_legendre(2 * k, math.cos(th)) * sp.j0(x * math.sin(th)) * math.sin(th)
        )
        v = integrate.quad(f, 0, math.pi / 2, limit=400, epsabs=1e-14)[0]
        assert fd.transform(M, np.array([x]))[0, k] == pytest.approx(v, abs=1e-12)


def test_spherical_bessel_recurrences_match_scipy():
    x = np.concatenate([np.linspace(1e-5, 60, 5000), np.linspace(60, 900, 500)])
    M = 20
    ref = np.stack([sp.spherical_jn(2 * k, x) for k in range(M)], 1)
    ref *= (-1.0) ** np.arange(M) * fd.p2k0(M)
    assert np.max(np.abs(fd.transform(M, x) - ref)) < 1e-14


def test_miller_recurrence_with_rescaling_matches_scipy():
    """80 functions: the downward recurrence passes 1e150 several times for x near 1
    (rescaled; the overflow test runs only when its bound says it may fire)."""
    M = 80
    x = np.concatenate([np.linspace(1.0, 3.0, 400), np.linspace(3.0, 2 * M + 4, 400)])
    ref = np.stack([sp.spherical_jn(2 * k, x) for k in range(M)], 1)
    got = fd._sph_even_small(M, x)
    assert np.all(np.isfinite(got))
    assert np.max(np.abs(got - ref)) < 1e-14


def test_j0_outer_is_j0_of_the_outer_product():
    r = np.linspace(0.0, 30.0, 37)
    xi = np.linspace(0.0, 120.0, 501)
    assert np.array_equal(hk.j0_outer(r, xi), sp.j0(np.outer(r, xi)))


def test_check_displacement_reuses_the_step_history_sum():
    """The history sum kept from the step's right-hand side is the one a fresh
    ``hk.history`` on the whole near grid gives, also after an earlier level is rewritten
    (kept sum dropped).  The near grid's parts hold their own lag tables, equal to the
    whole grid's to round-off (the products of the table differ in the last bit at the
    ends of the parts)."""
    hist = fs.History(3.0, 0.05, 12, 20.0, 20.0, 0.5, False)
    C, B = hk.lag_weights(hist.xi, 0.05, 12)
    cut = hk.cutoffs(C)
    rng = np.random.default_rng(3)
    P = rng.standard_normal((13, hist.xi.size)) / (1.0 + hist.xi)
    eye = np.eye(hist.xi.size)
    for m in range(13):
        hist.store(m, SimpleNamespace(Phi=eye, coef=P[m], a=3.0, phi_grid=hist.grid_id))
    r = np.linspace(0.0, 4.0, 9)

    def direct(n):
        H = hk.history(C, B, cut, P, n) + C[0] * P[n]
        return fs.THERM * (sp.j0(np.outer(r, hist.xi)) @ (hist.wq * hist.xi * H))

    n = 7
    w = hist.hist_disp_weights(n)
    np.testing.assert_allclose(
        w, fs.THERM * hist.wq * hist.xi * hk.history(C, B, cut, P, n), rtol=0, atol=1e-16
    )
    P[n] = rng.standard_normal(hist.xi.size)
    hist.store(n, SimpleNamespace(Phi=eye, coef=P[n], a=3.0, phi_grid=hist.grid_id))
    np.testing.assert_allclose(hist.displacement(r, n), direct(n), rtol=0, atol=1e-15)
    P[n - 2] = rng.standard_normal(hist.xi.size)
    hist.store(
        n - 2, SimpleNamespace(Phi=eye, coef=P[n - 2], a=3.0, phi_grid=hist.grid_id)
    )  # an earlier level
    np.testing.assert_allclose(hist.displacement(r, n), direct(n), rtol=0, atol=1e-15)


def test_condition_estimate_is_the_lapack_one_norm_estimate():
    from bie_solver.fast_log import condition_1norm

    rng = np.random.default_rng(5)
    for scale in (0.0, 4.0, 9.0):
        U, _ = np.linalg.qr(rng.standard_normal((60, 60)))
        V, _ = np.linalg.qr(rng.standard_normal((60, 60)))
        A = U @ np.diag(np.logspace(0, -scale, 60)) @ V
        exact = np.linalg.cond(A, 1)
        est = condition_1norm(A)
        # gecon estimates ||A^-1||_1 from below; in practice within a factor of a few
        assert exact / 10 <= est <= exact * (1 + 1e-8)
    assert condition_1norm(np.zeros((4, 4))) == math.inf
    assert condition_1norm(np.full((3, 3), np.nan)) == math.inf


# ---------------------------------------------------------------- isothermal limit


def test_isothermal_limit_is_hertz():
    """thermal=False at a0 = 4: a and Delta0 within 1e-3, p within 1% L2, a disk (the
    dossier's case bie-isothermal-hertz)."""
    res = bie_cases.run_isothermal_hertz()
    assert not failures(res), failures(res)


def _hertz_temperature(a0, r, t):
    """T(r, t) under the fixed Hertz pressure by adaptive quadrature of the defining
    integral (docs/formulation.md), ``u = t - tau = v^2`` removing the square-root singularity."""
    p0 = 3 / (2 * math.pi * a0**2)

    def inner(u):
        f = lambda s: (
            p0
            * math.sqrt(1 - (s / a0) ** 2)
            * s
            * 2
            * math.pi
            * math.exp(-((r - s) ** 2) / (4 * u))
            * sp.i0e(r * s / (2 * u))
        )
        return integrate.quad(f, 0, a0, limit=200, epsabs=0, epsrel=1e-12)[0]

    val = integrate.quad(
        lambda v: inner(v * v) * 2 / (v * v), 0, math.sqrt(t), limit=200, epsabs=0, epsrel=1e-10
    )[0]
    return 2 / (3 * math.pi**1.5) * val


def test_temperature_under_fixed_hertz_pressure_matches_quadrature():
    """thermal=False keeps p Hertzian and constant: the hat rule in time is then exact and
    T(r, t) tests the Hankel temperature path (near and far xi grids, lag weights)."""
    a0 = 2.0
    res = bie_solver.solve(
        a0=a0,
        t_end=1.0,
        method="fast",
        dt=0.1,
        rings=6,
        thermal=False,
        temperature_radii=(0.0, 1.0, 2.5),
    )
    assert sorted(res.temperature) == [0.0, 1.0, 2.5]
    for r in (0.0, 1.0, 2.5):
        for k in (1, 4, 10):
            ref = _hertz_temperature(a0, r, res.t[k])
            assert res.temperature[r][k] == pytest.approx(ref, rel=1e-4), (r, res.t[k])
    none = bie_solver.solve(a0=a0, t_end=0.2, method="fast", dt=0.1, rings=6)
    assert none.temperature == {} and none.pressure == {}


# ---------------------------------------------------------------- a0 = 5 transient


@pytest.fixture(scope="module")
def run5():
    return bie_solver.solve(
        a0=5.0,
        t_end=3.0,
        method="fast",
        dt=0.1,
        rings=10,
        pressure_times=(1.0,),
        temperature_radii=(0.0,),
    )


def test_equilibrium_and_complementarity_every_step(run5):
    st = run5.stats
    n = st["steps"] + 1
    assert len(st["per_step_equilibrium_error"]) == n
    # load by independent Gauss quadrature of the returned pressure representation
    assert max(st["per_step_equilibrium_error"]) <= 1e-12
    # p >= 0 inside (sampled on 200 points of each level)
    assert min(st["per_step_min_pressure"]) >= 0.0
    # gap >= 0 outside, to the accuracy of the contact equation itself: its residual
    # between collocation points (``gap = 0`` inside holds only to that level)
    gap = np.array(st["per_step_min_gap"])
    res = np.array(st["per_step_residual"])
    assert np.all(gap >= -res), (gap.min(), res.max())
    assert res.max() < 1e-5 * 3 / (8 * run5.a0)
    for key in (
        "wall_s",
        "steps",
        "rings",
        "unknowns",
        "solves",
        "radius_iterations",
        "radius_iterations_max",
    ):
        assert key in st
    assert st["radius_iterations_max"] <= 8
    assert 1 <= st["condition_max"] < 1e8


def test_radius_shrinks_monotonically_towards_steady(run5):
    a = run5.a
    assert np.all(np.diff(a) < 0)
    assert 1.0 < a[-1] < 1.25  # settles near a_inf(5) = 0.9927 later (docs/verification.md)
    T = run5.temperature[0.0]
    assert T[0] == 0 and np.all(np.diff(T) > 0) and T[-1] < 1.0


def test_a0_5_peak_off_axis_near_t1_centre_in_contact(run5):
    """docs/verification.md: a0 = 5, t ~ 1: peak near 0.6 a, p(0) about 12% below it, b = 0."""
    r, p = run5.pressure[1.0]
    a1 = run5.a[10]
    i = int(np.argmax(p))
    assert 0.45 < r[i] / a1 < 0.75
    assert 0.05 < 1 - p[0] / p[i] < 0.2
    assert np.all(run5.b == 0)


# ---------------------------------------------------------------- convergence


def test_convergence_in_dt_second_order():
    dts = [0.2, 0.1, 0.05, 0.025]
    q1, q2 = [], []
    for dt in dts:
        res = bie_solver.solve(a0=5.0, t_end=2.0, method="fast", dt=dt, rings=8)
        q1.append(res.a[int(round(1 / dt))])
        q2.append(res.a[-1])
    for q, name in ((q1, "a(1)"), (q2, "a(2)")):
        p = _observed_order(dts, q, n_fit=2)
        assert 1.6 < p < 3.2, f"observed dt-order of {name}: {p:.3f} ({q})"


def test_convergence_in_rings():
    Ms = [7, 10, 14, 20]
    q1, q2 = [], []
    for M in Ms:
        res = bie_solver.solve(a0=5.0, t_end=2.0, method="fast", dt=0.1, rings=M)
        q1.append(res.a[10])
        q2.append(res.a[20])
    for q, name in ((q1, "a(1)"), (q2, "a(2)")):
        p = -_observed_order(Ms, q, n_fit=2)
        assert 3.0 < p < 5.5, f"observed order in rings of {name}: {p:.3f} ({q})"


def test_against_gold_reference_a0_5():
    """The 1e-3 target (issue 2) at coarse settings, against the Richardson reference of
    benchmarks/bie_reference.py (tests/data/bie_reference_a0_5.json); measured 6.6e-4."""
    import json
    from pathlib import Path

    ref = json.loads((Path(__file__).parent / "data" / "bie_reference_a0_5.json").read_text())
    ta, aa = np.array(ref["t"]), np.array(ref["a"])
    assert np.max(np.array(ref["error_estimate"]) / aa) < 1e-4  # reference is converged
    res = bie_solver.solve(a0=5.0, t_end=3.0, method="fast", dt=0.05, rings=10)
    ia = np.rint(ta[::2] / 0.05).astype(int)
    err = np.abs(res.a[ia] - aa[::2]) / aa[::2]
    assert err.max() < 1e-3, err.max()


@pytest.mark.slow
def test_gold_reference_is_reproducible():
    """benchmarks/bie_reference.py recomputes the gold file (about a minute)."""
    import importlib.util
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location(
        "bie_reference", root / "benchmarks" / "bie_reference.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    new = mod.reference()
    old = json.loads((root / "tests" / "data" / "bie_reference_a0_5.json").read_text())
    assert np.max(np.abs(np.array(new["a"]) - np.array(old["a"]))) < 1e-9


# ---------------------------------------------------------------- annulus


def test_annulus_basis_elastic_matches_quadrature():
    from bie_solver import fast_annulus as fa

    a, b = 3.3, 0.05  # a hole that has just opened: graded towards b
    mp = fa.Map(a, b)
    Gf = lambda x: (1 - x * x) * (1 + 0.3 * x) + 0.2 * x**3
    Q = 32
    G = Gf(fa.cheb_nodes(Q))
    for y in (-0.999, -0.3, 0.5, 0.9999):
        r = float(mp.s(y))
        f = lambda th: Gf(math.cos(th)) * _L(r, float(mp.s(math.cos(th))))
        th = math.acos(y)
        ref = (
            sum(
                integrate.quad(f, lo, hi, limit=400, epsabs=1e-14, epsrel=1e-13)[0]
                for lo, hi in ((0, th), (th, math.pi))
            )
            / math.pi
        )
        assert (fa.elastic_inside(Q, a, b, np.array([r])) @ G)[0] == pytest.approx(ref, abs=1e-11)
    for r in (0.02, 3.4):
        f = lambda th: Gf(math.cos(th)) * _L(r, float(mp.s(math.cos(th))))
        ref = integrate.quad(f, 0, math.pi, limit=400, epsabs=1e-14)[0] / math.pi
        assert (fa.elastic_outside(Q, a, b, np.array([r])) @ G)[0] == pytest.approx(ref, abs=1e-11)


def test_annulus_basis_elastic_at_a_node_is_the_limit_of_its_neighbours():
    # a collocation radius equal to a quadrature node in floating point makes the split
    # log terms -inf - -inf, and one a few ulps off loses them; the operator must take
    # their finite limit, not a NaN or rounding noise
    from bie_solver import fast_annulus as fa

    a, b, Q = 3.3, 0.05, 33  # odd Q: x = 0 is a node
    s = fa.Map(a, b).s(fa.cheb_nodes(Q))
    for j in (0, Q // 2, Q - 1):
        r = float(s[j])
        near = fa.elastic_inside(Q, a, b, np.array([r * (1 + 1e-9), r * (1 - 1e-9)]))
        # the node itself and radii a few ulps off it, where y = inv(r) carries the error
        ulps = [r] + [r + k * np.spacing(r) for k in (-100, -3, -1, 1, 2, 3, 100)]
        with np.errstate(all="raise"):
            at = fa.elastic_inside(Q, a, b, np.array(ulps))
        assert np.all(np.isfinite(at))
        assert np.abs(at - near[0]).max() <= 1e-6 * np.abs(near).max(), j


def test_a0_10_centre_separates_into_an_annulus():
    """docs/verification.md: a0 = 10, the centre separates from ~3.7 to ~4.5, b up to ~0.64 near
    4."""
    res = bie_solver.solve(
        a0=10.0, t_end=5.0, method="fast", dt=0.1, rings=10, pressure_times=(4.0,)
    )
    on = res.b > 0
    t_on = res.t[on]
    assert on.sum() >= 5
    assert 3.3 <= t_on[0] <= 3.9 and 4.3 <= t_on[-1] <= 4.8
    assert np.all(res.b[(res.t < 3.3) | (res.t > 4.9)] == 0)
    k = int(np.argmax(res.b))
    assert 0.5 < res.b[k] < 0.8 and 3.8 <= res.t[k] <= 4.2
    assert np.all(res.b < res.a)
    st = res.stats
    assert st["annulus_steps"] == on.sum()
    assert [e[1] for e in st["events"]] == ["centre-opens", "centre-closes"]
    assert all(
        reg == ((b, a),) if b > 0 else reg == ((0.0, a),)
        for reg, a, b in zip(res.regions, res.a, res.b)
    )
    assert min(st["per_step_min_pressure"]) >= 0.0
    gap = np.array(st["per_step_min_gap"])  # hole and outside
    resid = np.array(st["per_step_residual"])
    assert np.all(gap >= -2 * resid), (gap.min(), resid.max())  # 2: sampled, not the max
    assert resid.max() < 1e-4 * 3 / (8 * 10.0)
    assert max(st["per_step_equilibrium_error"]) <= 1e-12
    r, p = res.pressure[4.0]
    assert np.all(p[r <= res.b[k]] == 0) and np.all(p >= 0) and p.max() > 0


# ---------------------------------------------------------------- early time


def test_early_time_thermal_term_is_8_pi_cT_t_p():
    """a0 = 10, t << 1: u_T = 8 pi c_T t p(r) (1 + O(sqrt t)) inside the contact."""
    a0 = 10.0
    errs = []
    for t_end in (4e-3, 1e-3):
        res = bie_solver.solve(
            a0=a0, t_end=t_end, method="fast", dt=t_end / 4, rings=8, pressure_times=(t_end,)
        )
        r, p = res.pressure[t_end]
        inner = r < 0.5 * a0
        # the thermal term recovered from the solution: elastic - rhs, on the inner region
        rr = r[inner]
        d0 = res.delta0[-1]
        a = res.a[-1]
        w = np.sqrt(1 - (rr / a) ** 2)
        # elastic displacement of the solution from the pressure profile
        M = 8
        Pw = fd.legendre_even(M, np.sqrt(1 - (r[1:-1] / a) ** 2))
        c = np.linalg.lstsq(Pw, p[1:-1] * np.sqrt(1 - (r[1:-1] / a) ** 2), rcond=None)[0]
        ue = a * fd.elastic_inside(M, w) @ c
        uT = ue - 3 / (8 * a0) * (d0 - rr**2 / (2 * a0**2))
        pred = 8 * math.pi * C_T * t_end * p[inner]
        errs.append(np.max(np.abs(uT - pred)) / np.max(np.abs(pred)))
    assert errs[0] < 0.05 and errs[1] < 0.025
    assert errs[1] < 0.7 * errs[0]  # the error shrinks like sqrt(t)


# ---------------------------------------------------------------- failures and inputs


class _Step:
    """A stand-in collocation step with a prescribed edge coefficient f(a)."""

    def __init__(self, f):
        self.f, self.solves = f, 0

    def solve(self, a, hist_w):
        return self.f(a), SimpleNamespace(a=a)


def test_edge_search_failures_are_solver_errors():
    with pytest.raises(SolverError, match="left"):  # root outside the grid
        fs.find_radius(_Step(lambda a: a - 100.0), None, 5.0, None, 7.5, 1e-10)
    with pytest.raises(SolverError, match="broke down"):  # no root at all
        fs.find_radius(_Step(lambda a: 1.0), None, 5.0, None, 7.5, 1e-10)
    with pytest.raises(SolverError):  # non-finite coefficient
        fs.find_radius(_Step(lambda a: float("nan")), None, 5.0, None, 7.5, 1e-10)
    lev, its, _ = fs.find_radius(_Step(lambda a: a**2 - 9.0), None, 5.0, None, 7.5, 1e-12)
    assert lev.a == pytest.approx(3.0, rel=1e-12) and its < 12


def test_a0_15_separated_ring_then_annulus():
    """Measured here (docs/verification.md): for a0 = 15 a ring separates inside the disk
    while the centre presses (t ~ 5.3): contact = disk + ring; the inner disk shrinks and
    vanishes (t ~ 6.7): an annulus.  Every level keeps p >= 0, gap >= 0 to the equation's
    residual in the separated ring and outside, and the load."""
    res = bie_solver.solve(
        a0=15.0, t_end=7.0, method="fast", dt=0.1, rings=12, pressure_times=(6.0,)
    )
    st = res.stats
    two = np.array([len(reg) == 2 and reg[0][0] == 0.0 for reg in res.regions])
    assert st["ring_steps"] == two.sum() >= 5
    assert 4.8 <= res.t[two][0] <= 5.8 and np.all(res.b[two] == 0)
    kinds = [e[1] for e in st["events"]]
    # the central disk vanishing also opens the centre (one rule with the FE)
    assert kinds[:3] == ["ring-separates", "centre-opens", "interval-vanishes"], st["events"]
    t_sep = st["events"][0][0]
    assert res.t[two][0] - 0.1 <= t_sep <= res.t[two][0]  # located inside its step
    assert st["annulus_steps"] >= 1 and res.b[-1] > 0 and res.t[two][-1] < 7.0
    assert min(st["per_step_min_pressure"]) >= 0.0
    gap, resid = np.array(st["per_step_min_gap"]), np.array(st["per_step_residual"])
    assert np.all(gap >= -2 * resid), (gap.min(), resid.max())
    assert max(st["per_step_equilibrium_error"]) <= 1e-12
    r, p = res.pressure[6.0]
    (_, a1), (b2, _) = res.regions[int(round(6.0 / 0.1))]
    assert np.all(p[(r > a1 + 1e-9) & (r < b2 - 1e-9)] == 0)
    assert p[0] > 0 and np.all(p >= 0)


def test_large_steps_stay_robust():
    """dt = 1: the radius falls by half in one step; prediction and secant are damped."""
    res = bie_solver.solve(a0=5.0, t_end=3.0, method="fast", dt=1.0, rings=8)
    assert np.all(np.diff(res.a) < 0) and 1.0 < res.a[-1] < 1.3


def test_unknown_option_is_input_error():
    with pytest.raises(bie_solver.InputError):
        bie_solver.solve(a0=5.0, t_end=0.1, method="fast", bogus=1)
