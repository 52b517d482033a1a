"""Factorised operators with homogeneous Dirichlet dofs removed, solve counters and
condition estimates.

Both operators of the model, the elastic stiffness and the heat step matrix ``c M + K``,
are symmetric positive definite once their Dirichlet dofs are removed, so they are
factorised by CHOLMOD's sparse Cholesky (``cholespy``, which bundles SuiteSparse with its
METIS and AMD orderings).  It replaced SuperLU (``scipy.sparse.linalg.splu``, MMD on
``A^T + A``): its solves with many right-hand sides (the precomputed responses) take half
the time, and a0 = 5 to t = 3 at level 2 took 9.3 s instead of 15.7 s CPU, with the same
a(t) to 1e-12 (docs/fem-mesh.md, "Measured with the sparse Cholesky").  SciPy has no sparse
Cholesky of its own.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from cholespy import CholeskySolverD, MatrixType
from scipy.sparse.linalg import LinearOperator, onenormest

from .errors import SolverError

#: largest ``|A - A^T|`` over ``|A|`` (max entries) accepted as symmetric: CHOLMOD reads one
#: triangle, so a non-symmetric operator would be solved wrongly without a word
SYMMETRY_TOL = 1e-10


def inverse_onenorm(m: int, solve, solve_transposed) -> float:
    """``||A^-1||_1`` of an m x m matrix known by its solves (``solve(x)`` is ``A^-1 x``,
    ``solve_transposed(x)`` is ``A^-T x``, for vectors and blocks of columns): Higham's
    block estimator (``scipy.sparse.linalg.onenormest``, a few solves), or the exact
    column sums of ``A^-1`` for m <= 4, where the estimator has no room to work."""
    if m <= 4:
        return float(np.abs(solve(np.eye(m))).sum(axis=0).max())
    op = LinearOperator(
        (m, m),
        dtype=float,
        matvec=solve,
        matmat=solve,
        rmatvec=solve_transposed,
        rmatmat=solve_transposed,
    )
    return float(onenormest(op))


class _Cholesky:
    """CHOLMOD factor of a symmetric positive definite CSC matrix; ``solve(b)`` for one
    vector (m,) or several columns (m, k)."""

    def __init__(self, A: sp.csc_matrix) -> None:
        if A.shape[0] == 0:  # see solve
            return
        A = sp.csc_matrix(A)
        A.sort_indices()
        idx = np.ascontiguousarray
        self._factor = CholeskySolverD(
            A.shape[0],
            idx(A.indptr, dtype=np.int32),
            idx(A.indices, dtype=np.int32),
            idx(A.data, dtype=np.float64),
            MatrixType.CSC,
        )

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.ascontiguousarray(b, dtype=np.float64)
        x = np.empty_like(b)
        if b.shape[0]:  # CHOLMOD is not given an empty matrix (it fails to allocate it)
            self._factor.solve(b, x)
        return x


class Factorised:
    """Cholesky factorisation of the symmetric positive definite ``A[free, free]``; solves
    return full vectors (zero on fixed dofs).

    Parameters
    ----------
    A : sparse matrix (N x N)
    fixed : array of int
        Dofs held at zero.
    counters : dict
        Incremented in place: ``factorisations``, ``back_substitutions`` (one per right-hand
        side, the condition estimate's solves excluded) and their CPU seconds
        ``cpu_back_substitution_s``; ``condition_factorised_max``, the largest 1-norm
        condition estimate so far.

    Attributes
    ----------
    condition : float
        1-norm condition estimate ``||B||_1 ||B^-1||_1`` of the Jacobi-scaled reduced matrix
        ``B = D^-1/2 A D^-1/2`` (``D = |diag A|``), the inverse's
        norm by Higham's block estimator (``scipy.sparse.linalg.onenormest``, a few solves
        with the factors).
    """

    def __init__(self, A: sp.spmatrix, fixed: np.ndarray, counters: dict) -> None:
        self.N = A.shape[0]
        mask = np.ones(self.N, bool)
        mask[fixed] = False
        self.free = np.nonzero(mask)[0]
        self.counters = counters
        Af = sp.csc_matrix(A[self.free][:, self.free])
        asym = abs(Af - Af.T).max() if Af.nnz else 0.0
        if asym > SYMMETRY_TOL * (abs(Af).max() if Af.nnz else 0.0):
            raise SolverError(f"factorisation failed: the matrix is not symmetric ({asym:.3g})")
        try:
            self.chol = _Cholesky(Af)
        except ValueError as exc:  # not positive definite (singular, or a wrong sign)
            raise SolverError(f"factorisation failed: {exc}") from None
        counters["factorisations"] = counters.get("factorisations", 0) + 1
        self.condition = self._condition(Af)
        counters["condition_factorised_max"] = max(
            counters.get("condition_factorised_max", 1.0), self.condition
        )

    def _condition(self, Af: sp.spmatrix) -> float:
        m = Af.shape[0]
        if m == 0:
            return 1.0
        # symmetric Jacobi scaling D^-1/2 A D^-1/2 first: the 2 pi r weights and the graded
        # element sizes spread the diagonal over many decades, which the factorisation does
        # not mind; what is left is the conditioning that costs digits
        d = np.abs(Af.diagonal())
        d = np.where(d > 0, d, 1.0)
        s = 1.0 / np.sqrt(d)
        As = sp.diags(s) @ Af @ sp.diags(s)
        norm_a = float(abs(As).sum(axis=0).max())

        def inv(x):  # the scaled inverse is symmetric: it is its own transpose
            x = np.asarray(x, float)
            sc = s if x.ndim == 1 else s[:, None]
            return self.chol.solve(x / sc) / sc

        value = norm_a * inverse_onenorm(m, inv, inv)
        return value if np.isfinite(value) else float("inf")

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve for one vector (N,) or several columns (N, m)."""
        t0 = time.process_time()
        b = np.asarray(b, float)
        x = np.zeros_like(b)
        x[self.free] = self._solve(b[self.free], t0)
        return x

    def solve_free(self, b_free: np.ndarray) -> np.ndarray:
        """Solve on the free dofs only: ``b_free`` (m,) or (m, k) is the right-hand side
        at ``free``, and so is the result (no gather from, nor scatter to, all N dofs:
        for the blocks of unit responses those copies cost as much as a fifth of the
        solve)."""
        return self._solve(np.asarray(b_free, float), time.process_time())

    def _solve(self, b_free: np.ndarray, t0: float) -> np.ndarray:
        sol = self.chol.solve(b_free)
        ncols = 1 if b_free.ndim == 1 else b_free.shape[1]
        self.counters["back_substitutions"] = self.counters.get("back_substitutions", 0) + ncols
        self.counters["cpu_back_substitution_s"] = (
            self.counters.get("cpu_back_substitution_s", 0.0) + time.process_time() - t0
        )
        # one reduction instead of an elementwise test: inf and nan propagate into the sum
        if not np.isfinite(sol.sum()):
            raise SolverError("linear solve produced non-finite values")
        return sol
