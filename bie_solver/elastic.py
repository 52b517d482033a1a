"""Closed-form Boussinesq influence coefficients of uniformly loaded rings.

A unit pressure on the annulus ``a_in < |s| < a_out`` of the surface of an elastic
half-space gives the dimensionless surface displacement (docs/errata.md, erratum 1)

    u(r) = (1 / (2 pi)) ∫∫_{a_in<|s|<a_out} dA / rho = (1 / pi) [F0(r, a_out) - F0(r, a_in)]

with the disk potential (erratum 2; ``E``, ``K`` take the modulus ``k``)

    F0(r, a) = 2 a E(r / a)                                   r <= a,
    F0(r, a) = 2 r [E(a / r) - (1 - a^2 / r^2) K(a / r)]      r >  a.

scipy's ``ellipk`` / ``ellipe`` take the parameter ``m = k^2``.  At ``r = a`` both branches
equal ``2 a`` (``E(1) = 1``; the ``K`` term is multiplied by zero), so the first branch is
used there to avoid ``0 * inf``.  ``F0(r, 0) = 0`` and ``F0(0, a) = pi a``.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipe, ellipk

__all__ = ["disk_potential", "ring_displacement"]


def disk_potential(r, a) -> np.ndarray:
    """``F0(r, a) = ∫_0^a L(r, s) ds = (1/2) ∫∫_{|s|<a} dA / rho``: surface potential of a uniform
    unit disk load.

    Parameters
    ----------
    r : array_like
        Field radius (>= 0), units ``a_cr``.
    a : array_like
        Disk radius (>= 0), units ``a_cr``; broadcasts with ``r``.

    Returns
    -------
    ndarray
        ``F0`` in units ``a_cr`` (``F0(0, a) = pi a``, ``F0(r, 0) = 0``).
    """
    r, a = np.broadcast_arrays(np.asarray(r, dtype=float), np.asarray(a, dtype=float))
    out = np.zeros(r.shape)
    inside = (r <= a) & (a > 0)
    outside = r > a
    ri, ai = r[inside], a[inside]
    out[inside] = 2.0 * ai * ellipe((ri / ai) ** 2)
    ro, ao = r[outside], a[outside]
    m = (ao / ro) ** 2
    out[outside] = 2.0 * ro * (ellipe(m) - (1.0 - m) * ellipk(m))
    return out


def ring_displacement(r, a_in, a_out) -> np.ndarray:
    """Dimensionless elastic surface displacement at ``r`` of unit pressure on a ring.

    ``(1/(2 pi)) ∫∫_{a_in<|s|<a_out} dA / rho = (1/pi) [F0(r, a_out) - F0(r, a_in)]``;
    exact (closed form) at every ``r >= 0`` including the ring edges and the axis.

    Parameters
    ----------
    r : array_like
        Field radius (>= 0), units ``a_cr``.
    a_in, a_out : array_like
        Inner and outer ring radius (``0 <= a_in <= a_out``), units ``a_cr``.
        All three arguments broadcast against each other.

    Returns
    -------
    ndarray
        Displacement per unit pressure in the dimensionless scaling of docs/formulation.md
        (lengths ``a_cr``; the first term of the contact equation is ``sum_i p_i u_i``).
    """
    return (disk_potential(r, a_out) - disk_potential(r, a_in)) / np.pi
