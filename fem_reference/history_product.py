"""The per-step history product ``V_c^T (M h)``, with the terms below round-off left out.

The product reads the dense ``n x N_T`` response ``V_c^T`` once per step: at a0 = 20,
level 2, that is 895 x 128k values, as much time as all the sparse solves of the run
together.  Most of its terms are far below round-off.  The implicit heat steps spread the
temperature over the whole mesh, but its far field is many orders of magnitude below the
heated zone's.  The columns are therefore held in order of the distance of their dof from
the contact band.  Each step keeps the shortest prefix whose dropped tail is bounded, for
every row, by ``TAIL`` times the sum of the bounds of all terms:

    |sum_{j dropped} V_ij x_j|  <=  sum_{j dropped} m_j |x_j|  <=  TAIL sum_j m_j |x_j|,

with ``m_j = max_i |V_ij|``.  The bound's right-hand side exceeds every row's
``sum_j |V_ij x_j|``, which bounds the round-off of the full sum (about ``1e-16`` times it
per term added).  Measured at a0 = 5, level 2 (t <= 3): 39% to 50% of the columns kept,
and the result within 1e-14 of the full product (relative to its largest entry).
"""

from __future__ import annotations

import numpy as np

#: dropped tail over the bound of the whole sum (see the module docstring)
TAIL = 1e-16


def distance_order(doflocs: np.ndarray, band: float) -> np.ndarray:
    """Temperature dofs sorted by their distance to the band ``z = 0, 0 <= r <= band``.

    Parameters
    ----------
    doflocs : (2, N_T) ndarray
        Dof locations ``(r, z)`` [m].
    band : float
        Outer radius of the contact candidates [m].
    """
    d = np.hypot(np.maximum(doflocs[0] - band, 0.0), doflocs[1])
    return np.argsort(d, kind="stable")


class HistoryProduct:
    """``VT @ x`` for a fixed ``VT`` (n x N_T) whose columns are given in ``order``.

    Parameters
    ----------
    VT_ordered : (n, N_T) ndarray
        ``V_c^T`` with its columns permuted by ``order`` (``VT[:, order]``), Fortran-ordered
        (``Setup.thermal_response``), so that the prefix of columns a call reads is one
        contiguous block.
    order : (m,) ndarray of int
        The dofs of the columns (:func:`distance_order`): all ``N_T`` dofs, or the free
        ones (``V_c`` is zero where the temperature is held at zero).
    n_dofs : int or None
        ``N_T``, the denominator of :attr:`last_kept` (None: ``order.size``).

    Attributes
    ----------
    last_kept : float
        Fraction of the ``N_T`` temperature dofs whose columns the last call read.
    """

    def __init__(
        self, VT_ordered: np.ndarray, order: np.ndarray, n_dofs: int | None = None
    ) -> None:
        self.VT = VT_ordered
        self.order = order
        self.n_dofs = order.size if n_dofs is None else int(n_dofs)
        # max |V_ij| over i as two reductions, without an |V| temporary as large as V
        self.bound = np.maximum(VT_ordered.max(axis=0), -VT_ordered.min(axis=0))
        self.last_kept = 1.0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """``V_c^T x`` (n,) for a vector ``x`` (N_T,) in dof order (its entries off
        ``order`` are not read)."""
        xo = x[self.order]
        terms = self.bound * np.abs(xo)
        tail = np.cumsum(terms[::-1])  # tail[i]: sum of the last i + 1 bounds
        drop = int(np.searchsorted(tail, TAIL * tail[-1], side="right")) if tail.size else 0
        k = xo.size - drop
        self.last_kept = k / max(self.n_dofs, 1)
        return self.VT[:, :k] @ xo[:k]
