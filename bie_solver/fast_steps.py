"""Pieces of one time level of the fast scheme: the linear solve and the edge searches
(secant for a lone disk, Newton-Broyden for any region); the Hankel history state is
:mod:`bie_solver.fast_history` (re-exported here).

See :mod:`bie_solver.fast` for the design.  Everything here is dimensionless.
"""

from __future__ import annotations

import numpy as np

from .constants import BETA, C_T  # noqa: F401  (fast.py reads fs.BETA, fs.C_T)
from .errors import SolverError
from .fast_history import FAR_LADDER, THERM, XI_FAR_MIN, History  # noqa: F401  (re-exported)


def assemble_and_solve(a0, E, Tm, J, hist_w, r, load, hfar):
    """Solve the collocation system ``(E - Tm) c - (3/(8 a0)) Delta0 = rhs`` with the load
    row; returns (coefficients, Delta0, matrix)."""
    n = E.shape[0]
    A = np.zeros((n + 1, n + 1))
    rhs = np.zeros(n + 1)
    A[:n, :n] = E - Tm
    A[:n, n] = -3.0 / (8.0 * a0)
    rhs[:n] = -3.0 * r**2 / (16.0 * a0**3)
    if J is not None:
        rhs[:n] += J @ hist_w + hfar
    A[n, :n] = load
    rhs[n] = 1.0
    x = np.linalg.solve(A, rhs)
    return x[:n], x[n], A


def find_radius(step, hist_w, a_pred, slope, a_max, tol):
    """Secant iteration on the disk edge coefficient; returns (level, iterations, slope).

    The slope of the previous step starts the secant; an evaluation is accepted as soon as
    the next secant correction is below ``tol * a`` (superlinear convergence makes the
    accepted radius accurate to about that correction).  Steps are damped to a factor 2
    down / 1.5 up; a root beyond ``a_max`` (the xi grid is built for ``a <= a_max``) or
    below ``1e-9 a_max`` is a SolverError.
    """
    a1 = a_pred
    if not (0 < a1 <= a_max):
        raise SolverError(f"fast: predicted radius {a1!r} outside (0, {a_max:.3g}]")
    f1, lev1 = step.solve(a1, hist_w)
    it = 1
    if slope is None or not np.isfinite(slope) or slope == 0:
        f0, _ = step.solve(a1 * (1 - 1e-5), hist_w)
        it += 1
        slope = (f1 - f0) / (a1 * 1e-5)
    while True:
        if not np.isfinite(f1) or not np.isfinite(slope) or slope == 0:
            raise SolverError(f"fast: edge search broke down at a = {a1:.6g}")
        da = -f1 / slope
        if abs(da) <= tol * a1:
            return lev1, it, slope
        a2 = a1 + da
        # damped: at most a factor 2 down or 1.5 up per iteration, never beyond a_max
        if a2 > a_max and a1 >= a_max * (1 - 1e-12) or a1 < 1e-9 * a_max:
            raise SolverError(f"fast: edge search left (0, {a_max:.3g}] (trial a = {a2!r})")
        a2 = min(max(a2, 0.5 * a1), 1.5 * a1, a_max)
        if it >= 40:
            raise SolverError(
                f"fast: edge search did not converge (a = {a1:.6g}, edge coefficient {f1:.3g})"
            )
        f2, lev2 = step.solve(a2, hist_w)
        it += 1
        slope = (f2 - f1) / (a2 - a1)
        a1, f1, lev1 = a2, f2, lev2


def newton_broyden(
    solve,
    x0,
    jac,
    *,
    name: str,
    coords: str,
    admissible,
    region: str,
    fd_step,
    limit,
    scale,
    tol: float,
    max_iter: int,
):
    """Damped Newton-Broyden iteration on the edge coefficients ``f(x) = 0`` of a region.

    Shared by the annulus (two edges) and the disk-plus-ring (three edges) searches.  A
    finite-difference Jacobian (step ``fd_step(x)``) starts the iteration when none is
    carried over, and replaces the Broyden update whenever a step fails to reduce the
    edge coefficients; each Newton step is cut by ``limit(x, dx)`` so the edges stay
    ordered.  Converged when ``max|dx| <= tol * scale(x)``.

    Returns (level, iterations, jacobian); iterations count every call of ``solve``.
    """
    x = np.array(x0, dtype=float)
    n = x.size
    f, lev = solve(x)
    it = 1

    def fd_jacobian(x, f):
        nonlocal it
        jm = np.zeros((n, n))
        for k in range(n):
            dx = np.zeros(n)
            dx[k] = fd_step(x)
            fk, _ = solve(x + dx)
            jm[:, k] = (fk - f) / dx[k]
        it += n
        return jm

    fresh = jac is None
    if fresh:
        jac = fd_jacobian(x, f)
    while True:
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
            raise SolverError(f"fast: {name} edge search broke down at {coords} = {tuple(x)}")
        try:
            dx = -np.linalg.solve(jac, f)
        except np.linalg.LinAlgError:
            raise SolverError(f"fast: singular Jacobian in the {name} edge search") from None
        if np.max(np.abs(dx)) <= tol * scale(x):
            return lev, it, jac
        xn = x + limit(x, dx) * dx
        if not admissible(xn):
            raise SolverError(f"fast: {name} edge search left {region} (trial {tuple(xn)})")
        if it >= max_iter:
            raise SolverError(f"fast: {name} edge search did not converge at {tuple(x)}")
        fn, levn = solve(xn)
        it += 1
        if np.linalg.norm(fn) > np.linalg.norm(f) and not fresh:
            jac = fd_jacobian(x, f)  # stale Broyden model: rebuild
            fresh = True
            continue
        s = xn - x
        jac = jac + np.outer((fn - f) - jac @ s, s) / (s @ s)
        fresh = False
        x, f, lev = xn, fn, levn
