"""Per-step record of the fast scheme: the checks of every accepted level and its costs.

:class:`StepLog` collects, for each accepted level, the checks of
:class:`~bie_solver.fast_checks.LevelCheck` (load error, least pressure and gap, residual
between collocation points), the topology attempts, the unknowns and the linear solves,
and per topology the number of steps, their wall time and the process's CPU time in
them (on a shared machine the CPU time is the comparable one).  :meth:`StepLog.stats` turns
them into the ``stats`` entries of :class:`~bie_solver.result.Result` (names shared with
the paper scheme and the FE where they mean the same: ``iterations``, ``solves``,
``unknowns``).
"""

from __future__ import annotations

import time

import numpy as np
from scipy import linalg as la

_KEYS = (
    "equilibrium_error",
    "min_pressure",
    "min_gap",
    "residual",
    "iterations",
    "attempts",
    "unknowns",
)


def condition_1norm(matrix: np.ndarray) -> float:
    """LAPACK's estimate (``gecon``) of the 1-norm condition number of ``matrix``.

    From an LU factorisation (``getrf``) instead of an SVD: a few ``O(n^2)`` solves on top
    of the ``O(n^3 / 3)`` factorisation, against the SVD's ``O(n^3)`` with a larger
    constant; the estimate is within a small factor of ``||A||_1 ||A^-1||_1`` (Higham,
    *Accuracy and Stability of Numerical Algorithms*, sec. 15.3), which is within a factor
    ``n`` of the 2-norm condition.  A singular or non-finite matrix gives ``inf``.
    """
    a = np.asarray(matrix, dtype=float)
    if not np.all(np.isfinite(a)):
        return float("inf")
    lu, _, info = la.lapack.dgetrf(a)
    if info > 0:
        return float("inf")
    rcond, _ = la.lapack.dgecon(lu, float(np.linalg.norm(a, 1)), norm="1")
    return float("inf") if rcond == 0 else float(1.0 / rcond)


class StepLog:
    """What the stepper reports about its levels (see :meth:`stats`)."""

    def __init__(self, check0):
        self.per_step: dict[str, list] = {k: [] for k in _KEYS}
        self._checks(check0)
        self.unresolved: list = []  # (t, relative violation) of UNRESOLVED steps
        self.topology_steps: dict[str, int] = {}
        self.topology_wall: dict[str, float] = {}  # wall time of the steps [s]
        self.topology_cpu: dict[str, float] = {}  # CPU time of the process in them [s]
        self.cond_max = 1.0
        self._t_step = 0.0
        self._c_step = 0.0

    def _checks(self, chk) -> None:
        ps = self.per_step
        ps["equilibrium_error"].append(chk.load_error)
        ps["min_pressure"].append(chk.min_pressure)
        ps["min_gap"].append(chk.min_gap)
        ps["residual"].append(chk.max_residual)

    def start_step(self) -> None:
        self._t_step = time.perf_counter()
        self._c_step = time.process_time()

    def accepted(self, name: str, chk, matrix, attempts: int, unknowns: int, solves: int):
        """Record an accepted level of topology ``name`` solved with ``matrix`` (the last
        collocation matrix, for the condition number) after ``attempts`` topologies and
        ``solves`` linear solves."""
        self.cond_max = max(self.cond_max, condition_1norm(matrix))
        self.topology_steps[name] = self.topology_steps.get(name, 0) + 1
        wall = time.perf_counter() - self._t_step
        self.topology_wall[name] = self.topology_wall.get(name, 0.0) + wall
        cpu = time.process_time() - self._c_step
        self.topology_cpu[name] = self.topology_cpu.get(name, 0.0) + cpu
        self._checks(chk)
        self.per_step["attempts"].append(attempts)
        self.per_step["unknowns"].append(unknowns)
        self.per_step["iterations"].append(solves)

    def stats(self, M: int) -> dict:
        """The per-level entries of ``Result.stats`` (``M``: the basis size).

        ``condition_max`` is the largest LAPACK 1-norm condition estimate
        (:func:`condition_1norm`) of the accepted levels' collocation matrices.
        """
        ps = self.per_step
        its = ps["iterations"]
        steps = self.topology_steps
        return {
            "unknowns": M + 1,
            "unknowns_max": int(max(ps["unknowns"], default=M + 1)),
            "radius_iterations": int(sum(its)),
            "radius_iterations_max": int(max(its, default=0)),
            "topology_steps": dict(steps),
            "topology_wall_s": dict(self.topology_wall),
            "topology_cpu_s": dict(self.topology_cpu),
            "annulus_steps": int(sum(v for k, v in steps.items() if "annul" in k)),
            "ring_steps": int(sum(v for k, v in steps.items() if "ring" in k)),
            "topology_attempts_max": int(max(ps["attempts"], default=1)),
            "unresolved_levels": [list(u) for u in self.unresolved],
            "condition_max": self.cond_max,
            "equilibrium_error": float(max(ps["equilibrium_error"])),
            "min_pressure": float(min(ps["min_pressure"])),
            "min_gap": float(min(ps["min_gap"])),
            "max_residual": float(max(ps["residual"])),
            "per_step_equilibrium_error": [float(x) for x in ps["equilibrium_error"]],
            "per_step_min_pressure": [float(x) for x in ps["min_pressure"]],
            "per_step_min_gap": [float(x) for x in ps["min_gap"]],
            "per_step_residual": [float(x) for x in ps["residual"]],
        }
