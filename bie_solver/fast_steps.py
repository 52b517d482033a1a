"""Pieces of one time level of the fast scheme: the Hankel history state, the linear
solve and the edge searches (secant for a lone disk, Newton-Broyden for any region).

See :mod:`bie_solver.fast` for the design.  Everything here is dimensionless.
"""

from __future__ import annotations

import math

import numpy as np

from . import hankel as hk
from .constants import BETA, C_T  # noqa: F401  (BETA: fast.py reads fs.BETA)
from .errors import SolverError

THERM = 8.0 * math.pi * C_T


#: the far grid (with ``far_xa``) ends at least here, for a lone disk too: the topology
#: decisions compare a disk level with the separated region it would become, and both must
#: see the current interval's short-wave heat alike.  With the disk's grid ending at
#: ``600 / a`` (a0 = 25, dt = 0.05, t = 8.95: 60) the disk showed a negative zone 0.09 wide
#: (1.5e-3 of the pressure scale) while the disk-plus-ring, on the separated regions' grid
#: (120), had no hole (Newton closed it to 0.001 and stalled); with 120 for both the run is
#: clean to t = 15
XI_FAR_MIN = 120.0


class History:
    """The xi grids, the lag-weight tables and the stored level transforms.

    The near grid ``[0, xi_near]`` carries every history term (all lag >= 1 weights vanish
    beyond ``xi_near = 6.5 / sqrt(dt)``); the far grid ``[xi_near, xi_far]`` carries only the
    current interval, whose weight decays like ``1/(2 xi^2)``.  The far part of the implicit
    operator is evaluated once per step at the predicted contact region (its change over the
    few trial radii is below 1e-8 relative), so the trials cost only the near grid.
    """

    def __init__(
        self, a0, dt, nsteps, xi_near, xi_far, panel, want_temperature, far_panel=5.0, far_xa=None
    ):
        self.far_panel = far_panel
        self.xi, self.wq = hk.xi_grid(xi_near, panel)
        self.panel = panel
        self.C, self.B = hk.lag_weights(self.xi, dt, nsteps, "erfc")
        self.cut = hk.cutoffs(self.C)
        self.wxa = self.wq * self.xi * self.C[0] * THERM  # current-interval factor
        self.dt, self.xi_near, self.xi_far = dt, xi_near, xi_far
        self.far_xa = far_xa
        self.want_T = want_temperature
        if want_temperature:
            self.Ce, self.Be = hk.lag_weights(self.xi, dt, nsteps, "erf")
            self.cute = hk.cutoffs(self.Ce)
        self.P = np.zeros((nsteps + 1, self.xi.size))
        self._hist_n, self._hist_sum = -1, None
        self.set_far(a0)

    def set_far(self, a, prev=None, xi_far=None):
        """Far grid for the current outer radius: only the current interval lives there
        (its right hat ``A0 ~ 1/(2 xi^2)`` on the new level, its left hat on ``prev``, the
        level before; older intervals are below 1e-18), so the panel follows ``a``; with
        ``far_xa`` the grid also ends at ``max(XI_FAR_MIN, far_xa / a)`` (the grid is empty
        below ``xi_near``) (oscillation ``cos(xi (r + s))``, ``r + s <= 2.5 a``: a panel of
        ``5/a`` holds two periods, well inside what 10 Gauss points integrate)."""
        xi_far = self.xi_far if xi_far is None else min(xi_far, self.xi_far)
        if self.far_xa is not None:
            # the far part's truncation error in a(t) is a function of xi_far * a (a lone
            # disk's transforms are functions of a xi), so a large disk could take a shorter
            # grid; the topology decisions need XI_FAR_MIN (above)
            xi_far = min(xi_far, max(XI_FAR_MIN, self.far_xa / a))
        if xi_far > self.xi_near:
            self.xf, self.wf = hk.xi_grid(xi_far, self.far_panel / a, start=self.xi_near)
        else:
            self.xf, self.wf = np.zeros(0), np.zeros(0)
        E0, E1 = hk.erfc_moments(self.xf, self.dt)
        self.wxaf = self.wf * self.xf * (E0 - E1 / self.dt) * THERM
        self.wxbf = self.wf * self.xf * (E1 / self.dt) * THERM
        if self.want_T:
            G0, G1 = hk.erf_moments(self.xf, self.dt)
            self.Cef, self.Bef = G0 - G1 / self.dt, G1 / self.dt
        self.Pf = np.zeros(self.xf.size)
        self.Pf_prev = prev.transform(self.xf) if prev is not None else np.zeros(self.xf.size)

    def far_prev_disp(self, r):
        """Far-grid thermal displacement at ``r`` of the previous level (left hat)."""
        if not self.xf.size:
            return np.zeros(np.size(r))
        return hk.j0_outer(r, self.xf) @ (self.wxbf * self.Pf_prev)

    def _history(self, n):
        """``hk.history`` of level ``n`` (levels ``0 .. n-1``), kept for the level's
        checks: the trials of step ``n`` only write ``P[n]``, so the sum computed for the
        step's right-hand side is the one :meth:`displacement` needs (bit for bit)."""
        if self._hist_n != n:
            self._hist_sum = hk.history(self.C, self.B, self.cut, self.P, n)
            self._hist_n = n
        return self._hist_sum

    def hist_disp_weights(self, n):
        """xi-quadrature factor of the part of u_T(t_n) known before level n is solved."""
        return THERM * self.wq * self.xi * self._history(n)

    def store(self, n, level):
        """Record level ``n`` (a trial or the accepted one) in the transforms."""
        Phi = level.Phi if level.Phi is not None else level.transform_matrix(self.xi)
        level.Phi = Phi
        self.P[n] = Phi @ level.coef
        if n < self._hist_n:  # an earlier level rewritten: the kept sum is stale
            self._hist_n = -1
        if self.xf.size:
            self.Pf = level.transform(self.xf)

    def temperature(self, n, radii):
        J = hk.history(self.Ce, self.Be, self.cute, self.P, n) + self.Ce[0] * self.P[n]
        near = hk.j0_outer(radii, self.xi) @ (self.wq * J)
        far = hk.j0_outer(radii, self.xf) @ (
            self.wf * (self.Cef * self.Pf + self.Bef * self.Pf_prev)
        )
        return (8.0 / 3.0) * (near + far)

    def displacement(self, r, n):
        """Thermal displacement u_T(r, t_n) from all stored levels (level n included)."""
        H = self._history(n) + self.C[0] * self.P[n]
        near = hk.j0_outer(r, self.xi) @ (self.wq * self.xi * H)
        far = hk.j0_outer(r, self.xf) @ (self.wxaf * self.Pf + self.wxbf * self.Pf_prev)
        return THERM * near + far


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
