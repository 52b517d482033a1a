"""Hertz-shape approximate model (bie_solver.hertz_model; the package exports its solver
as ``bie_solver.hertz_shape``)."""

import math

import numpy as np
import pytest
from scipy import integrate
from scipy.optimize import brentq

import bie_solver
from bie_solver import hertz_kernels as hk
from bie_solver import hertz_model as hs
from bie_solver.errors import InputError
from comparison.verify import bie_cases
from comparison.verify.case import failures

BETA = 1.566  # the paper's rounded eigenvalue, written out: the tests do not read the code's


def test_initial_slope_is_minus_8_over_3beta():
    """Early on w = 1 up to exp(-a^2/(4t)): a(t) = a0 - 8 t / (3 beta) (erratum 5); the
    discrete slope within 5e-7 at dt = 0.001, the error second order (ratio 3.5-4.5 to
    dt = 0.002), -0.425 in the paper's unit 4 k t/a_cr^2: the dossier's case
    hertz-shape-slope (comparison.verify)."""
    res = bie_cases.run_hertz_shape_slope()
    print(f"\n-8/(3 beta) = {-8 / (3 * BETA):.6f}: {res['quantities']}")
    assert not failures(res), failures(res)


def test_steady_formula_tends_to_beta_over_2():
    """1/a^3 - 2/(beta a^2) = 1/a0^3: a_inf -> beta/2 = 0.783 like a0^-3, from below
    (case hertz-shape-limit)."""
    res = bie_cases.run_hertz_shape_limit()
    print(f"\nbeta/2 - a_inf(a0): {dict(zip(res['series']['a0'], res['series']['gap']))}")
    assert all(g > 0 for g in res["series"]["gap"])
    assert round(hs.steady_radius_hertz_shape(100.0), 3) == 0.783
    assert not failures(res), failures(res)


def test_transient_reaches_the_quasi_steady_radius():
    """Late times: a(T) equals the radius of a constant history up to T, and -> beta/2.

    For a constant radius A the history integral is A^-4 T (1 - exp(-A^2/(4T))) exactly;
    the memory of the early transient fades like T^-2 or faster.
    """
    a0, t_end = 10.0, 80.0
    res = bie_solver.hertz_shape(a0, t_end, dt=0.08)

    def quasi(T):
        return brentq(
            lambda A: A**-3 - a0**-3 - 8 / BETA * A**-4 * T * -math.expm1(-A * A / (4 * T)), 0.3, a0
        )

    a_inf = hs.steady_radius_hertz_shape(a0)
    print(
        f"\na(80) = {res.a[-1]:.7f}, quasi-steady {quasi(t_end):.7f}, a_inf {a_inf:.7f}, "
        f"beta/2 = {BETA / 2}"
    )
    assert abs(res.a[-1] - quasi(t_end)) < 2e-5
    i40 = int(np.argmin(np.abs(res.t - 40.0)))
    gap40, gap80 = res.a[i40] - a_inf, res.a[-1] - a_inf
    assert 0 < gap80 < gap40 and 1.8 < gap40 / gap80 < 2.2  # ~1/(4 beta t) deficit
    assert abs(res.a[-1] - BETA / 2) < 2e-3
    assert np.all(np.diff(res.a) < 0)  # monotone shrinkage


@pytest.mark.parametrize("quantity", ["a", "delta0", "T0"])
def test_second_order_in_dt(quantity):
    """a0 = 5, values at t = 1, 2, 3 over dt = 0.02, 0.01, 0.005: order in (1.8, 2.2).

    (The Delta0 error changes sign near t = 3, so its order is read at t = 1 and 2 only.)
    """
    runs = [
        bie_solver.hertz_shape(5.0, 3.0, dt=dt, temperature_radii=(0.0,))
        for dt in (0.02, 0.01, 0.005)
    ]
    times = (1.0, 2.0) if quantity == "delta0" else (1.0, 2.0, 3.0)

    def pick(r):
        series = {"a": r.a, "delta0": r.delta0, "T0": r.temperature[0.0]}[quantity]
        return np.array([series[np.argmin(np.abs(r.t - x))] for x in times])

    v = np.array([pick(r) for r in runs])
    d = np.abs(np.diff(v, axis=0))
    order = np.log2(d[-2] / d[-1])
    print(f"\n{quantity}: successive differences {d[-1]}, observed orders {order.round(3)}")
    assert np.all((1.8 < order) & (order < 2.2)), order


def test_history_rules_on_a_prescribed_radius_history():
    """theta_center / temperature_center for a(tau) = 2 - 0.6 tau against adaptive quadrature
    of the defining integrals: exact for a constant radius, second order otherwise."""
    T = 2.0
    a = lambda x: 2.0 - 0.6 * x
    nu = lambda lam: 1 - lam * math.sqrt(math.pi) * math.erf(1 / (2 * lam)) if lam > 0 else 1.0
    th_ref = (
        12
        * integrate.quad(
            lambda x: a(x) ** -2 * nu(math.sqrt(T - x) / a(x)), 0, T, epsabs=1e-13, limit=200
        )[0]
    )
    t_ref = (
        4
        / math.pi**1.5
        * integrate.quad(
            lambda x: a(x) ** -2 * float(hk._j_kernel(np.array([math.sqrt(T - x) / a(x)]))[0]),
            0,
            T,
            weight="alg",
            wvar=(0, -0.5),
        )[0]
    )
    err_th, err_t = [], []
    for n in (50, 100, 200):
        t = np.linspace(0.0, T, n + 1)
        err_th.append(abs(hs.theta_center(t, a(t))[-1] - th_ref))
        err_t.append(abs(hs.temperature_center(t, a(t))[-1] - t_ref))
    o_th, o_t = math.log2(err_th[-2] / err_th[-1]), math.log2(err_t[-2] / err_t[-1])
    print(f"\nTheta errors {err_th} (order {o_th:.2f}); T errors {err_t} (order {o_t:.2f})")
    assert err_th[-1] < 1e-4 and 1.8 < o_th < 2.3
    assert err_t[-1] < 2e-4 and 1.8 < o_t < 2.3
    # constant radius: both rules reproduce the closed forms
    t = np.linspace(0.0, T, 11)
    assert hs.theta_center(t, np.full(11, 0.9))[-1] == pytest.approx(
        float(hs.theta_center_constant(0.9, T)), rel=1e-13
    )
    assert hs.temperature_center(t, np.full(11, 0.9))[-1] == pytest.approx(
        float(hs.temperature_center_constant(0.9, T)[0]), rel=1e-13
    )


def test_closed_forms_against_quadrature():
    """Psi, chi and the w-integral identities against adaptive quadrature."""
    A = 0.83
    for U in (0.01, 0.3, 5.0):
        w = integrate.quad(
            lambda u: 1 - (1 + A * A / (4 * u)) * math.exp(-A * A / (4 * u)), 0, U, limit=200
        )[0]
        assert float(hk._omega(np.array(A), np.array(U))) == pytest.approx(w, rel=1e-10)
        nu = integrate.quad(
            lambda u: 1 - math.sqrt(math.pi * u) / A * math.erf(A / (2 * math.sqrt(u))),
            0,
            U,
            limit=400,
            epsabs=1e-13,
        )[0]
        assert float(hs.theta_center_constant(A, U)) == pytest.approx(12 / A**2 * nu, rel=1e-10)
    # chi(lam) = ∫ S(k) erf(lam k) dk by direct k-quadrature; S ~ -cos k / k^2, so cutting at
    # K = 100 pi (sin K = 0) leaves a tail O(K^-3)
    S = lambda k: (math.sin(k) - k * math.cos(k)) / k**3 if k > 1e-3 else 1 / 3 - k * k / 30
    for lam in (0.1, 0.3, 1.0, 3.0):
        num = integrate.quad(
            lambda k, lam=lam: S(k) * math.erf(lam * k), 0, 100 * math.pi, limit=4000
        )[0]
        assert float(hs.chi_center(lam)[0]) == pytest.approx(num, abs=1e-7)
    assert float(hs.chi_center(np.inf)[0]) == pytest.approx(math.pi / 4, rel=1e-15)
    # two branches of chi meet smoothly at lam = 1
    eps, dchi = 1e-6, 2 / math.sqrt(math.pi) * float(hk._j_kernel(np.array([1.0]))[0])
    assert abs(hs.chi_center(1.0 - eps)[0] - hs.chi_center(1.0)[0] + eps * dchi) < 1e-11


def test_early_time_delta0_and_temperature():
    """t << a0^2: a is linear and the exact kernels reduce to elementary integrals.

    With a(tau) = a0 - s tau (s = 8/(3 beta)) and exp(-a^2/(4t)) negligible:
    Theta(0) = 12 ∫ a^-2 - 12 sqrt(pi) ∫ a^-3 sqrt(t - tau), T(0) = (4/pi^1.5) ∫ a^-2 J /
    sqrt(t - tau) with J(x) = 1 - 2 x F(1/(2x)); leading terms 8 pi t p(0) and
    (16 / (3 sqrt(pi))) p(0) sqrt(t).
    """
    a0, t_end = 5.0, 0.05
    res = bie_solver.hertz_shape(a0, t_end, dt=0.00125, temperature_radii=(0.0,))
    s = 8 / (3 * BETA)
    a = lambda tau: a0 - s * tau
    theta = (
        12 * integrate.quad(lambda x: a(x) ** -2, 0, t_end)[0]
        - 12
        * math.sqrt(math.pi)
        * integrate.quad(lambda x: a(x) ** -3, 0, t_end, weight="alg", wvar=(0, 0.5))[0]
    )
    delta_ref = a0 / a(t_end) - 2 * a0 / (3 * BETA) * theta
    t_ref = (
        4
        / math.pi**1.5
        * integrate.quad(
            lambda x: a(x) ** -2 * float(hk._j_kernel(np.array([math.sqrt(t_end - x) / a(x)]))[0]),
            0,
            t_end,
            weight="alg",
            wvar=(0, -0.5),
        )[0]
    )
    p0 = 3 / (2 * math.pi * a0**2)
    print(
        f"\nDelta0 {res.delta0[-1]:.10f} vs {delta_ref:.10f}; T(0) {res.temperature[0.0][-1]:.8f}"
        f" vs {t_ref:.8f} (leading term "
        f"{16 / (3 * math.sqrt(math.pi)) * p0 * math.sqrt(t_end):.8f})"
    )
    assert res.delta0[-1] == pytest.approx(delta_ref, abs=1e-7)
    assert res.temperature[0.0][-1] == pytest.approx(t_ref, rel=1e-6)
    assert t_ref == pytest.approx(16 / (3 * math.sqrt(math.pi)) * p0 * math.sqrt(t_end), rel=0.05)
    # expansion: (1 - Delta0)/t = 16/(3 beta a0) + O(t) - (8/(beta a0)) (2 sqrt(pi)/3) sqrt(t)/a0
    g = s * t_end / a0
    expansion = (
        -(s / a0) * (1 + g)
        + 8 / (BETA * a0) * (1 + g)
        - 8 / (BETA * a0) * 2 * math.sqrt(math.pi) / 3 * math.sqrt(t_end) / a0
    )
    assert (1 - delta_ref) / t_end == pytest.approx(expansion, rel=5e-3)
    assert 16 / (3 * BETA * a0) == pytest.approx(-(s / a0) + 8 / (BETA * a0), rel=1e-14)


def test_steady_temperature_is_one_over_a():
    """Long times: T(0) approaches the steady 1/a of a Hertzian flux (slowly, ~ t^-1/2)."""
    res = bie_solver.hertz_shape(2.0, 60.0, dt=0.1, temperature_radii=(0.0,))
    tc = res.temperature[0.0]
    gap = 1 / res.a - tc
    i30 = int(np.argmin(np.abs(res.t - 30.0)))
    assert np.all(np.diff(tc[1:]) > 0)
    assert 0 < gap[-1] < gap[i30]
    assert gap[-1] < 0.15


def test_result_contract():
    res = bie_solver.hertz_shape(5.0, 1.0, pressure_times=(0.0, 0.5), temperature_radii=(0.0,))
    assert res.method == "hertz_shape" and res.a0 == 5.0
    n = res.stats["steps"]
    assert len(res.t) == len(res.a) == len(res.b) == len(res.delta0) == n + 1
    assert res.t[0] == 0 and res.t[-1] == 1.0 and res.stats["dt"] == pytest.approx(0.005)
    assert np.all(res.b == 0) and res.delta0[0] == 1.0 and res.temperature[0.0][0] == 0.0
    assert res.stats["wall_s"] > 0 and res.stats["radius_iterations_max"] >= 1
    for tp, (r, p) in res.pressure.items():
        j = int(np.argmin(np.abs(res.t - tp)))
        assert r[-1] == pytest.approx(res.a[j]) and p[-1] == 0.0
        v = np.sqrt(1 - (r / r[-1]) ** 2)
        assert 2 * np.pi * np.trapezoid(p * r, r) == pytest.approx(1.0, abs=2e-3)
        assert p[0] == pytest.approx(3 / (2 * np.pi * r[-1] ** 2)) and np.all(v >= 0)
    js = res.to_json()
    assert js["solver"] == "bie:hertz_shape" and len(js["T_center"]) == n + 1
    assert bie_solver.hertz_shape(5.0, 1.0).temperature == {}


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"a0": 0.0, "t_end": 1.0}, "a0"),
        ({"a0": -1.0, "t_end": 1.0}, "a0"),
        ({"a0": float("nan"), "t_end": 1.0}, "a0"),
        ({"a0": 5.0, "t_end": 0.0}, "t_end"),
        ({"a0": 5.0, "t_end": 1.0, "dt": -0.1}, "dt"),
        ({"a0": 5.0, "t_end": 1.0, "dt": "x"}, "dt"),
        ({"a0": 5.0, "t_end": 1.0, "pressure_times": (2.0,)}, "pressure_times"),
        ({"a0": 5.0, "t_end": 1.0, "temperature_radii": (0.5,)}, "temperature_radii"),
    ],
)
def test_invalid_input_names_the_field(kw, field):
    with pytest.raises(InputError, match=field):
        bie_solver.hertz_shape(**kw)


def test_small_a0_temperature_is_step_independent():
    """a0 = 0.1 (time scale a^2 ~ 0.01 < a few steps): the constant-radius split keeps T(0)
    and Delta0 accurate even when dt is not small against a^2."""
    runs = [
        bie_solver.hertz_shape(0.1, 1.0, dt=dt, temperature_radii=(0.0,)) for dt in (0.005, 0.001)
    ]
    assert abs(runs[0].temperature[0.0][-1] - runs[1].temperature[0.0][-1]) < 1e-6
    assert abs(runs[0].delta0[-1] - runs[1].delta0[-1]) < 2e-5
    assert abs(runs[0].a[-1] - runs[1].a[-1]) < 1e-9
    # near steady: T(0) below 1/a and close to it
    assert 0.95 < runs[1].temperature[0.0][-1] * runs[1].a[-1] < 1.0
