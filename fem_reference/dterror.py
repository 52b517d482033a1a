"""A-posteriori estimate of the time-step error of a(t): ``solve(..., rtol=)``.

The meaning is the one of ``bie_solver``'s ``rtol`` (its own copy here: the two packages
never import each other): the requested max relative error of a(t) due to the time step,
estimated from companion runs at 2 dt and 4 dt on the same mesh by Richardson extrapolation
at the observed order.  The companions reuse the main run's :class:`~.setup.Setup` (mesh,
elasticity factorisation, unit responses), so they cost their heat factorisations and their
steps only.
"""

from __future__ import annotations

import numpy as np

from .errors import SolverError
from .setup import Setup
from .stepper import CoupledStepper

#: upper bound of the order p used for a(t) per scheme.  The heat field is second order
#: with BDF2, but a(t) follows the active set, which changes inside steps, so its observed
#: order is erratic and about 1: a0 = 5, level 0, t in [0, 2] against dt = 0.003125
#: (units a_cr^2/k): true errors 4.0e-3, 2.0e-3, 6.4e-4, 6.1e-4, 1.5e-4 at dt = 0.2 ...
#: 0.0125 (ratios 2.0, 3.2, 1.05, 4.0); orders observed from dt, 2 dt, 4 dt: 1.00, 1.61,
#: -0.09 at dt = 0.05, 0.025, 0.0125.  An order above 1 under-reads the error where a
#: ratio falls to 1 (earlier measurement at t = 1: p = 2 under-estimates by 2.5 x)
DT_ERROR_ORDER = {"bdf2": 1, "bdf3": 1, "backward_euler": 1}
#: safety factor on the Richardson estimate (the observed order is a global fit), as in
#: bie_solver
SAFETY = 1.25
#: fewest steps that give the 4 dt companion one step of its own
MIN_STEPS = 4


def check_steps(n_steps: int, dt: float) -> None:
    """Refuse an ``rtol`` run too short for the companions, before any work is done.

    Raises
    ------
    SolverError
        Fewer than :data:`MIN_STEPS` steps (names dt).
    """
    if n_steps < MIN_STEPS:
        raise SolverError(
            f"dt = {dt:.4g} s gives {n_steps} step(s); rtol needs at least "
            f"{MIN_STEPS} for its companion runs at 2 dt and 4 dt"
        )


def companion(
    setup: Setup, scheme: str, n_steps: int, dt: float, factor: int, max_iterations: int
) -> tuple[np.ndarray, CoupledStepper]:
    """a(t) [m] of the run at ``factor dt`` over ``n_steps // factor`` steps, and its stepper.

    Raises
    ------
    SolverError
        The companion failed (names dt and the factor).
    """
    try:
        st = CoupledStepper(setup, scheme, n_steps // factor, factor * dt, max_iterations)
        a = [st.state.a]
        while st.status == "running":
            a.append(st.step().state.a)
    except SolverError as exc:
        raise SolverError(
            f"dt = {dt:.4g} s: the rtol companion run at {factor} dt failed: {exc}"
        ) from None
    return np.asarray(a), st


def _max_difference(fine: np.ndarray, coarse: np.ndarray) -> float:
    """max |fine - coarse| on the coarse levels (every second fine level)."""
    return float(np.max(np.abs(fine[0 : 2 * (coarse.size - 1) + 1 : 2] - coarse)))


def estimate(a: np.ndarray, a2: np.ndarray, a4: np.ndarray, order: int) -> tuple[float, float]:
    """Estimated max relative error of ``a`` from the companions at 2 dt and 4 dt.

    Richardson with the observed order: ``p = log2(max|a_2dt - a_4dt| / max|a_dt - a_2dt|)``
    less half an order of margin, clamped to ``[1, order]``, then
    ``err ~ SAFETY max|a_dt - a_2dt| / ((2^p - 1) max|a_dt|)``.

    Parameters
    ----------
    a, a2, a4 : ndarray
        a(t) [m] at the levels of the runs at dt, 2 dt and 4 dt (from t = 0).
    order : int
        Upper bound of p (:data:`DT_ERROR_ORDER`).

    Returns
    -------
    (estimate, p) : tuple of float
    """
    m12, m24 = _max_difference(a, a2), _max_difference(a2, a4)
    if m12 > 0 and m24 > 0:
        # half an order of margin: the 4 dt companion is the first to leave the asymptotic
        # range, and over-reading the order under-reads the error
        p = float(np.clip(np.log2(m24 / m12) - 0.5, 1.0, order))
    else:
        p = 1.0
    return float(SAFETY * m12 / (2.0**p - 1.0) / np.max(np.abs(a))), p
