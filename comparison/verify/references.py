"""Reference solutions of the verification cases: closed forms and published numbers.

Each reference is written from its source, independently of the code it checks (the FE
model and the integral equations share none of it):

* :func:`carslaw_jaeger_centre`: Carslaw & Jaeger, *Conduction of Heat in Solids*, 2nd ed.
  (1959), section 10.5: centre temperature of a uniform flux on a disk of an insulated
  half-space;
* :func:`hertz_pressure`: Hertz (1882), Johnson, *Contact Mechanics* (1985), ch. 4;
* :func:`kummer_bulge`: the thermoelastic surface displacement of the half-space under a
  surface heat flux, the Kummer-kernel formula of docs/formulation.md ("The surface
  fields"), converted to SI and evaluated by adaptive quadrature (``epsrel`` 1e-8);
* :data:`CELIK_TABLE1`: Celik et al. (2008), Table 1, first column;
* :data:`BETA_PAPER`: the source paper's rounded eigenvalue of the steady problem.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import integrate, interpolate, special

__all__ = [
    "BETA_FIVE_DIGITS",
    "BETA_PAPER",
    "CELIK_TABLE1",
    "carslaw_jaeger_centre",
    "carslaw_jaeger_centre_dimensionless",
    "hertz_pressure",
    "ierfc",
    "kummer_bulge",
]

#: the paper's rounded eigenvalue, written out (the cases do not read the code's)
BETA_PAPER = 1.566
#: the eigenvalue to five digits (docs/verification.md, "Anchors": 1.5660051 by two
#: independent discretisations)
BETA_FIVE_DIGITS = 1.5660


def ierfc(x):
    """First repeated integral of erfc: ``exp(-x^2)/sqrt(pi) - x erfc(x)``."""
    return np.exp(-(x**2)) / np.sqrt(np.pi) - x * special.erfc(x)


def carslaw_jaeger_centre(q: float, a: float, k: float, lam: float, t):
    """T(0, 0, t) [K] of a uniform flux ``q`` [W/m^2] on a disk of radius ``a`` [m] over an
    insulated half-space of diffusivity ``k`` [m^2/s] and conductivity ``lam`` [W/(m K)]:
    ``(2 q sqrt(k t) / lam) [1/sqrt(pi) - ierfc(a / (2 sqrt(k t)))]``, ``t`` in s."""
    x = a / (2.0 * np.sqrt(k * t))
    return 2.0 * q * np.sqrt(k * t) / lam * (1.0 / np.sqrt(np.pi) - ierfc(x))


def carslaw_jaeger_centre_dimensionless(p: float, a: float, t):
    """The same in the integral equations' units: ``(16/3) p sqrt(t) [1/sqrt(pi) -
    ierfc(a / (2 sqrt t))]`` (T in T0, ``a`` in a_cr, ``t`` in a_cr^2/k, ``p`` in P/a_cr^2)."""
    return 16.0 / 3.0 * p * np.sqrt(t) * (1.0 / np.sqrt(np.pi) - ierfc(a / (2.0 * np.sqrt(t))))


def hertz_pressure(r, a: float, plane_modulus: float, radius: float):
    """Hertz pressure [Pa] at ``r`` [m]: ``(2 E* / (pi R)) sqrt(a^2 - r^2)``, zero outside."""
    return 2.0 * plane_modulus / (np.pi * radius) * np.sqrt(np.clip(a**2 - r**2, 0, None))


# ----------------------------------------------------------------- the Kummer-kernel bulge
def _phi(x):
    """Phi(x) = M(3/2, 2, -x) = exp(-x/2) [I0(x/2) - I1(x/2)]."""
    return special.i0e(x / 2) - special.i1e(x / 2)


def _e_phi_quad(y: float) -> float:
    """int_y^inf Phi(x)/x dx by adaptive quadrature (Phi ~ x^(-3/2) at infinity)."""
    head = integrate.quad(lambda x: _phi(x) / x, y, max(y, 50.0), limit=200)[0] if y < 50 else 0.0
    tail = integrate.quad(lambda x: _phi(x) / x, max(y, 50.0), np.inf, limit=200)[0]
    return head + tail


_TABLE: interpolate.CubicSpline | None = None


def _e_phi(y: float) -> float:
    """int_y^inf Phi(x)/x dx: E_phi(y) + ln(y) is smooth in ln(y), so it is tabulated once
    (240 points) and splined; beyond the table by quadrature."""
    global _TABLE
    if y > 2e3:
        return _e_phi_quad(y)
    if _TABLE is None:
        lny = np.linspace(np.log(1e-8), np.log(2e3), 240)
        _TABLE = interpolate.CubicSpline(lny, [_e_phi_quad(np.exp(v)) + v for v in lny])
    v = np.log(max(y, 1e-8))
    return float(_TABLE(v)) - v


def _f_int(big_y: float) -> float:
    """int_0^Y E_phi = Y E_phi(Y) + int_0^Y Phi = Y E_phi(Y) + 2 (1 - e^(-Y/2) I0(Y/2))."""
    if big_y <= 0:
        return 0.0
    return big_y * _e_phi(big_y) + 2.0 * (1.0 - special.i0e(big_y / 2))


def kummer_bulge(r: float, t: float, q: float, a: float, diffusivity: float, distortivity: float):
    """Outward surface displacement [m] at ``r`` [m], time ``t`` [s], of the half-space under
    a uniform flux ``q`` [W/m^2] on a disk of radius ``a`` [m].

    ``u(r, t) = (delta / (4 pi)) int_0^t int_disk q Phi(rho^2 / (4 k (t - tau))) dA dtau /
    (t - tau)``: the time integral gives E_phi, the radial one (polar coordinates centred
    at ``r``) gives ``2 k t F(rho_max^2 / (4 k t))``, the angle is done by ``quad``.
    """
    s = 4.0 * diffusivity * t

    def integrand(psi):
        c, sn = math.cos(psi), math.sin(psi)
        disc = a**2 - r**2 * sn**2
        if disc <= 0:
            return 0.0
        rho2 = -r * c + math.sqrt(disc)
        rho1 = -r * c - math.sqrt(disc)
        if r <= a:
            return _f_int(rho2**2 / s)
        if rho2 <= 0:
            return 0.0
        return _f_int(rho2**2 / s) - _f_int(max(rho1, 0.0) ** 2 / s)

    pts = None if r <= a else [math.pi - math.asin(a / r), math.pi + math.asin(a / r)]
    val = integrate.quad(integrand, 0.0, 2 * math.pi, points=pts, limit=200, epsabs=0, epsrel=1e-8)[
        0
    ]
    return distortivity * q / (4 * math.pi) * 2 * diffusivity * t * val


#: Celik, Ghia, Roache, Freitas, Coleman, Raad, "Procedure for estimation and reporting of
#: uncertainty due to discretization in CFD applications", ASME J. Fluids Eng. 130, 078001
#: (2008), doi:10.1115/1.2960953, Table 1, first column: N cells, phi, and the published
#: results as (value, tolerance). The tolerance is half a unit of the last published digit;
#: GCI_fine21 2.17 %, GCI_fine32 4.11 % and the asymptotic ratio 1.015 carry the digits the
#: pyGCS package quotes from the same example (the ratio within one unit of its last digit).
CELIK_TABLE1 = {
    "N": (18000, 8000, 4500),
    "phi": (6.063, 5.972, 5.863),
    "area": 76.0,
    "published": {
        "GCI_fine21 [%]": (2.2, 0.05),
        "p": (1.53, 0.005),
        "phi_ext21": (6.1685, 0.00005),
        "e_a21 [%]": (1.5, 0.05),
        "e_ext21 [%]": (1.7, 0.05),
        "r21": (1.5, 5e-4),
        "r32": (1.333, 5e-4),
        "GCI_fine21 [%] (pyGCS)": (2.17, 0.005),
        "GCI_fine32 [%] (pyGCS)": (4.11, 0.005),
        "asymptotic ratio (pyGCS)": (1.015, 0.001),
    },
}
