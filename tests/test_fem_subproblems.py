"""Heat-only and thermoelastic-distortion sub-problems against closed forms
(docs/verification.md)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, interpolate, special

import fem_reference as fr
from fem_reference.prescribed import prescribed_flux

MAT = {
    "E": 210e9,
    "nu": 0.3,
    "alpha": 12e-6,
    "conductivity": 50.0,
    "diffusivity": 1.4e-5,
    "friction": 0.3,
    "speed": 0.1,
    "load": 2.0e5,
    "radius": 1.0,
}
FLUX = 1.0e6  # W/m^2


def carslaw_jaeger_centre(q, a, k, lam, t):
    """T(0,0,t) of a uniform flux q on a disk of radius a over an insulated half-space."""
    x = a / (2.0 * np.sqrt(k * t))
    ierfc = np.exp(-(x**2)) / np.sqrt(np.pi) - x * special.erfc(x)
    return 2.0 * q * np.sqrt(k * t) / lam * (1.0 / np.sqrt(np.pi) - ierfc)


def _phi(x):
    """Phi(x) = M(3/2, 2, -x) = exp(-x/2) [I0(x/2) - I1(x/2)]."""
    return special.i0e(x / 2) - special.i1e(x / 2)


def _E_phi_quad(y):
    """int_y^inf Phi(x)/x dx by adaptive quadrature (Phi ~ x^(-3/2) at infinity)."""
    head = integrate.quad(lambda x: _phi(x) / x, y, max(y, 50.0), limit=200)[0] if y < 50 else 0.0
    tail = integrate.quad(lambda x: _phi(x) / x, max(y, 50.0), np.inf, limit=200)[0]
    return head + tail


# E_phi(y) + ln(y) is smooth in ln(y): tabulate once, interpolate with a cubic spline
_LNY = np.linspace(np.log(1e-8), np.log(2e3), 240)
_TAB = interpolate.CubicSpline(_LNY, [_E_phi_quad(np.exp(v)) + v for v in _LNY])


def _E_phi(y):
    """int_y^inf Phi(x)/x dx (tabulated; exact quadrature beyond the table)."""
    if y > 2e3:
        return _E_phi_quad(y)
    v = np.log(max(y, 1e-8))
    return float(_TAB(v)) - v


def _F(Y):
    """int_0^Y E_phi(y) dy = Y E_phi(Y) + int_0^Y Phi = Y E_phi(Y) + 2 (1 - e^{-Y/2} I0(Y/2))."""
    if Y <= 0:
        return 0.0
    return Y * _E_phi(Y) + 2.0 * (1.0 - special.i0e(Y / 2))


def kummer_bulge(r, t, q, a, prm):
    """Outward surface displacement of the half-space under the flux (Kummer kernel).

    u_out(r, t) = (delta / (4 pi)) int_0^t int_disk q Phi(rho^2 / (4 k (t - tau))) dA dtau/(t - tau)
    (docs/formulation.md, converted to SI): the time integral gives E_phi, the radial one (polar
    coordinates centred at r) gives 2 k t F(rho_max^2 / (4 k t)), the angle is done by quad.
    """
    k, delta = prm.diffusivity, prm.distortivity
    s = 4.0 * k * t

    def integrand(psi):
        c, sn = np.cos(psi), np.sin(psi)
        disc = a**2 - r**2 * sn**2
        if disc <= 0:
            return 0.0
        rho2 = -r * c + np.sqrt(disc)
        rho1 = -r * c - np.sqrt(disc)
        if r <= a:
            return _F(rho2**2 / s)
        if rho2 <= 0:
            return 0.0
        return _F(rho2**2 / s) - _F(max(rho1, 0.0) ** 2 / s)

    pts = None if r <= a else [np.pi - np.arcsin(a / r), np.pi + np.arcsin(a / r)]
    val = integrate.quad(integrand, 0.0, 2 * np.pi, points=pts, limit=200, epsabs=0, epsrel=1e-8)[0]
    return delta * q / (4 * np.pi) * 2 * k * t * val


@pytest.fixture(scope="module")
def flux_run():
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    t_end = a**2 / prm.diffusivity  # diffusion length = disk radius at the end
    res = prescribed_flux(
        prm, FLUX, a, t_end, dt=t_end / 100, level=1, radii=[0.0], times=[t_end / 4, t_end]
    )
    return prm, a, t_end, res


def test_centre_temperature_matches_carslaw_jaeger(flux_run):
    prm, a, t_end, res = flux_run
    t, T = res["t"], res["temperature"][0.0]
    m = t >= 0.05 * t_end
    exact = carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t[m])
    err = np.abs(T[m] / exact - 1)
    assert err.max() < 0.01, f"max relative error {err.max():.3%} at t = {t[m][err.argmax()]:.4g} s"


def test_centre_temperature_converges_in_time():
    """BDF2 against Carslaw-Jaeger: halving dt reduces the error (order in a window)."""
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    t_end = 0.25 * a**2 / prm.diffusivity
    errs = []
    for n in (5, 10, 20):
        res = prescribed_flux(prm, FLUX, a, t_end, dt=t_end / n, level=1, radii=[0.0])
        exact = carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t_end)
        errs.append(abs(res["temperature"][0.0][-1] / exact - 1))
    order = np.log2(errs[1] / errs[2])
    assert errs[2] < errs[0], errs
    # BDF2 (one Euler start step) on a sqrt(t) solution plus a fixed mesh error; measured
    # errors 3.3e-3, 5.9e-4, 1.6e-4 (orders 2.5, 1.85)
    assert 1.3 < order < 2.6, f"errors {errs}, order {order:.2f}"


def test_surface_distortion_matches_kummer_integral(flux_run):
    prm, a, _, res = flux_run
    for t, (r, uz) in res["surface"].items():
        err = _bulge_error(r, uz, t, a, prm)
        assert err < 0.02, f"t = {t:.4g} s: max error {err:.3%} of the peak bulge"


def _bulge_error(r, uz, t, a, prm, r_far_factor=3.0):
    """Max |FE - Kummer| of the bulge relative to r_far, over 0 <= r <= 2a, / peak."""
    r_far = r_far_factor * a
    xs = np.linspace(0.0, 2.0 * a, 9)
    fe = -(np.interp(xs, r, uz) - np.interp(r_far, r, uz))  # u_z is positive into the body
    ref = np.array([kummer_bulge(x, t, FLUX, a, prm) for x in xs]) - kummer_bulge(
        r_far, t, FLUX, a, prm
    )
    return np.abs(fe - ref).max() / np.abs(ref).max()


@pytest.mark.slow
def test_surface_distortion_converges_under_refinement():
    """Levels 0, 1, 2: measured errors 2.0e-3, 8.9e-4, 2.2e-4 of the peak (orders 1.1, 2.0)."""
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    t_end = a**2 / prm.diffusivity
    errs = []
    for level in (0, 1, 2):
        res = prescribed_flux(
            prm, FLUX, a, t_end, dt=t_end / 100, level=level, radii=[], times=[t_end]
        )
        r, uz = res["surface"][t_end]
        errs.append(_bulge_error(r, uz, t_end, a, prm))
    order = np.log2(errs[1] / errs[2])
    assert errs[2] < errs[1] < errs[0], errs
    assert 1.0 < order < 3.0, f"errors {errs}, order {order:.2f}"


@pytest.mark.parametrize("start_steps, bound", [(0, None), (3, 0.005)])
def test_centre_temperature_at_the_first_steps(start_steps, bound):
    """The flux is switched on at t = 0 and T(0, t) grows like sqrt(t): the first output
    steps must already match Carslaw-Jaeger (the harness compares every FE level).

    Measured (level 1, dt = 0.02 a_cr^2/k, steps 1..6): sub-stepped start (default,
    heat.step_plan) +0.15%, +0.02%, +0.01%, +0.16%, +0.21%, +0.20%; one backward-Euler start
    step (start_steps = 0) -11.7%, -2.6%, -0.9%, ...  The second case documents the old start
    and checks that the test can fail.
    """
    prm = fr.Parameters(**MAT)
    a = prm.hertz_radius
    dt = 0.02 * prm.time_scale
    res = prescribed_flux(
        prm, FLUX, a, 6 * dt, dt=dt, level=1, radii=[0.0], start_steps=start_steps
    )
    t, T = res["t"][1:], res["temperature"][0.0][1:]
    np.testing.assert_allclose(t, dt * np.arange(1, 7), rtol=1e-12)  # outputs only
    err = T / carslaw_jaeger_centre(FLUX, a, prm.diffusivity, prm.conductivity, t) - 1
    if bound is None:
        assert err[0] < -0.10, f"plain start: first-step error {err[0]:.3%}"
    else:
        assert np.abs(err).max() < bound, (
            f"errors at the first steps {np.array2string(100 * err, precision=3)} %"
        )
