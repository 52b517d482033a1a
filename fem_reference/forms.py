"""Weak forms of axisymmetric heat conduction and thermoelasticity (weight 2 pi r).

Coordinates: ``x[0] = r``, ``x[1] = z``.  Vector fields: ``u[0] = u_r``, ``u[1] = u_z``.
Material constants enter through closures, as in scikit-fem's ``models``.

These are the definitions.  The model assembles the same forms by one contraction over
the quadrature points per block (``fem_reference.assembly``, ``elasticity.assemble``,
``heat.assemble``), which is several times faster than ``skfem.asm`` on Q2;
``tests/test_fem_speed_invariants.py`` checks the two against each other.
"""

from __future__ import annotations

import numpy as np
from skfem import BilinearForm
from skfem.helpers import dot, grad


def _strain(u, r):
    """Axisymmetric engineering strain components (rr, tt, zz, rz) with hoop = u_r / r."""
    g = grad(u)
    return g[0, 0], u[0] / r, g[1, 1], 0.5 * (g[0, 1] + g[1, 0])


def heat_capacity(conductivity: float, diffusivity: float) -> BilinearForm:
    """rho c T v 2 pi r, with rho c = lambda / k [J/(m^3 K)]."""
    rho_c = conductivity / diffusivity

    @BilinearForm
    def form(u, v, w):
        return rho_c * u * v * 2.0 * np.pi * w.x[0]

    return form


def heat_conduction(conductivity: float) -> BilinearForm:
    """lambda grad T . grad v 2 pi r."""

    @BilinearForm
    def form(u, v, w):
        return conductivity * dot(grad(u), grad(v)) * 2.0 * np.pi * w.x[0]

    return form


def elasticity(lame: float, mu: float) -> BilinearForm:
    """sigma(u) : eps(v) 2 pi r for isotropic axisymmetric elasticity."""

    @BilinearForm
    def form(u, v, w):
        r = w.x[0]
        eu, ev = _strain(u, r), _strain(v, r)
        tr_u = eu[0] + eu[1] + eu[2]
        tr_v = ev[0] + ev[1] + ev[2]
        return (
            (
                lame * tr_u * tr_v
                + 2.0 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2] + 2.0 * eu[3] * ev[3])
            )
            * 2.0
            * np.pi
            * r
        )

    return form


def thermal_load(lame: float, mu: float, alpha: float) -> BilinearForm:
    """(3 lambda + 2 mu) alpha T tr(eps(v)) 2 pi r: trial T (scalar), test v (vector).

    Assembled as ``asm(form, tbasis, ubasis)`` it maps nodal temperatures [K] to the
    equivalent nodal forces [N] of the thermal strain ``alpha T`` in all normal components.
    """
    c = (3.0 * lame + 2.0 * mu) * alpha

    @BilinearForm
    def form(T, v, w):
        r = w.x[0]
        ev = _strain(v, r)
        return c * T * (ev[0] + ev[1] + ev[2]) * 2.0 * np.pi * r

    return form
