"""Steady state: critical eigenvalue, steady radius and pressure (bie_solver.steady)."""

import itertools
import math

import numpy as np
import pytest
from scipy import integrate
from scipy.special import ellipkm1, eval_legendre, roots_legendre

import bie_solver
from bie_solver import steady
from bie_solver.errors import InputError
from comparison.verify import bie_cases
from comparison.verify.case import failures


def _psi(k, s):
    v = np.sqrt(1.0 - s * s)
    return eval_legendre(2 * k, v) / v


@pytest.mark.parametrize("k", [0, 1, 2, 5])
@pytest.mark.parametrize("r", [0.0, 0.37, 0.93])
def test_closed_form_kernels_match_brute_force(k, r):
    """E[psi_k] and Lg[psi_k] against adaptive quadrature of the ring (elliptic) forms."""
    v_r = math.sqrt(1.0 - r * r)

    # substitution s = sqrt(1 - u^2): psi_k s ds = -P_2k(u) du removes the 1/v edge
    def ring_e(u):
        s = math.sqrt(1.0 - u * u)
        # ∫ dtheta / rho = 4 K(m) / (r + s), m = 4 r s / (r + s)^2; 1 - m without cancellation
        return eval_legendre(2 * k, u) * 4.0 / (r + s) * ellipkm1(((r - s) / (r + s)) ** 2)

    pts = [v_r] if 0.0 < v_r < 1.0 else None
    if r > 0:
        e_num = sum(
            integrate.quad(ring_e, lo, hi, limit=400, epsabs=1e-12, epsrel=1e-12)[0]
            for lo, hi in ((0.0, v_r), (v_r, 1.0))
        )
    else:  # ring kernel 2 pi / s: integrable 1/sqrt(1 - u) end point, taken as a weight
        e_num = (
            2
            * math.pi
            * integrate.quad(
                lambda u: eval_legendre(2 * k, u) / math.sqrt(1 + u),
                0.0,
                1.0,
                weight="alg",
                wvar=(0.0, -0.5),
            )[0]
        )
    l_num = (
        math.pi
        * integrate.quad(
            lambda u: eval_legendre(2 * k, u) * math.log(1.0 - min(u, v_r) ** 2),
            0.0,
            1.0,
            points=pts,
            limit=400,
            epsabs=1e-13,
        )[0]
        if r > 0
        else 2
        * math.pi
        * integrate.quad(lambda s: _psi(k, s) * s * math.log(s), 0.0, 1.0, limit=400, epsabs=1e-13)[
            0
        ]
    )
    e_cf = float(steady.boussinesq_psi(k, r))
    l_cf = float(steady.log_potential_psi(k, r))
    assert e_cf == pytest.approx(e_num, rel=1e-9, abs=1e-11)
    assert l_cf == pytest.approx(l_num, rel=1e-9, abs=1e-11)


def test_log_block_is_symmetric():
    """<psi_j, Lg psi_k> is symmetric (the log kernel is): a check of the tested block."""
    _, b, _, _ = steady._tables(12)
    assert np.abs(b - b.T).max() < 1e-13 * np.abs(b).max()


def test_critical_eigenvalue_converges_to_five_digits():
    """Refine N = 8..128: observed algebraic order ~4, converged beta = 1.5660 (5 digits),
    the package's value within 1e-7, p(0) = 1.908 (docs/verification.md, "Anchors"; Hertz:
    1.5): the dossier's case bie-eigenvalue (comparison.verify)."""
    res = bie_cases.run_critical_eigenvalue()
    s = res["series"]
    print(f"\nLambda_1 by level {dict(zip(s['levels'], np.round(s['lambda'], 10)))}")
    print(f"successive differences {s['diffs']}, observed orders {np.round(s['orders'], 2)}")
    print(f"Richardson Lambda_1 = {s['richardson']:.10f}, beta = {s['beta']:.8f}")
    assert f"{s['beta']:.5g}" == "1.566"  # 1.5660 to 5 significant digits
    assert not failures(res), failures(res)


def test_collocation_gives_the_same_eigenvalue():
    """An independent discretisation (collocation) converges to the same Lambda_1."""
    lam_g = steady.critical_eigenpair(128).lam
    lam_c = steady.eigenvalue_collocation(128)
    print(f"\nGalerkin {lam_g:.10f}  collocation {lam_c:.10f}")
    assert abs(lam_g - lam_c) < 1e-8


def test_eigenfunction_solves_the_homogeneous_equation():
    """Residual of E[p] + Lambda Lg[p] - C at points between the test nodes is small."""
    ep = steady.critical_eigenpair(96)
    r = np.linspace(0.0, 0.999, 57)
    res = sum(
        c * (steady.boussinesq_psi(k, r) + ep.lam * steady.log_potential_psi(k, r))
        for k, c in enumerate(ep.coefficients)
    )
    assert np.ptp(res) < 1e-8 * np.abs(res).max()


@pytest.mark.parametrize("a0, expected", [(5.0, 0.9927), (10.0, 0.9991), (3.0, 0.9684)])
def test_steady_radius_anchors(a0, expected):
    a = bie_solver.steady_radius(a0)
    a_coarse = steady.steady_radius(a0, n=32)
    print(f"\na0={a0}: a_inf = {a:.8f} (n=32: {a_coarse:.8f})")
    assert round(a, 4) == expected
    assert abs(a - a_coarse) < 1e-6


def test_steady_radius_limit_is_rounded_over_computed_beta():
    """a0 -> inf: a_inf -> 1.566 / beta_computed (slightly below 1, since 1.566 < beta)."""
    lim = steady.steady_radius(math.inf)
    ratio = steady.BETA_ROUNDED / bie_solver.critical_eigenvalue()
    big = steady.steady_radius(1e3)
    print(f"\na_inf(inf) = {lim:.10f}, 1.566/beta = {ratio:.10f}, a_inf(1e3) = {big:.10f}")
    assert abs(lim - ratio) < 1e-10
    assert 0 < lim - big < 1e-7
    # with the computed beta the limit is a_cr exactly
    assert abs(steady.steady_radius(math.inf, beta=bie_solver.critical_eigenvalue()) - 1) < 1e-10


def test_steady_radius_is_monotone_and_below_hertz():
    a0s = [0.05, 0.3, 1.0, 2.0, 4.0, 8.0]
    a = [steady.steady_radius(x) for x in a0s]
    assert all(x < y for x, y in itertools.pairwise(a))
    assert all(ai < x for ai, x in zip(a, a0s))
    # weak heating: the relative shrinkage 1 - a_inf/a0 vanishes linearly with a0
    shrink = [(1 - steady.steady_radius(x) / x) / x for x in (0.005, 0.01)]
    assert shrink[0] > 0 and abs(shrink[1] / shrink[0] - 1) < 0.05


def test_steady_pressure_is_physical():
    r, p = steady.steady_pressure(5.0)
    a = steady.steady_radius(5.0)
    assert r[-1] == pytest.approx(a) and p[-1] == 0.0
    assert p.min() >= 0.0
    # load 2 pi ∫ p r dr = 1, integrated exactly in v = sqrt(1 - (r/a)^2) by Gauss-Legendre
    x, w = roots_legendre(80)
    v = 0.5 * (x + 1)
    _, c = steady._steady(5.0, steady.DEFAULT_N, steady.BETA_ROUNDED)
    load = 2 * np.pi * np.sum(0.5 * w * steady._unit_pressure(c, np.sqrt(1 - v * v)) * v)
    assert abs(load - 1.0) < 1e-12
    # square-root edge: p / sqrt(a - r) tends to a finite positive limit
    edge = p[-6:-1] / np.sqrt(a - r[-6:-1])
    assert edge.min() > 0 and np.ptp(edge) < 0.05 * edge.max()
    # heating concentrates the pressure: centre above the Hertz value for the same radius,
    # below the a0 -> inf limit 1.908 P/(pi a^2)
    assert 1.5 < p[0] * np.pi * a * a < 1.908
    r_inf, p_inf = steady.steady_pressure(math.inf)
    assert p_inf[0] * np.pi * r_inf[-1] ** 2 == pytest.approx(
        steady.critical_eigenpair().p_center, rel=1e-6
    )


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), "x", None])
def test_invalid_a0_names_the_field(bad):
    with pytest.raises(InputError, match="a0"):
        bie_solver.steady_radius(bad)
    with pytest.raises(InputError, match="a0"):
        steady.steady_pressure(bad)


def test_invalid_resolution():
    with pytest.raises(InputError, match="n must"):
        bie_solver.critical_eigenvalue(n=1)
