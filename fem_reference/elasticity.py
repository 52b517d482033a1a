"""Quasi-static axisymmetric thermoelasticity: assembly and stress recovery.

Biquadratic displacement, thermal strain ``alpha T`` in the three normal components,
``u_r = 0`` on the axis; the far boundaries ``r = r_out`` and ``z = z_out`` are clamped
(``u_r = u_z = 0``).  Clamping only shifts the surface displacement near the contact by a
nearly uniform amount, which the unknown approach absorbs; the residual truncation error is
checked by the Hertz test on a doubled domain.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .assembly import Features, features, integral, scatter
from .mesh import Discretisation


def assemble(
    disc: Discretisation, lame: float, mu: float, alpha: float, f: Features | None = None
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness K [N/m] and thermal-load operator Th [N/K] (K u = f + Th T).

    The weak forms ``forms.elasticity`` and ``forms.thermal_load`` (``sigma(u) : eps(v)
    2 pi r`` and ``(3 lambda + 2 mu) alpha T tr(eps(v)) 2 pi r``), written block by block
    on the scalar basis (test component, trial component; 0: r, 1: z) and contracted over
    the quadrature points (``fem_reference.assembly``: one contraction per block instead
    of skfem's 81 form calls).  Displacement dof ``2 i + a`` is component ``a`` at scalar
    dof ``i``.  The ``(1, 0)`` block is the ``(0, 1)`` one transposed: K is symmetric.
    ``f``: the scalar basis's :class:`~.assembly.Features`, when the caller has them
    (``Model`` shares one set with ``heat.assemble``); built here otherwise.
    """
    f = features(disc.tbasis) if f is None else f
    R, H, Z, P = f.d_r, f.over_r, f.d_z, f.value
    c = lame + 2.0 * mu
    # eps = (du_r/dr, u_r/r, du_z/dz, (du_r/dz + du_z/dr)/2); hoop strain u_r / r
    rz = integral([R + H, Z], [lame * Z, mu * R], f.weight)
    blocks = {
        (0, 0): integral([R, H, Z], [c * R + lame * H, c * H + lame * R, mu * Z], f.weight),
        (1, 1): integral([Z, R], [c * Z, mu * R], f.weight),
        (0, 1): rz,
        (1, 0): rz.swapaxes(1, 2),
    }
    n = disc.tbasis.N
    K = scatter(blocks, f.dofs, n, stride=(2, 2))
    ct = (3.0 * lame + 2.0 * mu) * alpha
    thermal = {
        (0, 0): integral([R + H], [ct * P], f.weight),
        (1, 0): integral([Z], [ct * P], f.weight),
    }
    Th = scatter(thermal, f.dofs, n, stride=(2, 1))
    return K, Th


def vertex_fields(
    disc: Discretisation, u: np.ndarray, T: np.ndarray, lame: float, mu: float, alpha: float
) -> dict[str, np.ndarray]:
    """Nodal fields on the mesh vertices: T [K], u_r, u_z [m], stresses [Pa].

    Stresses are evaluated at the quadrature points and L2-projected onto the biquadratic
    scalar space, then sampled at the vertices (the hoop strain ``u_r / r`` is finite at the
    quadrature points, which never lie on the axis).
    """
    tb, ub = disc.tbasis, disc.ubasis
    uf = ub.interpolate(u)
    Tf = tb.interpolate(T)
    g = uf.grad
    r = np.asarray(tb.global_coordinates()[0])
    err, ett, ezz = g[0, 0], np.asarray(uf[0]) / r, g[1, 1]
    erz = 0.5 * (g[0, 1] + g[1, 0])
    tr = err + ett + ezz
    th = (3.0 * lame + 2.0 * mu) * alpha * np.asarray(Tf)
    comps = {
        "sigma_rr": lame * tr + 2.0 * mu * err - th,
        "sigma_theta": lame * tr + 2.0 * mu * ett - th,
        "sigma_zz": lame * tr + 2.0 * mu * ezz - th,
        "sigma_rz": 2.0 * mu * erz,
    }
    vert = tb.nodal_dofs[0]
    out = {"T": T[vert].copy(), "u_r": u[2 * vert].copy(), "u_z": u[2 * vert + 1].copy()}
    for name, q in comps.items():
        out[name] = tb.project(q)[vert]
    s = out
    out["von_mises"] = np.sqrt(
        0.5
        * (
            (s["sigma_rr"] - s["sigma_theta"]) ** 2
            + (s["sigma_theta"] - s["sigma_zz"]) ** 2
            + (s["sigma_zz"] - s["sigma_rr"]) ** 2
        )
        + 3.0 * s["sigma_rz"] ** 2
    )
    return out
