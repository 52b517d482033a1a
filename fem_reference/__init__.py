"""Axisymmetric finite-element reference model (SI units) on scikit-fem.

Independent of ``bie_solver``: it computes its own scales (Hertz radius, a_cr, T0) from the
SI inputs.  ``solve(Parameters(...), t_end, level=2)`` returns a :class:`Result`.

Method (details in the module docstrings):

* truncated half-space ``0 <= r, z <= max(300 a_hertz, 10 sqrt(k t_end))``, graded
  tensor-product mesh of biquadratic quadrilaterals (``mesh``), ``level`` halves every
  element; with frictional heating the contact zone gets two extra radial bisections
  (``model.R_EXTRA``), because the contact radius is resolved by the radial node spacing;
* heat: BDF3 (the default), BDF2 or backward Euler (``TIME_SCHEMES``); the first three output
  steps are covered by eight equal sub-steps each (Euler start, then BDF2, or the scheme if
  it is lower), because the temperature grows
  like sqrt(t) from the switch-on of the flux (``heat.step_plan``); far boundaries at
  T = 0; frictional power ``f V lambda_j`` at contact node j (``heat``);
* elasticity: biquadratic displacement, thermal strain ``alpha T``, ``u_r = 0`` on the axis,
  far boundaries clamped (``elasticity``);
* contact: nodal forces as multipliers, primal-dual active set with the approach as
  unknown and the total force as constraint, every step reduced to back-substitutions
  plus a dense problem on the contact candidates (``stepper``, ``contact``); the radius is
  placed inside the element from the local square-root / three-halves edge solution; a
  cycling active set falls back to one node at a time;
* contact regions of any shape: one interval per run of active nodes
  (``Result.regions``), and the changes between levels classified and timed inside the
  step (``stats["events"]``, ``regions``);
* time loop: ``solve`` drives a ``stepper.CoupledStepper`` (``step()`` advances one output
  level and returns its state, region, events and counters) built on a ``setup.Setup``
  (mesh, factorisations, unit responses); ``progress(step, t, a)`` after every step; at
  most ``MAX_STEPS`` steps;
* robustness: condition estimates in ``stats["condition_max"]`` with a RuntimeWarning above
  ``solver.CONDITION_BOUND``; ``solve(..., rtol=)`` asks for a max relative time-step error
  of a(t), estimated from companion runs at 2 dt and 4 dt by Richardson at the observed
  order (``dterror``), as in ``bie_solver``.
"""

from .errors import InputError, SolverError
from .heat import DEFAULT_SCHEME, TIME_SCHEMES
from .inputs import MAX_STEPS
from .parameters import BETA, Parameters
from .result import Result, Stats
from .setup import Setup
from .solver import solve
from .stepper import CoupledStepper, State, StepRecord

__all__ = [
    "BETA",
    "DEFAULT_SCHEME",
    "MAX_STEPS",
    "TIME_SCHEMES",
    "CoupledStepper",
    "InputError",
    "Parameters",
    "Result",
    "Setup",
    "SolverError",
    "State",
    "Stats",
    "StepRecord",
    "solve",
]
