"""The paper's contact-region rule, applied ring by ring (so the region may be an annulus).

On a fixed ring grid the discrete problem of one time step is: find the active set ``S``
of rings, the ring pressures ``p`` (zero off ``S``) and the approach ``Delta0`` with

    sum_{i in S} M[k, i] p_i - alpha Delta0 = f_k      (k in S: contact at the midpoints)
    sum_{i in S} w_i p_i = 1                            (equilibrium)
    p_i >= 0 on S,   gap_k = (M p)_k - alpha Delta0 - f_k >= 0 off S.

The rule (section 2 of the paper): solve with the current ``S``, drop every ring with
negative pressure, add every candidate midpoint that interpenetrates, repeat until nothing
changes.  A repeated active set means chattering: the rule is then retried once changing
only one ring per iteration (most negative pressure first); if that cycles too a
:class:`SolverError` names the
step and the rings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SolverError

__all__ = ["ActiveSetResult", "solve_contact"]


@dataclass
class ActiveSetResult:
    """Outcome of the active-set loop of one step.

    Attributes
    ----------
    p : ndarray
        Ring pressures (``P / a_cr^2``), zero on inactive rings.
    delta0 : float
        Approach ``Delta / Delta(0)``.
    gap : ndarray
        Scaled gap at every midpoint (zero on active rings up to round-off).
    active : ndarray of bool
        Active rings.
    iterations : int
        Linear solves used (iterations of the rule).
    fallback : bool
        Whether the one-change-at-a-time variant was needed.
    condition : float
        2-norm condition number of the accepted step system (rings and ``Delta0``).
    """

    p: np.ndarray
    delta0: float
    gap: np.ndarray
    active: np.ndarray
    iterations: int
    fallback: bool
    condition: float = float("nan")


def _system(M, w, alpha, idx):
    m = idx.size
    A = np.zeros((m + 1, m + 1))
    A[:m, :m] = M[np.ix_(idx, idx)]
    A[:m, m] = -alpha
    A[m, :m] = w[idx]
    return A


def _condition(M, w, alpha, act) -> float:
    return float(np.linalg.cond(_system(M, w, alpha, np.flatnonzero(act))))


def _solve_fixed(M, f, w, alpha, act):
    idx = np.flatnonzero(act)
    m = idx.size
    A = _system(M, w, alpha, idx)
    rhs = np.concatenate([f[idx], [1.0]])
    try:
        x = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError as exc:
        raise SolverError(f"singular contact system on rings {(idx + 1).tolist()}") from exc
    p = np.zeros(M.shape[1])
    p[idx] = x[:m]
    delta0 = float(x[m])
    gap = M @ p - alpha * delta0 - f
    return p, delta0, gap


def _loop(M, f, w, alpha, active0, max_iter, single, gap_tol):
    act = active0.copy()
    seen = {act.tobytes()}
    for it in range(1, max_iter + 1):
        p, d0, gap = _solve_fixed(M, f, w, alpha, act)
        neg = act & (p < 0)
        pen = ~act & (gap < -gap_tol)
        if not neg.any() and not pen.any():
            return p, d0, gap, act, it, False
        new = act.copy()
        if single:
            # one change per iteration: drop the most negative ring first, else add the
            # most interpenetrating midpoint
            if neg.any():
                new[int(np.argmin(np.where(neg, p, np.inf)))] = False
            else:
                new[int(np.argmin(np.where(pen, gap, np.inf)))] = True
        else:
            new[neg] = False
            new[pen] = True
        if not new.any():
            raise SolverError("contact region became empty")
        key = new.tobytes()
        if key in seen:
            return None, None, None, new, it, True
        seen.add(key)
        act = new
    return None, None, None, act, max_iter, True


def solve_contact(
    M, f, w, alpha, active0, *, step: int = 0, max_iter: int = 60, gap_tol: float = 0.0
) -> ActiveSetResult:
    """Run the paper's rule on one ring grid.

    Parameters
    ----------
    M : ndarray, shape (N, N)
        Influence matrix: scaled displacement at midpoint ``k`` of unit pressure on ring ``i``.
    f : ndarray, shape (N,)
        Right-hand side at every midpoint (profile and thermal history).
    w : ndarray, shape (N,)
        Ring areas (equilibrium weights ``pi (a_i^2 - a_{i-1}^2)``).
    alpha : float
        Coefficient of ``Delta0`` (``3 / (8 a0)``).
    active0 : ndarray of bool, shape (N,)
        Initial active set.
    step : int
        Time-step number, used in error messages.
    max_iter : int
        Bound on the linear solves per variant of the rule.
    gap_tol : float
        Interpenetration below this is ignored (0: strict).

    Returns
    -------
    ActiveSetResult

    Raises
    ------
    SolverError
        If both variants of the rule chatter or exceed ``max_iter``.
    """
    active0 = np.asarray(active0, dtype=bool)
    total = 0
    for single in (False, True):
        p, d0, gap, act, it, cyc = _loop(M, f, w, alpha, active0, max_iter, single, gap_tol)
        total += it
        if not cyc:
            return ActiveSetResult(p, d0, gap, act, total, single, _condition(M, w, alpha, act))
    rings = (np.flatnonzero(act) + 1).tolist()
    raise SolverError(
        f"contact region chatters at step {step} (active rings {rings}) after {total} iterations"
    )
