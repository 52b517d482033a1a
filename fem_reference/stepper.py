"""The coupled time step: heat history, contact solve on the candidates, update.

Every step is reduced to back-substitutions plus a small dense problem on the contact
candidates (docs/methods.md).  With ``X = K^-1 E_z`` (elastic response to unit nodal forces
on the candidates' u_z), ``C = E_z^T X``, ``U = Th^T X`` (N_T x n: the candidates' u_z per
nodal temperature is ``U^T T``) and ``H`` (N_T x n: ``f V`` at the candidates' temperature
dofs), a step of step matrix ``A_c = c M + K`` solves ``A_c T^n = M h + H lambda`` (``M h``
the history, ``heat.history_vector``).  Per coefficient c the precomputation is
``V_c = A_c^-1 U`` (n back-substitutions; ``A_c`` is symmetric), so that

* the candidates' thermal u_z of the history is ``U^T A_c^-1 M h = V_c^T (M h)``: one dense
  product per step, and no separate history solve;
* the same-step thermal response is ``U^T A_c^-1 H = V_c^T H``, i.e. the columns ``nodes``
  of ``V_c^T`` scaled by ``f V``: ``S_c = C + V_c^T H`` needs no dense N_T x n x n product;
* after the contact solve, ``T^n = A_c^-1 (M h + H lambda)``: the one back-substitution of
  the step.

A coefficient used by a single start sub-step (the backward-Euler step that starts BDF2)
gets no responses: its contact problem is solved by a fixed point on the next
coefficient's (:meth:`CoupledStepper._solve_by_proxy`).

:class:`~fem_reference.setup.Setup` (module ``setup``) holds what does not depend on the
time step (mesh, factorisations, ``C``, ``U``), so the companion runs of the ``rtol``
estimate share it with the main run.
:class:`CoupledStepper` marches one plan in the manner of ``scipy.integrate.OdeSolver``:
built from a setup and a step, ``step()`` advances one output level and returns what it
found, ``state`` is the solution at the last level.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np

from . import contact
from .errors import SolverError
from .heat import History, PlannedStep, history_vector, step_plan
from .history_product import HistoryProduct
from .regions import EventLog, margin
from .setup import Setup
from .state import State, StepRecord

__all__ = ["CPU_PARTS", "CoupledStepper", "Setup", "State", "StepRecord"]

#: parts of a march timed in CPU seconds (``CoupledStepper.cpu``; the back-substitutions
#: are timed by the factorisations, ``linalg.Factorised``): the per-coefficient responses
#: ``V_c``, ``S_c`` (their back-substitutions included), the per-step history product
#: ``V_c^T (M h)``, the active-set solves, the condition estimates
CPU_PARTS = ("responses", "history_product", "contact_solve", "condition")
#: bound and tolerance of the fixed point that solves a one-solve coefficient on the next
#: coefficient's responses (``CoupledStepper._solve_by_proxy``)
PROXY_ITERATIONS = 30
PROXY_RTOL = 1e-13
#: rows beyond the last active node of the previous solve that the history product always
#: computes (``_far_rows``), and rows next to a candidate left at the reference that must
#: stay inactive (the edge estimate's gap fit reads up to ``contact.GAP_FIT_SKIP +
#: GAP_FIT_NODES`` inactive nodes beyond an edge).  Measured at a0 = 20, level 2, t <= 15
#: (tensor, 1024 column blocks): 16 rows: history product 13.0 s (18.1 s computing every
#: row); 32 rows: 11.9 s, 44% of the rows computed on average; 64 rows: 12.0 s, 45%
HISTORY_GUARD = 32
HISTORY_EDGE_ROWS = 8
#: most nodes in which an active set may differ from a kept factorised one to be solved on
#: its factors (``saddle.Bordered``): a step's active set differs from the previous one's
#: in a node or two, and a border of 16 costs 16 base solves against the new LU's O(m^3)
MAX_BORDER = 16


def _proxies(plan: list[PlannedStep]) -> dict[float, float]:
    """Coefficients used by a single inner start sub-step, with the next solve's coefficient.

    The first sub-step of a BDF start is backward Euler: its coefficient would cost a set
    of ``n`` responses for one solve.  Output levels keep their own responses (their
    ``S_c`` is reported through the region's margins).
    """
    uses = Counter(ps.rule.c for ps in plan)
    return {
        ps.rule.c: nxt.rule.c
        for ps, nxt in zip(plan, plan[1:])
        if uses[ps.rule.c] == 1 and ps.output is None and nxt.rule.c != ps.rule.c
    }


class CoupledStepper:
    """March the coupled problem from the Hertz state at t = 0, one output level per step.

    Parameters
    ----------
    setup : Setup
        Mesh, factorisations and unit responses (shared between steppers).
    scheme : str
        Key of :data:`fem_reference.heat.TIME_SCHEMES`.
    n_steps : int
        Output steps to ``t_end = n_steps dt``.
    dt : float
        Output step [s] (the first ``heat.START_STEPS`` are sub-stepped, ``heat.step_plan``).
    max_iterations : int
        Bound of the active-set loop per contact problem.

    Attributes
    ----------
    state : State
        Solution at the last level reached (at t = 0 right after construction).
    status : str
        ``"running"``, ``"finished"`` (``t_end`` reached) or ``"failed"`` (a step raised).
    scheme, n_steps, dt, max_iterations
        As given.
    plan : list of heat.PlannedStep
        The planned solves (start sub-steps included).
    iterations, contact_problems : int
        Active-set iterations and contact problems so far (the t = 0 problem included).
    condition_contact_max : float
        Largest 1-norm condition estimate (``saddle.condition_estimate``, or
        ``saddle.Bordered.condition``) of the scaled dense contact system over the
        (coefficient, active set) pairs met so far.
    cpu : dict
        CPU seconds of the parts :data:`CPU_PARTS` so far.
    history_kept : list of float
        Fraction of the temperature dofs whose columns of ``V_c^T`` each heated solve's
        history product read (``fem_reference.history_product``).
    history_rows : list of float
        Fraction of its rows (candidates) that product computed (:meth:`_solve_exact`).

    Raises
    ------
    SolverError
        From the t = 0 contact problem (construction) or a step (``step``): chattering
        active set, contact reaching the last candidate, failed solve.
    """

    def __init__(
        self, setup: Setup, scheme: str, n_steps: int, dt: float, max_iterations: int = 50
    ) -> None:
        self.setup, self.scheme = setup, scheme
        self.n_steps, self.dt, self.max_iterations = int(n_steps), float(dt), max_iterations
        start = {} if setup.heated else {"start_steps": 0}
        self.plan: list[PlannedStep] = step_plan(scheme, self.n_steps, self.dt, **start)
        self._last_use = {ps.rule.c: i for i, ps in enumerate(self.plan)}
        self._proxy = _proxies(self.plan) if setup.heated else {}
        self.proxy_iterations = 0
        self.responses_computed = 0
        # the history products V_c^T (M h) and the S_c of the coefficients in use
        self._V: dict[float, HistoryProduct] = {}
        self._S: dict[float, np.ndarray] = {}
        self.cpu = dict.fromkeys(CPU_PARTS, 0.0)
        self.history_kept: list[float] = []  # fraction of V_c^T read, per heated solve
        self.history_rows: list[float] = []  # fraction of its rows computed, per solve
        # (V, far, u, diag S, product) of the last solve / output level whose history
        # product left rows at its reference (their gaps are bounded, not computed)
        self._bounded = self._bounded_level = None
        self._next = 0  # index of the next planned solve
        self._T = np.zeros(setup.model.disc.n_temperature)
        self._history = History(self.plan, self._T)
        self._log = EventLog(setup.r)
        self._seen: set = set()  # (c, active set) pairs whose condition is known
        # dense contact systems met last; a new active set near a kept one is solved on its
        # factors (saddle.Bordered) instead of its own LU
        self._factors = contact.SaddleFactors(max_border=MAX_BORDER)
        self._act = np.zeros(setup.r.size, bool)
        self.iterations = self.contact_problems = 0
        self.condition_contact_max = 1.0
        # the isothermal t = 0 problem has S = C, the c = 0 key (heated steps have c > 0)
        lam, delta, act, gap, _ = self._contact(setup.C, setup.shape, 0, 0.0)
        self.contact_problems = 1
        self._act = act
        self.state, _ = self._level(0, 0.0, lam, delta, act, gap, self._T, setup.C)
        self.status = "running" if self.plan else "finished"

    def step(self) -> StepRecord:
        """Advance one output level (through its start sub-steps, if any).

        Returns
        -------
        StepRecord

        Raises
        ------
        RuntimeError
            The stepper is not running.
        SolverError
            See the class; ``status`` becomes ``"failed"``.
        """
        if self.status != "running":
            raise RuntimeError(f"step() on a stepper that is {self.status}")
        its = problems = 0
        try:
            while True:
                ps = self.plan[self._next]
                lam, delta, act, gap, S, n_its = self._solve(self._next, ps)
                self._next += 1
                its, problems = its + n_its, problems + 1
                if ps.output is not None:
                    break
            state, events = self._level(
                ps.step, ps.step * self.dt, lam, delta, act, gap, self._T, S
            )
        except SolverError:
            self.status = "failed"
            raise
        self.state = state
        if self._next == len(self.plan):
            self.status = "finished"
        return StepRecord(state, events, its, problems)

    def _solve(self, idx: int, ps: PlannedStep):
        """One planned solve: history, contact problem, temperature update."""
        su = self.setup
        c = ps.rule.c if su.heated else 0.0
        self.contact_problems += 1  # one per planned solve, its proxy iterations included
        if not su.heated:
            lam, delta, act, gap, its = self._contact(su.C, su.shape, ps.step, c)
            self._act = act
            return lam, delta, act, gap, su.C, its
        hs = su.model.heat_solver(c)
        self._bounded = None  # set by _solve_exact when it leaves rows at the reference
        Mh = history_vector(su.model.M_history, ps.rule, self._history.past(ps))
        found = self._solve_by_proxy(ps, hs, Mh) if c in self._proxy else None
        if found is None:
            found = self._solve_exact(ps, c, Mh)
        lam, delta, act, gap, S, its, T = found
        self._T = T if T is not None else hs.solve(Mh + self._heat_load(lam))
        self._history.add(idx, ps, self._T)
        if self._last_use[c] == idx:  # a start coefficient is not needed again
            self._V.pop(c, None)
            self._S.pop(c, None)
            su.model.drop_heat_solver(c)
        self._act = act
        return lam, delta, act, gap, S, its

    def _responses(self, c: float) -> None:
        """``S_c`` and the history product of coefficient ``c``, once."""
        if c not in self._V:
            t0 = time.process_time()
            self._S[c], self._V[c] = self.setup.responses(self.setup.model.heat_solver(c))
            self.responses_computed += 1
            self.cpu["responses"] += time.process_time() - t0

    def _heat_load(self, lam: np.ndarray) -> np.ndarray:
        """``H lambda``: the nodal frictional heat [W] of the contact forces."""
        q = np.zeros(self.setup.model.disc.n_temperature)
        q[self.setup.nodes] = self.setup.heat * lam
        return q

    def _solve_exact(self, ps: PlannedStep, c: float, Mh: np.ndarray):
        """The contact problem with the coefficient's own responses.

        The history's displacement of the candidates far beyond the last contact
        (:meth:`_far_rows`) is taken from the last step that computed every row, with a
        bound of its error (``HistoryProduct.partial``).  Those candidates never enter the
        active set's equations: the solution stands if each of them ends inactive with a
        gap above its bound (then its true gap is positive too), and no active node lies
        within ``HISTORY_EDGE_ROWS`` of them (the edge estimate reads the gaps there).
        Otherwise their rows are computed and the problem solved again.
        """
        self._responses(c)
        V, S, shape = self._V[c], self._S[c], self.setup.shape
        t0 = time.process_time()
        far = self._far_rows(V)
        if far is None:
            u, error = V(Mh), None
        else:
            u, error = V.partial(Mh, far)
        self.cpu["history_product"] += time.process_time() - t0
        try:
            lam, delta, act, gap, its = self._contact(S, shape + u, ps.step, c)
            stands = error is None or (
                not act[max(far - HISTORY_EDGE_ROWS, 0) :].any() and np.all(gap[far:] > error)
            )
        except SolverError:  # on the bounded rows: the exact rows decide
            if error is None:
                raise
            stands, its = False, 0
        if not stands:
            t0 = time.process_time()
            u = V.complete(u)
            self.cpu["history_product"] += time.process_time() - t0
            lam, delta, act, gap, more = self._contact(S, shape + u, ps.step, c)
            its += more
        # the rows left at the reference, for the event timing of the next level (_level)
        bounded = V.last_rows < 1.0
        self._bounded = (V, far, u, np.diag(S), V.last_partial) if bounded else None
        self.history_kept.append(V.last_kept)
        self.history_rows.append(V.last_rows)
        return lam, delta, act, gap, S, its, None

    def _far_rows(self, V: HistoryProduct) -> int | None:
        """First candidate row left at the history product's reference: ``HISTORY_GUARD``
        rows beyond the last active node of the last solve; None (every row) without a
        reference or when that is past the last candidate."""
        if V.reference is None or not self._act.any():
            return None
        far = int(np.nonzero(self._act)[0][-1]) + 1 + HISTORY_GUARD
        return far if far < self._act.size else None

    def _solve_by_proxy(self, ps: PlannedStep, hs, Mh: np.ndarray):
        """The contact problem of a coefficient used by this one solve, without its ``n``
        responses: a fixed point on the next coefficient's ``S_p``.

        With ``D(lambda) = U^T A_c^-1 H lambda - (S_p - C) lambda`` (one heat solve and one
        product with ``U``), the true gap of forces ``lambda`` is the proxy problem's gap
        with the obstacle moved by ``D(lambda)``; iterating ``lambda_{k+1}`` = the proxy
        problem's solution with the obstacle moved by ``D(lambda_k)`` contracts with the
        ratio of the two coefficients' same-step thermal responses to the compliance.
        Converged when the move changes by less than ``PROXY_RTOL`` of the displacement
        ``S_p lambda``; ``None`` (the exact path) if it does not within
        ``PROXY_ITERATIONS``, or if an active-set solve on ``S_p`` fails.  Returns what
        :meth:`_solve_exact` does, plus the new T.  Every pass of every iteration counts in
        ``iterations`` (also on the way to a fallback), and every iteration in
        ``proxy_iterations``.
        """
        su, p = self.setup, self._proxy[ps.rule.c]
        self._responses(p)
        S_p = self._S[p]
        t0 = time.process_time()
        w = hs.solve(Mh)  # the history's temperature, A_c^-1 M h
        o = su.shape + su.thermal_gap(w)
        self.cpu["history_product"] += time.process_time() - t0
        thermal_p = S_p - su.C  # the proxy's same-step thermal response
        move, its = np.zeros_like(o), 0
        for _ in range(PROXY_ITERATIONS):
            try:
                lam, delta, act, gap, k = self._contact(S_p, o + move, ps.step, p)
            except SolverError:  # the exact path decides, on the true matrix
                return None
            its += k
            self.proxy_iterations += 1
            t0 = time.process_time()
            y = hs.solve(self._heat_load(lam))
            new = su.thermal_gap(y) - thermal_p @ lam
            self.cpu["history_product"] += time.process_time() - t0
            change = float(np.max(np.abs(new - move)))
            move = new
            u = S_p @ lam
            if change <= PROXY_RTOL * float(np.max(np.abs(u))):
                gap = o + move - delta + u
                gap[act] = 0.0
                return lam, delta, act, gap, S_p, its, w + y
        return None

    def _contact(self, S: np.ndarray, o: np.ndarray, step: int, c: float):
        """The active-set solve from the last active set, and the condition estimate of
        its dense system when the pair (coefficient, active set) is new."""
        t0 = time.process_time()
        lam, delta, act, gap, its = contact.active_set(
            S,
            o,
            self.setup.prm.load,
            self._act,
            step,
            self.setup.r,
            self.max_iterations,
            self._factors,
            c,
        )
        t1 = time.process_time()
        self.cpu["contact_solve"] += t1 - t0
        self.iterations += its
        key = (c, act.tobytes())
        if key not in self._seen:  # the active set changes every few steps only
            self._seen.add(key)
            # a bordered system's estimate is skipped when its bound cannot raise the max
            cond = self._factors.condition(c, S, act, below=self.condition_contact_max)
            self.condition_contact_max = max(self.condition_contact_max, cond)
            self.cpu["condition"] += time.process_time() - t1
        return lam, delta, act, gap, its

    def _level(self, step, t, lam, delta, act, gap, T, S) -> tuple[State, list]:
        """The state of an output level, its region, and its events (logged)."""
        su = self.setup
        reg = contact.region(su.r, lam, gap, su.weights, act, su.prm.plane_modulus)
        self._exact_previous_margins(act)
        events = self._log.add(t, reg, act, margin(lam, gap, act, np.diag(S), su.weights))
        self._bounded_level, self._bounded = self._bounded, None
        return State(step, t, lam, delta, act, gap, T, reg), events

    def _exact_previous_margins(self, act: np.ndarray) -> None:
        """Give the event log the exact margins of the previous level's bounded rows that
        are active now: an event timed by such a node interpolates from its margin there.
        Those rows' gaps were shown positive, not computed (``_solve_exact``); their
        history rows are computed now from the previous level's product."""
        if self._bounded_level is None:
            return
        V, far, u_old, diag, product = self._bounded_level
        rows = far + np.nonzero(act[far:])[0]
        if rows.size:
            exact = V.rows_of(product, rows)
            self._log.shift_previous_gaps(rows, (exact - u_old[rows]), diag[rows])
