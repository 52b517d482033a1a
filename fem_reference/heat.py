"""Transient heat conduction: assembly, the time-integrator registry (``TIME_SCHEMES``) and
the start plan.

``rho c dT/dt = lambda lap T`` in the body, ``T = 0`` on the far boundaries (many diffusion
lengths away), insulated on ``z = 0`` except for the nodal heat inputs ``Q_j`` [W] at the
contact nodes (``Q_j = f V lambda_j``, the frictional power of the nodal contact force).

A scheme is a dict entry giving, for the ``j``-th step (1-based) of a run of constant step
``h``, the coefficient ``c`` of the capacity matrix in the step matrix ``c M + K`` and the
history weights, so every step solves ``(c M + K) T^n = M (sum_i beta_i T^{n-i}) + Q^n``.

Start (:func:`step_plan`): the frictional flux is switched on at t = 0, so the surface
temperature grows like ``sqrt(t)`` and a step of size ``dt`` started from T = 0 is badly
resolved (one backward-Euler step gives the 1-D centre temperature 11.4% low, BDF2 after it
is still 2.8% low at the second step).  The first ``START_STEPS`` output intervals are
therefore covered by ``START_SUBSTEPS`` equal sub-steps each (backward Euler, then BDF2 at
the sub-step), after which BDF2 continues at ``dt`` from two accurate past levels
``T((K-1) dt)``, ``T(K dt)``.  One extra step coefficient (one factorisation and one set of
contact responses) buys, on the 1-D flux problem, centre-temperature errors of -0.09%,
-0.02%, -0.01%, +0.15%, +0.20% at the first five output steps (measured with a fine mesh;
the errors are functions of t/dt only, since sqrt(t) has no time scale).

``"bdf3"`` starts on the same BDF2 sub-steps (``START_SCHEME``: a BDF3 start would spend
one more step coefficient on a single sub-step) and continues at ``dt`` from three
levels ``T((K-2) dt) ... T(K dt)``; after a start shorter than a scheme's stencil
(``STENCIL_LEVELS``) the scheme's own count restarts from ``T(dt)`` (Euler, BDF2, ...).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from .assembly import Features, features, integral, scatter
from .mesh import Discretisation

#: output intervals at the start that are sub-stepped (>= 2, so that BDF2 at dt starts from
#: two accurate levels)
START_STEPS = 3
#: equal sub-steps per start interval (1-D flux problem, errors at the first 5 outputs:
#: 4 -> -0.42%..+0.19%, 8 -> -0.09%..+0.20%, 10 -> -0.06%..+0.21%)
START_SUBSTEPS = 8


class StepRule(NamedTuple):
    """Coefficient c of M in the step matrix and history weights on T^{n-1}, T^{n-2}, ..."""

    c: float
    history: tuple[float, ...]


class PlannedStep(NamedTuple):
    """One solve of the time loop.

    ``key`` and the ``history`` keys count time in units of ``dt / START_SUBSTEPS``
    (integers, so states are found exactly); ``output`` is the output step index reached
    by this solve (``None`` for an inner start sub-step); ``step`` the output step the
    solve belongs to (for messages); ``h`` its size [s].
    """

    key: int
    rule: StepRule
    history: tuple[int, ...]
    output: int | None
    step: int
    h: float


def _backward_euler(n: int, dt: float) -> StepRule:
    return StepRule(1.0 / dt, (1.0 / dt,))


def _bdf2(n: int, dt: float) -> StepRule:
    if n == 1:  # start with one backward-Euler step (BDF2 needs two past values)
        return _backward_euler(n, dt)
    return StepRule(1.5 / dt, (2.0 / dt, -0.5 / dt))


def _bdf3(n: int, dt: float) -> StepRule:
    if n <= 2:  # BDF3 needs three past values: Euler, then BDF2
        return _bdf2(n, dt)
    return StepRule(11.0 / (6.0 * dt), (3.0 / dt, -1.5 / dt, 1.0 / (3.0 * dt)))


#: time integrators: name -> rule(step index n >= 1 of a constant-step run, step [s])
TIME_SCHEMES: dict[str, Callable[[int, float], StepRule]] = {
    "bdf2": _bdf2,
    "bdf3": _bdf3,
    "backward_euler": _backward_euler,
}
#: the scheme of :func:`fem_reference.solve` and ``prescribed_flux`` when none is given:
#: third order in T, so its default step is twice BDF2's for a third of BDF2's T(0, t)
#: error (docs/fem-mesh.md, "Time scheme and default step")
DEFAULT_SCHEME = "bdf3"
#: the scheme of the start sub-steps, where it is not the run's own.  BDF3's start would
#: spend a step coefficient (one factorisation and the n responses of the candidates) on
#: a single sub-step of BDF2; sub-stepped BDF2 already gives the start levels to well
#: below the output step's error.
START_SCHEME = {"bdf3": "bdf2"}
#: accurate levels at spacing dt that the scheme's stencil needs after the start
STENCIL_LEVELS = {"bdf2": 2, "bdf3": 3, "backward_euler": 1}
#: order of accuracy in dt of each scheme on a smooth solution (the start's sqrt(t) keeps
#: the observed order below it: docs/fem-mesh.md, "Time scheme and default step")
FORMAL_ORDER = {"bdf2": 2, "bdf3": 3, "backward_euler": 1}


def step_plan(
    scheme: str,
    n_steps: int,
    dt: float,
    start_steps: int = START_STEPS,
    substeps: int = START_SUBSTEPS,
) -> list[PlannedStep]:
    """The solves of a run of ``n_steps`` output steps of size ``dt`` [s] (see module doc).

    ``substeps = 1`` or ``start_steps = 0`` gives the plain scheme at ``dt``.
    """
    rule_of = TIME_SCHEMES[scheme]
    start_of = TIME_SCHEMES[START_SCHEME.get(scheme, scheme)]
    m = max(1, int(substeps)) if start_steps > 0 else 1
    k = min(max(0, int(start_steps)), n_steps) if m > 1 else 0
    plan: list[PlannedStep] = []
    h = dt / m
    for j in range(1, k * m + 1):
        hist = tuple(j - 1 - q for q in range(len(start_of(j, h).history)))
        plan.append(
            PlannedStep(j, start_of(j, h), hist, j // m if j % m == 0 else None, -(-j // m), h)
        )
    # continue at dt with the scheme's own step count when the start gave the stencil its
    # accurate levels at spacing dt (the count goes on); otherwise the count restarts from
    # T(dt), whose stencils reach back to T(dt) at most (T(0) does not belong in a BDF
    # stencil on a sqrt(t) solution)
    skip = 1 if 0 < k < STENCIL_LEVELS[scheme] else 0
    for i in range(k + 1, n_steps + 1):
        rule = rule_of(i - skip, dt)
        hist = tuple((i - 1 - q) * m for q in range(len(rule.history)))
        plan.append(PlannedStep(i * m, rule, hist, i, i, dt))
    return plan


def assemble(
    disc: Discretisation, conductivity: float, diffusivity: float, f: Features | None = None
) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Capacity M [J/K] and conduction K [W/K] matrices on the temperature basis: the weak
    forms ``forms.heat_capacity`` (``rho c T v 2 pi r``, ``rho c = lambda / k``) and
    ``forms.heat_conduction`` (``lambda grad T . grad v 2 pi r``), contracted over the
    quadrature points (``fem_reference.assembly``).  ``f``: the temperature basis's
    :class:`~.assembly.Features` when the caller has them, built here otherwise."""
    f = features(disc.tbasis) if f is None else f
    rho_c = conductivity / diffusivity
    n = disc.tbasis.N
    M = scatter({(0, 0): integral([f.value], [rho_c * f.value], f.weight)}, f.dofs, n)
    grad = integral([f.d_r, f.d_z], [conductivity * f.d_r, conductivity * f.d_z], f.weight)
    return M, scatter({(0, 0): grad}, f.dofs, n)


def history_vector(M: sp.spmatrix, rule: StepRule, past: Sequence[np.ndarray]) -> np.ndarray:
    """``M sum_i beta_i T^{n-i}`` with ``past = [T^{n-1}, T^{n-2}, ...]``."""
    acc = np.zeros_like(past[0])
    for beta, T in zip(rule.history, past):
        acc += beta * T
    return M @ acc


class History:
    """States ``T`` by plan key; keeps only what later planned solves still read."""

    def __init__(self, plan: Sequence[PlannedStep], T0: np.ndarray) -> None:
        self.last_use: dict[int, int] = {0: -1}
        for idx, ps in enumerate(plan):
            for key in ps.history:
                self.last_use[key] = idx
        self.store = {0: T0}

    def past(self, ps: PlannedStep) -> list[np.ndarray]:
        return [self.store[key] for key in ps.history]

    def add(self, idx: int, ps: PlannedStep, T: np.ndarray) -> None:
        self.store[ps.key] = T
        for key in [q for q in self.store if self.last_use.get(q, -1) <= idx]:
            if key != ps.key:
                del self.store[key]
