"""What the coupled stepper returns: the solution at one output level (:class:`State`) and
what one step found (:class:`StepRecord`); ``fem_reference.stepper`` re-exports both."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .regions import Region


class State(NamedTuple):
    """The coupled solution at one output level.

    Attributes
    ----------
    step : int
        Output step index n (0: the isothermal Hertz state at t = 0).
    t : float
        Time ``n dt`` [s].
    lam : ndarray
        Nodal contact forces of the candidates [N].
    delta : float
        Approach of the flat [m].
    active : ndarray of bool
        Active set.
    gap : ndarray
        Gaps [m] (0 at active nodes).
    T : ndarray
        Temperature dofs [K].
    region : tuple of (float, float)
        Contact region (``contact.region``) [m].
    """

    step: int
    t: float
    lam: np.ndarray
    delta: float
    active: np.ndarray
    gap: np.ndarray
    T: np.ndarray
    region: Region

    @property
    def a(self) -> float:
        """Outer contact radius [m]."""
        return self.region[-1][1]

    @property
    def b(self) -> float:
        """Inner contact radius [m] (0 while the centre is in contact)."""
        return self.region[0][0]


class StepRecord(NamedTuple):
    """What one :meth:`CoupledStepper.step` found.

    Attributes
    ----------
    state : State
        The new level.
    events : list of (float, str, float)
        Region changes since the previous level, ``(t [s], kind, r [m])``, timed inside
        the step (``regions.EventLog``).
    iterations : int
        Active-set iterations of the step (its start sub-steps included).
    contact_problems : int
        Contact problems solved (1, or the number of start sub-steps).
    """

    state: State
    events: list
    iterations: int
    contact_problems: int
