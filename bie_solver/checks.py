"""Run-time checks shared by every scheme: conditioning bound and a-posteriori dt error.

``CONDITION_BOUND`` is the documented bound on the 2-norm condition number of the
per-step collocation systems (rings + ``Delta0``).  Measured over the stress grid
(a0 in [0.3, 50], rings 4..400) the paper scheme stays below 6e4 and the fast scheme below
1e5; above 1e10 the solution of a step carries fewer than ~6 significant digits in double
precision, which is no longer enough for the 1e-12 equilibrium and the gap checks, so
:func:`bie_solver.solve` warns (``RuntimeWarning`` naming the condition number).
"""

from __future__ import annotations

import warnings

import numpy as np

from .errors import SolverError

#: documented bound on the condition number of a step system
CONDITION_BOUND: float = 1e10

#: design order in time of each scheme (used by the a-posteriori dt error estimate)
TIME_ORDER: dict[str, int] = {"paper": 1, "fast": 2}


def warn_if_ill_conditioned(stats: dict, method: str, bound: float = CONDITION_BOUND) -> None:
    """Warn when ``stats['condition_max']`` exceeds ``bound``."""
    cond = float(stats.get("condition_max", np.nan))
    if np.isfinite(cond) and cond > bound:
        warnings.warn(
            f"bie_solver[{method}]: condition number of a step system reached "
            f"{cond:.3g} > bound {bound:.3g}; results may have lost accuracy "
            f"(reduce rings or check a0)",
            RuntimeWarning,
            stacklevel=3,
        )
    elif not np.isfinite(cond) and "condition_max" in stats:
        raise SolverError(
            f"bie_solver[{method}]: condition number of a step system is "
            f"not finite ({cond}); the step systems are singular"
        )


def _on_common_levels(fine, coarse) -> np.ndarray:
    """|a_fine - a_coarse| on the time levels of ``coarse`` (which ``fine`` contains)."""
    tc = np.asarray(coarse.t)
    tf = np.asarray(fine.t)
    idx = np.clip(np.searchsorted(tf, tc), 0, len(tf) - 1)
    ok = np.abs(tf[idx] - tc) <= 1e-9 * max(1.0, tc[-1])
    if not np.any(ok):
        raise SolverError("dt error estimate: the companion runs share no time level")
    out = np.full(len(tc), np.nan)
    out[ok] = np.abs(np.asarray(fine.a)[idx[ok]] - np.asarray(coarse.a)[ok])
    return out


#: safety factor on the Richardson estimate (the observed order is a global fit)
SAFETY: float = 1.25


def dt_error_estimate(fine, coarse, coarser, order: int) -> tuple[float, float]:
    """Estimated max relative error of ``fine.a`` from companion runs at 2 dt and 4 dt.

    Richardson with the observed order: ``p = log2(max|a_2dt - a_4dt| / max|a_dt - a_2dt|)``
    less half an order of margin, clamped to ``[1, order]`` (the square-root initial layer lowers
    the order on short
    spans below the design order), then ``err ~ SAFETY max|a_dt - a_2dt| / (2^p - 1)``.

    Returns
    -------
    (estimate, p) : tuple of float
    """
    d12 = _on_common_levels(fine, coarse)
    d24 = _on_common_levels(coarse, coarser)
    m12, m24 = np.nanmax(d12), np.nanmax(d24)
    if m12 > 0 and m24 > 0:
        # half an order of margin: the coarsest companion (4 dt) sits in the pre-asymptotic
        # range first, and over-reading the order under-reads the error
        p = float(np.clip(np.log2(m24 / m12) - 0.5, 1.0, order))
    else:
        p = 1.0
    est = SAFETY * m12 / (2.0**p - 1.0) / float(np.max(np.abs(fine.a)))
    return float(est), p
