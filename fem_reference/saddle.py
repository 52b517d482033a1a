"""The dense contact system of one active set: the saddle matrix, its LU factors kept
between solves (:class:`SaddleFactors`), the solve of a nearby active set on kept factors
(:class:`Bordered`), and the condition number.

Unknowns ``(lambda_A, Delta / s)``: the nodal forces of the active nodes and the scaled
approach (``fem_reference.contact``).
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from scipy.linalg import lapack

from .errors import SolverError
from .linalg import inverse_onenorm


def _lookup(store: OrderedDict, full: tuple, S: np.ndarray):
    """The system kept under ``full`` if it was made from this very array ``S`` (marked
    as just used), else None."""
    hit = store.get(full)
    if hit is None or hit[0] is not S:
        return None
    store.move_to_end(full)
    return hit[1]


def _singular(m: int) -> SolverError:
    return SolverError(f"contact system singular on an active set of {m} nodes")


def _saddle_scaled(S: np.ndarray, act: np.ndarray, sc: float) -> tuple[np.ndarray, float]:
    """Saddle matrix of a fixed active set with the constraint scale ``sc`` given."""
    idx = np.nonzero(act)[0]
    m = idx.size
    A = np.zeros((m + 1, m + 1))
    A[:m, :m] = S[np.ix_(idx, idx)]
    A[:m, m] = -sc
    A[m, :m] = sc
    return A, sc


def _saddle(S: np.ndarray, act: np.ndarray) -> tuple[np.ndarray, float]:
    """Saddle matrix of a fixed active set, the constraint row/column scaled by ``s``.

    Unknowns ``(lambda_A, Delta / s)`` with ``s = max diag S_AA`` [m/N]: the load row then
    has the size of the compliance rows (unscaled, the -1/1 border alone would give a
    condition number of order 1/s^2 in SI units).
    """
    idx = np.nonzero(act)[0]
    sc = float(np.max(np.abs(np.diag(S)[idx]))) if idx.size else 1.0
    return _saddle_scaled(S, act, sc if sc > 0 and np.isfinite(sc) else 1.0)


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

    def __init__(self, size: int = 4, max_border: int = 0) -> None:
        self.size = size
        self.max_border = max_border
        self._store: OrderedDict = OrderedDict()
        self._bordered: OrderedDict = OrderedDict()
        self.factorisations = 0
        self.bordered = 0

    def system(self, key, S: np.ndarray, act: np.ndarray):
        """The solver of the saddle system of ``S`` on ``act``: :class:`Factored` (kept or
        new LU factors) or, with ``max_border > 0`` and at least :data:`BORDER_MIN_NODES`
        active nodes, :class:`Bordered` on the factors of a kept system of the same ``S``
        whose active set differs in at most ``max_border`` nodes."""
        full = (key, act.tobytes())
        kept = _lookup(self._store, full, S) or _lookup(self._bordered, full, S)
        if kept is not None:
            return kept
        if self.max_border and np.count_nonzero(act) >= BORDER_MIN_NODES:
            for (k, _), (S_b, base) in reversed(self._store.items()):
                if k != key or S_b is not S:
                    continue
                if np.count_nonzero(base.act != act) > self.max_border:
                    continue
                try:
                    system = Bordered(base, S, act)
                except BorderFailed:
                    break
                self.bordered += 1
                self._bordered[full] = (S, system)
                if len(self._bordered) > self.size:
                    self._bordered.popitem(last=False)
                return system
        return self._factored(key, S, act)

    def get(self, key, S: np.ndarray, act: np.ndarray) -> tuple:
        """``(lu, piv, sc, norm1)`` of the saddle matrix of ``S`` on ``act``; ``key`` names
        ``S`` (the step coefficient), and the entry also checks that it is the same array."""
        f = self._factored(key, S, act)
        return f.lu, f.piv, f.sc, f.norm1

    def _factored(self, key, S: np.ndarray, act: np.ndarray) -> Factored:
        """The kept :class:`Factored` system of ``S`` on ``act``, or a new LU of it."""
        full = (key, act.tobytes())
        kept = _lookup(self._store, full, S)
        if kept is not None:
            return kept
        A, sc = _saddle(S, act)
        colsum = np.abs(A).sum(axis=0)
        lu, piv, info = lapack.dgetrf(A)
        if info != 0:
            raise _singular(int(act.sum()))
        self.factorisations += 1
        f = Factored(act.copy(), lu, piv, sc, colsum)
        self._store[full] = (S, f)
        if len(self._store) > self.size:
            self._store.popitem(last=False)
        return f

    def condition(self, key, S: np.ndarray, act: np.ndarray, below: float | None = None) -> float:
        """:func:`condition_estimate` from the kept factors; of a :class:`Bordered` system,
        its own estimate without an LU, or only an upper bound if that does not exceed
        ``below`` (:meth:`Bordered.condition`)."""
        system = self.system(key, S, act)
        return system.condition(below) if isinstance(system, Bordered) else system.condition()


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


#: fewest active nodes for which a border is used: below, the new system's own LU costs
#: no more than the border's solves and bookkeeping (an LU of 200 x 200 takes 0.3 ms)
BORDER_MIN_NODES = 256
#: how far a ``dgecon`` estimate of ``||A^-1||_1`` may lie below the true norm, taken into
#: :meth:`Bordered.condition_bound` (Higham 2002, ch. 15: in practice within a factor 3)
ESTIMATE_FACTOR = 3.0
#: largest 2-norm condition number of the row-scaled k x k border complement of a
#: :class:`Bordered` system; beyond it the system gets a fresh LU (whose dgetrf decides
#: whether it is singular)
BORDER_CONDITION = 1e12


class BorderFailed(Exception):
    """The border complement of a :class:`Bordered` system is (nearly) singular."""


class _System:
    """What both kinds of saddle system share: the contact solve from ``solve_matrix``,
    the active nodes ``idx`` and the constraint scale ``sc``."""

    idx: np.ndarray
    sc: float

    def solve_matrix(self, rhs: np.ndarray, trans: int = 0) -> np.ndarray:
        raise NotImplementedError

    def solve(self, o: np.ndarray, P: float) -> tuple[np.ndarray, float]:
        """Forces (n,) [N] and approach [m] of gaps ``o`` [m] and load ``P`` [N]."""
        sol = self.solve_matrix(np.concatenate([-o[self.idx], [self.sc * P]]))
        lam = np.zeros_like(o)
        lam[self.idx] = sol[:-1]
        return lam, sol[-1] * self.sc


class Factored(_System):
    """The saddle system of an active set with its own LU factors.

    Attributes
    ----------
    act : ndarray of bool
    lu, piv : ndarray
        LAPACK ``dgetrf`` factors of the scaled saddle matrix.
    sc : float
        Scale of its constraint row and column (:func:`_saddle`).
    colsum : ndarray
        Column sums of its absolute values (``norm1`` is their maximum).
    """

    def __init__(self, act, lu, piv, sc, colsum) -> None:
        self.act, self.lu, self.piv, self.sc, self.colsum = act, lu, piv, sc, colsum
        self.norm1 = float(colsum.max()) if colsum.size else 0.0
        self.idx = np.nonzero(act)[0]
        self._condition: float | None = None

    def solve_matrix(self, rhs: np.ndarray, trans: int = 0) -> np.ndarray:
        """``A^-1 rhs`` (``trans = 1``: ``A^-T rhs``) for one or several columns."""
        sol, info = lapack.dgetrs(self.lu, self.piv, rhs, trans=trans)
        if info != 0 or not np.all(np.isfinite(sol)):
            raise _singular(self.idx.size)
        return sol

    def condition(self) -> float:
        """1-norm condition estimate from the factors (LAPACK ``dgecon``), once."""
        if self._condition is None:
            self._condition = _condition_from_lu(self.lu, self.norm1)
        return self._condition

    def inverse_norm(self) -> float:
        """The estimate of ``||A^-1||_1`` behind :meth:`condition`."""
        return self.condition() / self.norm1 if self.norm1 > 0 else float("inf")


class Bordered(_System):
    """The saddle system of an active set ``act`` solved with the LU factors of a nearby
    one (``base``): the added nodes become a border of the base system, and each removed
    node a border pair (a free slack on its gap row, a zero constraint on its force).

    With ``k`` nodes changed, a solve costs one base solve and a k x k one, against the
    O(m^3) LU of the new m x m system: at a0 = 20 a step's active set differs from the
    previous one's in a node or two.  The border's Schur complement ``D - C A^-1 B`` is
    LU-factorised once; it is singular exactly when the new system is (its determinant is
    the new one's over the base's).  The constraint scale ``sc`` is the base's (any
    positive scale gives the same forces and approach).
    """

    def __init__(self, base: Factored, S: np.ndarray, act: np.ndarray) -> None:
        self.base, self.act, self.sc = base, act, base.sc
        self.idx = np.nonzero(act)[0]
        self.added = np.nonzero(act & ~base.act)[0]
        removed = np.nonzero(base.act & ~act)[0]
        self.removed = np.searchsorted(base.idx, removed)  # their rows in the base system
        self._S = S
        slot = np.full(S.shape[0], -1)
        slot[self.idx] = np.arange(self.idx.size)
        self._kept = slot[base.idx]  # each base node's row in the new system (-1: removed)
        self._stay = self._kept >= 0
        self._added_rows = slot[self.added]
        self._schur = {trans: self._border(trans) for trans in (0, 1)}

    def _border_matrices(self, trans: int):
        """``B`` (M x k), ``C`` (k x M) and ``D`` (k x k) of the bordered system of the
        matrix (``trans = 1``: of its transpose, whose gap column is ``+sc`` and load row
        ``-sc``)."""
        S = self._S.T if trans else self._S
        b_idx, add, rem = self.base.idx, self.added, self.removed
        M, na, nr = b_idx.size + 1, add.size, rem.size
        col, row = (self.sc, -self.sc) if trans else (-self.sc, self.sc)
        B = np.zeros((M, na + nr))
        B[:-1, :na] = S[np.ix_(b_idx, add)]
        B[-1, :na] = row
        # the slack and the zero-force constraint of a removed node carry the scale of a
        # compliance entry, so that the border is as well scaled as the system it borders
        B[rem, na + np.arange(nr)] = self.sc
        C = np.zeros((na + nr, M))
        C[:na, :-1] = S[np.ix_(add, b_idx)]
        C[:na, -1] = col
        C[na + np.arange(nr), rem] = self.sc
        D = np.zeros((na + nr, na + nr))
        D[:na, :na] = S[np.ix_(add, add)]
        return B, C, D

    def _border(self, trans: int):
        B, C, D = self._border_matrices(trans)
        Z = self.base.solve_matrix(B, trans) if B.shape[1] else B
        schur = D - C @ Z
        if schur.size:
            # rows in force and in constraint units: judge the rows' directions, not their
            # sizes; a near-singular complement goes back to a fresh LU, which decides
            rows = np.abs(schur).max(axis=1, keepdims=True)
            if not np.all(rows > 0) or np.linalg.cond(schur / rows) > BORDER_CONDITION:
                raise BorderFailed
        lu, piv, info = lapack.dgetrf(schur)
        if info != 0:
            raise BorderFailed
        return C, Z, lu, piv

    def _solve_bordered(self, b_u: np.ndarray, b_y: np.ndarray, trans: int):
        C, Z, lu, piv = self._schur[trans]
        w = self.base.solve_matrix(b_u, trans)
        if not b_y.size:
            return w, b_y
        y, info = lapack.dgetrs(lu, piv, b_y - C @ w)
        if info != 0 or not np.all(np.isfinite(y)):
            raise _singular(self.idx.size)
        return w - Z @ y, y

    def solve_matrix(self, rhs: np.ndarray, trans: int = 0) -> np.ndarray:
        """``A^-1 rhs`` (``trans = 1``: ``A^-T rhs``) of the new (m + 1) saddle system, its
        unknowns ``(lambda_act, Delta / sc)`` in node order."""
        rhs = np.asarray(rhs, float)
        vec = rhs.ndim == 1
        rhs = rhs[:, None] if vec else rhs
        kept, stay, na = self._kept, self._stay, self.added.size
        b_u = np.zeros((self.base.idx.size + 1, rhs.shape[1]))
        b_u[:-1][stay] = rhs[kept[stay]]
        b_u[-1] = rhs[-1]
        b_y = np.zeros((na + self.removed.size, rhs.shape[1]))
        b_y[:na] = rhs[self._added_rows]
        u, y = self._solve_bordered(b_u, b_y, trans)
        out = np.empty_like(rhs)
        out[kept[stay]] = u[:-1][stay]
        out[self._added_rows] = y[:na]
        out[-1] = u[-1]
        return out[:, 0] if vec else out

    def norm1(self) -> float:
        """``||A||_1`` of the new saddle matrix (scale ``sc``), updated from the base's
        column sums in O(k m) instead of summed anew in O(m^2)."""
        S, base, sc = self._S, self.base, self.sc
        rem_nodes = base.idx[self.removed]
        kept = base.idx[self._stay]
        cols = base.colsum[:-1][self._stay].copy()
        if rem_nodes.size:
            cols -= np.abs(S[np.ix_(rem_nodes, kept)]).sum(axis=0)
        if self.added.size:
            cols += np.abs(S[np.ix_(self.added, kept)]).sum(axis=0)
            new = np.abs(S[np.ix_(self.idx, self.added)]).sum(axis=0) + sc
            cols = np.concatenate([cols, new])
        return float(max(cols.max(initial=0.0), sc * self.idx.size))

    def condition(self, below: float | None = None) -> float:
        """1-norm condition estimate ``||A||_1 ||A^-1||_1`` of the new saddle matrix (scale
        ``sc``) without an LU of its own.

        First an upper bound, :meth:`condition_bound`; if it does not exceed ``below``
        (the caller's running maximum), the bound is returned: no estimate could raise
        that maximum.  Otherwise the inverse's norm is estimated by Higham's block
        estimator (``scipy.sparse.linalg.onenormest``) on bordered solves.
        """
        bound = self.condition_bound()
        if below is not None and bound <= below:
            return bound
        est = inverse_onenorm(
            self.idx.size + 1,
            lambda x: self.solve_matrix(np.asarray(x, float)),
            lambda x: self.solve_matrix(np.asarray(x, float), 1),
        )
        value = self.norm1() * est
        return value if np.isfinite(value) else float("inf")

    def condition_bound(self) -> float:
        """Bound of ``||A||_1 ||A^-1||_1``: the new system's inverse is a part of the
        bordered system's, whose block form ``[[A^-1 + Z G C A^-1, -Z G], [-G C A^-1,
        G]]`` (``G`` the inverse of the border complement, ``Z = A^-1 B``) bounds it.  The
        base's ``||A^-1||_1`` is its ``dgecon`` estimate times
        :data:`ESTIMATE_FACTOR` (the estimate is a lower bound, in practice within a
        factor 3), so the bound holds as far as that factor does.  Loose (a factor of
        about 40 on the a0 = 5 run of
        ``test_bordered_contact_solves_leave_the_run_unchanged``), but O(k m)."""
        C, Z, lu, piv = self._schur[0]
        inv_a = ESTIMATE_FACTOR * self.base.inverse_norm()
        k = lu.shape[0]
        if k:
            G = lapack.dgetrs(lu, piv, np.eye(k))[0]
            g = float(np.abs(G).sum(axis=0).max())
            z = float(np.abs(Z).sum(axis=0).max())
            ca = float(np.abs(C).sum(axis=0).max()) * inv_a
            inv = max(inv_a + z * g * ca + g * ca, z * g + g)
        else:
            inv = inv_a
        value = self.norm1() * inv
        return value if np.isfinite(value) else float("inf")
