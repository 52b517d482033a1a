"""comparison.gci against Celik et al. (2008) and manufactured ladders with known answers."""

import math

import numpy as np
import pytest

from comparison.gci import GCIError, celik_gci, richardson
from comparison.order_fit import least_squares_order, loglog_slope
from comparison.verify.case import failures
from comparison.verify.published import celik_h, run_celik
from comparison.verify.references import CELIK_TABLE1

# Celik, Ghia, Roache, Freitas, Coleman, Raad (2008), ASME J. Fluids Eng. 130, 078001,
# Table 1, first column: a 2-D computation on N = 18000, 8000, 4500 cells
# (h = (A/N)^(1/2), so r21 = 1.5, r32 = 1.333), phi = 6.063, 5.972, 5.863; published
# p = 1.53, phi_ext21 = 6.1685, e_a21 = 1.5 %, e_ext21 = 1.7 %, GCI_fine21 = 2.2 %.
# (The same numbers are used by the pyGCS package's tests: GCI21 2.17 %, GCI32 4.11 %,
# asymptotic ratio 1.015.)  Tolerances are half a unit of the last published digit
# (comparison.verify.references.CELIK_TABLE1, the dossier's case gci-celik).
CELIK_PHI = CELIK_TABLE1["phi"]


def test_celik_table1_published_numbers():
    res = run_celik()
    print(res["quantities"])
    assert not failures(res), failures(res)
    assert len(res["quantities"]) == len(CELIK_TABLE1["published"]) + 1  # + the behaviour
    assert res["iterations"] > 1  # r21 != r32: the fixed point is actually iterated


def test_celik_input_order_does_not_matter():
    h = celik_h()
    ref = celik_gci(h, CELIK_PHI)
    perm = [1, 2, 0]
    res = celik_gci([h[i] for i in perm], [CELIK_PHI[i] for i in perm])
    assert res.p == pytest.approx(ref.p, rel=1e-12)
    assert res.phi_ext21 == pytest.approx(ref.phi_ext21, rel=1e-12)
    # h only enters through ratios: the domain size must not change anything
    res2 = celik_gci(celik_h(area=3.0), CELIK_PHI)
    assert res2.gci_fine21 == pytest.approx(ref.gci_fine21, rel=1e-10)


@pytest.mark.parametrize("p_true", [0.8, 1.0, 2.0, 3.3])
@pytest.mark.parametrize("hs", [(1.0, 1.5, 2.0), (0.1, 0.13, 0.31), (1.0, 2.0, 4.0)])
def test_manufactured_monotone_is_exact(p_true, hs):
    # phi_h = phi + C h^p: the Celik fixed point is exact for any ratios
    phi = [2.5 + 0.7 * h**p_true for h in hs]
    res = celik_gci(hs, phi)
    assert res.behaviour == "monotone"
    assert res.p == pytest.approx(p_true, rel=1e-8)
    assert res.phi_ext21 == pytest.approx(2.5, rel=1e-9)
    assert res.phi_ext32 == pytest.approx(2.5, rel=1e-9)
    assert res.e_ext21 == pytest.approx(0.7 * hs[0] ** p_true / 2.5, rel=1e-6)


def test_asymptotic_ratio_is_one_for_exact_power_law_with_small_error():
    hs = (0.001, 0.002, 0.004)
    res = celik_gci(hs, [1.0 + h**2 for h in hs])
    # GCI32 / (r^p GCI21) = (phi1 / phi2) -> 1 as the error vanishes
    assert res.asymptotic_ratio == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("hs", [(1.0, 1.3, 2.1), (1.0, 2.0, 4.0), (0.2, 0.5, 0.6)])
def test_manufactured_oscillatory_order(hs):
    # phi_k = phi + C (-1)^k h_k^p: eps32/eps21 = -r21^p (r32^p + 1)/(r21^p + 1), which is
    # exactly Celik's q(p) with s = -1, so the iteration must return p_true.
    p_true = 2.0
    phi = [2.0 + 0.5 * (-1) ** k * h**p_true for k, h in enumerate(hs)]
    res = celik_gci(hs, phi)
    print(res)
    assert res.s == -1.0 and res.behaviour == "oscillatory"
    assert res.p == pytest.approx(p_true, rel=1e-8)
    rp = res.r21**res.p
    assert res.gci_fine21 == pytest.approx(1.25 * res.e_a21 / (rp - 1), rel=1e-12)


def test_divergent_and_unchanged_are_flagged():
    res = celik_gci([1, 2, 4], [1.0, 1.5, 1.6])  # differences grow under refinement
    assert res.behaviour == "divergent"
    res = celik_gci([1, 2, 4], [1.0, 1.0, 1.3])
    assert res.behaviour == "unchanged" and math.isnan(res.p) and res.gci_fine21 == 0.0


@pytest.mark.parametrize(
    "bad",
    [
        ([1, 2], [1, 2]),
        ([1, 1, 2], [1, 2, 3]),
        ([1, 2, -3], [1, 2, 3]),
        ([1, 2, 3], [1, np.nan, 2]),
    ],
)
def test_bad_input_raises(bad):
    with pytest.raises(GCIError):
        celik_gci(*bad)


def test_richardson_removes_leading_term():
    h = 0.1
    f = lambda hh: 3.0 + 2.0 * hh**2  # noqa: E731
    assert richardson(f(h), f(2 * h), 2.0, 2.0) == pytest.approx(3.0, rel=1e-14)


def test_least_squares_recovers_power_law():
    h = 0.02 * 2.0 ** np.arange(5)
    res = least_squares_order(h, 1.0 - 0.3 * h**1.7)
    assert res.p == pytest.approx(1.7, rel=1e-6)
    assert res.phi_ext == pytest.approx(1.0, rel=1e-10)
    assert res.C == pytest.approx(-0.3, rel=1e-5)
    assert res.n == 5 and res.rms < 1e-10


def test_least_squares_on_finest_levels_approaches_leading_order():
    # a higher-order term pollutes the coarse levels; fitting the finest ones recovers 2
    h = 0.4 / 2.0 ** np.arange(7)
    phi = 1.0 + h**2 + 3.0 * h**3
    fine4 = least_squares_order(h, phi, n=4)
    all7 = least_squares_order(h, phi)
    print(fine4.p, all7.p)
    assert fine4.h == sorted(h)[:4]
    assert 2.0 < fine4.p < 2.15
    assert abs(fine4.p - 2.0) < abs(all7.p - 2.0)
    assert fine4.rms > 0  # over-determined: the cubic term shows in the residual


def test_least_squares_with_three_levels_matches_celik_for_constant_ratio():
    h = [0.1, 0.2, 0.4]
    phi = [5.0 + 0.2 * x**1.3 + 0.05 * x**2 for x in h]
    ls = least_squares_order(h, phi)
    ce = celik_gci(h, phi)
    assert ls.p == pytest.approx(ce.p, rel=1e-6)
    assert ls.phi_ext == pytest.approx(ce.phi_ext21, rel=1e-9)


def test_loglog_slope():
    x = np.array([10.0, 100.0, 1000.0])
    m, b = loglog_slope(x, 3.0 * x**1.25)
    assert m == pytest.approx(1.25, rel=1e-12) and math.exp(b) == pytest.approx(3.0)
    with pytest.raises(GCIError):
        loglog_slope([1, 2], [0.0, 1.0])
