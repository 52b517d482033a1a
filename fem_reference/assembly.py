"""The model's bilinear forms assembled by contraction over the quadrature points.

The weak forms of ``fem_reference.forms`` (axisymmetric heat conduction and
thermoelasticity, weight ``2 pi r``) are written here once more, on the values of the
biquadratic scalar basis at the quadrature points: each term is an integral
``int A_a B_b w`` of two per-function arrays (value, ``d/dr``, ``d/dz`` or value ``/ r``),
contracted for all elements and all 9 x 9 function pairs in one batched product.

Why not ``skfem.asm``: it evaluates a form once per pair of basis functions (81 calls
for Q2), each on every element and quadrature point, so the arithmetic of a form with
many terms is repeated 81 times.  At a0 = 20, level 2 (tensor mesh, 31 680 elements, 25
points each) the stiffness and thermal-load operator took 4.8-5.6 s and the heat
matrices 1.2-1.4 s that way, against 2.4-2.8 s and 0.5-0.6 s here, with the same
matrices to 3e-16 of their largest entry (the same quadrature and basis values, summed in
another order; see docs/fem-mesh.md, "Assembly by contraction").  What is left is memory
traffic: each per-function array holds 7 million values there.
``tests/test_fem_speed_invariants.py`` checks the result against ``skfem.asm`` of the
vector forms.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from skfem import Basis


class Features(NamedTuple):
    """Per-function arrays of a scalar basis at the quadrature points, shape
    ``(n_elements, n_points, n_functions)``, and the weight ``2 pi r dx`` [m^3]
    ``(n_elements, n_points)``.  The functions are the last axis, so that the element
    matrices of a block are one batched product over contiguous memory (4x faster than
    contracting a functions-first layout, which makes ``einsum`` copy it transposed)."""

    value: np.ndarray
    d_r: np.ndarray  # [1/m]
    d_z: np.ndarray  # [1/m]
    over_r: np.ndarray  # value / r [1/m]; the quadrature points never lie on the axis
    weight: np.ndarray
    dofs: np.ndarray  # (n_functions, n_elements) global dofs


def features(basis: Basis) -> Features:
    """The :class:`Features` of ``basis`` (its own quadrature)."""
    nb = len(basis.basis)
    value = np.stack([np.asarray(basis.basis[i][0]) for i in range(nb)], axis=-1)
    grad = np.stack([np.asarray(basis.basis[i][0].grad) for i in range(nb)], axis=-1)
    r = np.asarray(basis.global_coordinates())[0]
    return Features(
        value=value,
        d_r=np.ascontiguousarray(grad[0]),
        d_z=np.ascontiguousarray(grad[1]),
        over_r=value / r[:, :, None],
        weight=2.0 * np.pi * r * basis.dx,
        dofs=basis.element_dofs,
    )


def integral(test: Sequence[np.ndarray], trial: Sequence[np.ndarray], weight: np.ndarray):
    """Element matrices ``sum_f int test_f[a] trial_f[b] weight`` as (elements, a, b).

    A weak form is written as the pairs ``(test_f, trial_f)`` of its terms, each a
    :class:`Features` array or a linear combination of them; the sum over the terms and
    the quadrature points is one batched product.
    """
    t = np.concatenate([x * weight[:, :, None] for x in test], axis=1)
    return np.einsum("eka,ekb->eab", t, np.concatenate(trial, axis=1), optimize=True)


def scatter(
    blocks: dict[tuple[int, int], np.ndarray],
    dofs: np.ndarray,
    n: int,
    stride: tuple[int, int] = (1, 1),
) -> sp.csr_matrix:
    """Sum element matrices on one scalar basis into a ``(stride[0] n, stride[1] n)`` sparse
    matrix.

    Parameters
    ----------
    blocks : dict
        ``(i, j) -> (elements, a, b)``: the block of test component ``i`` and trial
        component ``j``.
    dofs : ndarray of int (functions, elements)
        Scalar dofs of the element's functions (:attr:`Features.dofs`), test and trial.
    n : int
        Number of scalar dofs.
    stride : tuple of int
        Components per scalar dof of the test and trial spaces: global dof
        ``stride * dof + component`` (the interleaved vector numbering).
    """
    rr, cc, vv = [], [], []
    for (i, j), blk in blocks.items():
        ne, na, nb = blk.shape
        rr.append(np.broadcast_to(stride[0] * dofs.T[:, :, None] + i, (ne, na, nb)).ravel())
        cc.append(np.broadcast_to(stride[1] * dofs.T[:, None, :] + j, (ne, na, nb)).ravel())
        vv.append(blk.ravel())
    data = np.concatenate(vv)
    shape = (stride[0] * n, stride[1] * n)
    return sp.csr_matrix((data, (np.concatenate(rr), np.concatenate(cc))), shape=shape)
