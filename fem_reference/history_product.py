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

The rows are the candidates.  Those far beyond the contact only have to be shown inactive,
so :meth:`HistoryProduct.partial` computes the rows before ``far`` and leaves the rest at
the last full product's values (the reference), with a bound of their error over blocks of
the ordered columns; the stepper accepts the step if those candidates stay inactive with
gaps above their bounds, and otherwise computes them (:meth:`HistoryProduct.complete`,
``fem_reference.stepper.CoupledStepper._solve_exact``).
"""

from __future__ import annotations

import numpy as np

#: dropped tail over the bound of the whole sum (see the module docstring)
TAIL = 1e-16
#: column blocks of the error bound of the rows :meth:`HistoryProduct.partial` leaves at
#: the reference (simulated at a0 = 20, level 1, t <= 15: 64 blocks left 41% of the rows
#: on average, 256 blocks 48%, 1024 blocks 54%, with 173, 93 and 37 steps of 395 that had
#: to compute every row)
ROW_BLOCKS = 1024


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
    VT_ordered : (n, m) ndarray
        ``V_c^T`` with its columns permuted by ``order`` (``VT[:, order]``), C-ordered
        (``Setup.thermal_response``), so that the prefix of columns a call reads is one
        contiguous run in each of the rows it computes.
    order : (m,) ndarray of int
        The dofs of the columns (:func:`distance_order`): all ``N_T`` dofs, or the free
        ones (``V_c`` is zero where the temperature is held at zero).
    n_dofs : int or None
        ``N_T``, the denominator of :attr:`last_kept` (None: ``order.size``).

    Attributes
    ----------
    last_kept : float
        Fraction of the ``N_T`` temperature dofs whose columns the last call read.
    last_rows : float
        Fraction of the rows the last call computed (:meth:`partial` leaves the far rows
        at the reference's values).
    reference : tuple or None
        ``(x, u, tail)`` of the last product of every row: its ordered vector, its result
        and the bound of the terms it left out.
    """

    def __init__(
        self, VT_ordered: np.ndarray, order: np.ndarray, n_dofs: int | None = None
    ) -> None:
        self.VT = VT_ordered
        self.order = order
        self.n_dofs = order.size if n_dofs is None else int(n_dofs)
        # max |V_ij| over i as two reductions, without an |V| temporary as large as V
        self.bound = np.maximum(VT_ordered.max(axis=0), -VT_ordered.min(axis=0))
        m = order.size
        self._edges = np.unique(np.linspace(0, m, min(ROW_BLOCKS, m) + 1).astype(int))
        self._block_max = (
            np.stack(
                [
                    np.maximum(VT_ordered[:, a:b].max(axis=1), -VT_ordered[:, a:b].min(axis=1))
                    for a, b in zip(self._edges[:-1], self._edges[1:])
                ],
                axis=1,
            )
            if m
            else np.zeros((VT_ordered.shape[0], 0))
        )
        self.last_kept = self.last_rows = 1.0
        self.reference = None
        self._last = None  # (x, k, tail, far) of the last partial call

    def _prefix(self, x: np.ndarray) -> tuple[np.ndarray, int, float]:
        """The ordered vector, the columns kept and the bound of the dropped terms."""
        xo = x[self.order]
        terms = self.bound * np.abs(xo)
        tail = np.cumsum(terms[::-1])  # tail[i]: sum of the last i + 1 bounds
        drop = int(np.searchsorted(tail, TAIL * tail[-1], side="right")) if tail.size else 0
        k = xo.size - drop
        self.last_kept = k / max(self.n_dofs, 1)
        return xo, k, float(tail[drop - 1]) if drop else 0.0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """``V_c^T x`` (n,) for a vector ``x`` (N_T,) in dof order (its entries off
        ``order`` are not read); it becomes the :attr:`reference`."""
        xo, k, tail = self._prefix(x)
        u = self.VT[:, :k] @ xo[:k]
        self.reference, self.last_rows = (xo, u.copy(), tail), 1.0
        return u

    def partial(self, x: np.ndarray, far: int) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``< far`` of ``V_c^T x`` computed, rows ``>= far`` left at the
        :attr:`reference`'s values, and a bound of their error.

        The error of row ``i`` is ``|sum_j V_ij (x_j - x_ref_j)|`` plus the two products'
        dropped terms, at most ``sum_b max_(j in b) |V_ij| ||x - x_ref||_1,b`` over
        :data:`ROW_BLOCKS` blocks of the ordered columns, plus both tails' bounds.

        Returns
        -------
        u : (n,) ndarray
        error : (n - far,) ndarray
            The bound of the error of ``u[far:]``.
        """
        xo, k, tail = self._prefix(x)
        x_ref, u_ref, tail_ref = self.reference
        u = u_ref.copy()
        u[:far] = self.VT[:far, :k] @ xo[:k]
        change = np.add.reduceat(np.abs(xo - x_ref), self._edges[:-1])
        error = (self._block_max[far:] @ change + tail + tail_ref) * (1.0 + 1e-9)
        self._last = (xo, k, tail, far)
        self.last_rows = far / max(u.size, 1)
        return u, error

    @property
    def last_partial(self) -> tuple[np.ndarray, int]:
        """``(x, k)`` of the last :meth:`partial` call: its ordered vector and columns."""
        xo, k, _, _ = self._last
        return xo, k

    def rows_of(self, product: tuple[np.ndarray, int], rows: np.ndarray) -> np.ndarray:
        """Rows ``rows`` of a product (:attr:`last_partial` of an earlier call), computed:
        the ones :meth:`partial` left at the reference.  Not a new reference."""
        xo, k = product
        return self.VT[rows, :k] @ xo[:k]

    def complete(self, u: np.ndarray) -> np.ndarray:
        """The rows :meth:`partial` left at the reference computed too (the same ``x``);
        the result becomes the :attr:`reference`."""
        xo, k, tail, far = self._last
        u = u.copy()
        u[far:] = self.VT[far:, :k] @ xo[:k]
        self.reference, self.last_rows = (xo, u.copy(), tail), 1.0
        return u
