"""Factorised operators with homogeneous Dirichlet dofs removed, solve counters and
condition estimates."""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, onenormest, splu

from .errors import SolverError


class Factorised:
    """LU factorisation of ``A[free, free]``; solves return full vectors (zero on fixed dofs).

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
        try:
            self.lu = splu(sp.csc_matrix(A[self.free][:, self.free]), permc_spec="MMD_AT_PLUS_A")
        except RuntimeError as exc:  # singular matrix
            raise SolverError(f"factorisation failed: {exc}") from None
        counters["factorisations"] = counters.get("factorisations", 0) + 1
        self.condition = self._condition(A[self.free][:, self.free])
        counters["condition_factorised_max"] = max(
            counters.get("condition_factorised_max", 1.0), self.condition
        )

    def _condition(self, Af: sp.spmatrix) -> float:
        m = Af.shape[0]
        if m == 0:
            return 1.0
        # symmetric Jacobi scaling D^-1/2 A D^-1/2 first: the 2 pi r weights and the graded
        # element sizes spread the diagonal over many decades, which the pivoted solve does
        # not mind; what is left is the conditioning that costs digits
        d = np.abs(Af.diagonal())
        d = np.where(d > 0, d, 1.0)
        s = 1.0 / np.sqrt(d)
        As = sp.diags(s) @ Af @ sp.diags(s)
        norm_a = float(abs(As).sum(axis=0).max())

        def inv(x, trans="N"):
            x = np.asarray(x, float)
            sc = s if x.ndim == 1 else s[:, None]
            return self.lu.solve(np.ascontiguousarray(x / sc), trans=trans) / sc

        op = LinearOperator(
            (m, m),
            dtype=float,
            matvec=inv,
            rmatvec=lambda x: inv(x, "T"),
            matmat=inv,
            rmatmat=lambda x: inv(x, "T"),
        )
        if m > 4:
            est = float(onenormest(op))
        else:
            est = float(np.abs(np.linalg.inv(As.toarray())).sum(0).max())
        value = norm_a * est
        return value if np.isfinite(value) else float("inf")

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve for one vector (N,) or several columns (N, m)."""
        t0 = time.process_time()
        b = np.asarray(b, float)
        x = np.zeros_like(b)
        sol = self.lu.solve(np.ascontiguousarray(b[self.free]))
        x[self.free] = sol
        ncols = 1 if b.ndim == 1 else b.shape[1]
        self.counters["back_substitutions"] = self.counters.get("back_substitutions", 0) + ncols
        self.counters["cpu_back_substitution_s"] = (
            self.counters.get("cpu_back_substitution_s", 0.0) + time.process_time() - t0
        )
        if not np.all(np.isfinite(sol)):
            raise SolverError("linear solve produced non-finite values")
        return x
