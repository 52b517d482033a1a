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
from skfem import asm

from .forms import elasticity_blocks, thermal_load_blocks
from .mesh import Discretisation


def assemble(
    disc: Discretisation, lame: float, mu: float, alpha: float
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Stiffness K [N/m] and thermal-load operator Th [N/K] (K u = f + Th T).

    Assembled block by block on the scalar basis and interleaved into the vector basis's
    numbering (displacement dof ``2 i + a`` is component ``a`` at scalar dof ``i``); the
    result equals the vector forms ``forms.elasticity`` and ``forms.thermal_load``.  Of the
    two off-diagonal blocks only ``(0, 1)`` is assembled: ``(1, 0)`` is its transpose.
    """
    tb = disc.tbasis
    n = tb.N
    rows, cols, vals = [], [], []
    blocks = elasticity_blocks(lame, mu)
    for (a, b), form in blocks.items():
        blk = asm(form, tb).tocoo()
        rows.append(2 * blk.row + a)
        cols.append(2 * blk.col + b)
        vals.append(blk.data)
        if a != b:  # the (b, a) block is this one transposed: the stiffness is symmetric
            rows.append(2 * blk.col + b)
            cols.append(2 * blk.row + a)
            vals.append(blk.data)
    K = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * n, 2 * n)
    )
    rows, cols, vals = [], [], []
    for a, form in thermal_load_blocks(lame, mu, alpha).items():
        blk = asm(form, tb).tocoo()
        rows.append(2 * blk.row + a)
        cols.append(blk.col)
        vals.append(blk.data)
    Th = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(2 * n, n)
    )
    return K.tocsr(), Th.tocsr()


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
