"""The dense contact system of one active set: the saddle matrix, its LU factors kept
between solves (:class:`SaddleFactors`) and its condition number.

Unknowns ``(lambda_A, Delta / s)``: the nodal forces of the active nodes and the scaled
approach (``fem_reference.contact``).
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from scipy.linalg import lapack

from .errors import SolverError


def _saddle(S: np.ndarray, act: np.ndarray) -> tuple[np.ndarray, float]:
    """Saddle matrix of a fixed active set, the constraint row/column scaled by ``s``.

    Unknowns ``(lambda_A, Delta / s)`` with ``s = max diag S_AA`` [m/N]: the load row then
    has the size of the compliance rows (unscaled, the -1/1 border alone would give a
    condition number of order 1/s^2 in SI units).
    """
    idx = np.nonzero(act)[0]
    m = idx.size
    sc = float(np.max(np.abs(np.diag(S)[idx]))) if m else 1.0
    sc = sc if sc > 0 and np.isfinite(sc) else 1.0
    A = np.zeros((m + 1, m + 1))
    A[:m, :m] = S[np.ix_(idx, idx)]
    A[:m, m] = -sc
    A[m, :m] = sc
    return A, sc


class SaddleFactors:
    """LU factors (LAPACK ``dgetrf``) of the dense contact systems met last, by key.

    A step's active-set iteration starts from the previous step's final active set, so its
    first solve meets the system the previous step factorised last (for the same step
    coefficient), and the condition estimate of a new (coefficient, active set) pair needs
    the factors its last solve just made.  At a0 = 20, level 2, the 772 contact problems
    made 1567 solves and 589 condition estimates, each with its own factorisation.

    Parameters
    ----------
    size : int
        Systems kept (least recently used dropped first).
    """

    def __init__(self, size: int = 4) -> None:
        self.size = size
        self._store: OrderedDict = OrderedDict()
        self.factorisations = 0

    def get(self, key, S: np.ndarray, act: np.ndarray) -> tuple:
        """``(lu, piv, sc, norm1)`` of the saddle matrix of ``S`` on ``act``; ``key`` names
        ``S`` (the step coefficient), and the entry also checks that it is the same array."""
        full = (key, act.tobytes())
        hit = self._store.get(full)
        if hit is not None and hit[0] is S:
            self._store.move_to_end(full)
            return hit[1]
        A, sc = _saddle(S, act)
        norm1 = float(np.abs(A).sum(axis=0).max()) if A.size else 0.0
        lu, piv, info = lapack.dgetrf(A)
        if info != 0:
            m = int(act.sum())
            raise SolverError(f"contact system singular on an active set of {m} nodes")
        self.factorisations += 1
        self._store[full] = (S, (lu, piv, sc, norm1))
        if len(self._store) > self.size:
            self._store.popitem(last=False)
        return lu, piv, sc, norm1

    def condition(self, key, S: np.ndarray, act: np.ndarray) -> float:
        """:func:`condition_estimate` from the kept factors."""
        lu, _, _, norm1 = self.get(key, S, act)
        return _condition_from_lu(lu, norm1)


def condition(S: np.ndarray, act: np.ndarray) -> float:
    """2-norm condition number of the (scaled) dense contact system of an active set (an
    SVD: the exact value that :func:`condition_estimate` approximates)."""
    A, _ = _saddle(S, act)
    return float(np.linalg.cond(A))


def condition_estimate(S: np.ndarray, act: np.ndarray) -> float:
    """1-norm condition estimate ``||A||_1 ||A^-1||_1`` of the (scaled) dense contact
    system of an active set: LU (LAPACK ``dgetrf``) and ``dgecon``, a few times cheaper
    than the SVD of :func:`condition` (a0 = 20, level 2: the SVDs took 17 s of 84 s CPU).
    ``dgecon`` estimates ``||A^-1||_1`` from below, in practice within a factor 3 (Higham,
    Accuracy and Stability of Numerical Algorithms, 2002, ch. 15); for the m x m system
    ``kappa_2 / m <= kappa_1 <= m kappa_2``.  Infinite for a singular system."""
    try:
        return SaddleFactors(size=1).condition(None, S, act)
    except SolverError:
        return float("inf")


def _condition_from_lu(lu: np.ndarray, norm1: float) -> float:
    if norm1 == 0.0:
        return float("inf")
    rcond, info = lapack.dgecon(lu, norm1, norm="1")
    return 1.0 / rcond if info == 0 and rcond > 0 else float("inf")
