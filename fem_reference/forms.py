"""Weak forms of axisymmetric heat conduction and thermoelasticity (weight 2 pi r).

Coordinates: ``x[0] = r``, ``x[1] = z``.  Vector fields: ``u[0] = u_r``, ``u[1] = u_z``.
Material constants enter through closures, as in scikit-fem's ``models``.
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


def elasticity_blocks(lame: float, mu: float) -> dict[tuple[int, int], BilinearForm]:
    """Three of the four scalar blocks of :func:`elasticity` on a scalar basis: ``(a, b)``
    couples test component ``a`` with trial component ``b`` (0: r, 1: z); the fourth,
    ``(1, 0)``, is the transpose of ``(0, 1)`` (``zr(u, v) = rz(v, u)``).

    A vector basis function has one non-zero component, so the vector form evaluated on
    all pairs spends most of its work on zeros; the blocks give the same matrix for about
    a fifth of the assembly time (``elasticity.assemble`` interleaves them).
    """
    c = lame + 2.0 * mu

    @BilinearForm
    def rr(u, v, w):
        r = w.x[0]
        du, dv = grad(u), grad(v)
        return (
            c * (du[0] * dv[0] + u * v / r**2) + lame * (du[0] * v + u * dv[0]) / r
        ) * 2.0 * np.pi * r + mu * du[1] * dv[1] * 2.0 * np.pi * r

    @BilinearForm
    def zz(u, v, w):
        du, dv = grad(u), grad(v)
        return (c * du[1] * dv[1] + mu * du[0] * dv[0]) * 2.0 * np.pi * w.x[0]

    @BilinearForm
    def rz(u, v, w):  # test r, trial z
        r = w.x[0]
        du, dv = grad(u), grad(v)
        return (lame * du[1] * (dv[0] + v / r) + mu * du[0] * dv[1]) * 2.0 * np.pi * r

    return {(0, 0): rr, (1, 1): zz, (0, 1): rz}


def thermal_load_blocks(lame: float, mu: float, alpha: float) -> dict[int, BilinearForm]:
    """The two scalar blocks of :func:`thermal_load`: test component ``a`` (0: r, 1: z)."""
    c = (3.0 * lame + 2.0 * mu) * alpha

    @BilinearForm
    def tr(T, v, w):
        return c * T * (grad(v)[0] + v / w.x[0]) * 2.0 * np.pi * w.x[0]

    @BilinearForm
    def tz(T, v, w):
        return c * T * grad(v)[1] * 2.0 * np.pi * w.x[0]

    return {0: tr, 1: tz}
