"""The Hankel-space history of the fast scheme: xi grids, lag weights, stored transforms.

The near grid ``[0, xi_near]`` carries every history term (all lag >= 1 weights vanish
beyond ``xi_near = 6.5 / sqrt(dt)``); the far grid ``[xi_near, xi_far]`` carries only the
current interval, whose weight decays like ``1/(2 xi^2)``.

The near grid follows the contact region.  Its panel must resolve ``cos(xi (r + s))`` for
the radii ``r`` where the displacement is read and the radii ``s`` of the levels whose
transforms are summed.  At ``t = 0`` that is the Hertz disk, but the region shrinks to a
fraction of ``a0`` (a0 = 20: to 8.5 when the ring separates, to 1 by t = 15), while a grid
sized for ``a0`` would keep every node to the end.  A level's weight at lag ``L`` vanishes
beyond ``xi^2 L dt = 41.4``, so the upper part of the grid only ever sums the last few
levels: ``[xi_near/2, xi_near]`` the last 4 at the default step, ``[xi_near/4, xi_near/2]``
the last 16.  The grid is therefore cut into parts at ``xi_near / 2^k``
(:data:`N_SPLITS`); each part above the lowest has its own panel, sized for the largest
region among the levels it can see, and is re-gridded (its nodes, lag weights and those
levels' transforms computed anew) when that panel may grow by :data:`COARSEN` or must
shrink.  Before the first re-grid the parts are slices of the uniform grid (the same nodes
and weights; the lag tables, computed per part, agree to round-off), so a run whose region
does not shrink is the one on the uniform grid.
"""

from __future__ import annotations

import math

import numpy as np

from . import hankel as hk
from .constants import C_T

THERM = 8.0 * math.pi * C_T

#: the far grid (with ``far_xa``) ends at least here, for a lone disk too: the topology
#: decisions compare a disk level with the separated region it would become, and both must
#: see the current interval's short-wave heat alike.  With the disk's grid ending at
#: ``600 / a`` (a0 = 25, dt = 0.05, t = 8.95: 60) the disk showed a negative zone 0.09 wide
#: (1.5e-3 of the pressure scale) while the disk-plus-ring, on the separated regions' grid
#: (120), had no hole (Newton closed it to 0.001 and stalled); with 120 for both the run is
#: clean to t = 15
XI_FAR_MIN = 120.0
#: ratio of consecutive outer radii whose far grids are distinct (:meth:`History.set_far`):
#: the grid's panels are at most 4.4% finer than ``a`` asks, and the shortened grid of a
#: large disk ends at most 4.4% later
FAR_LADDER = 2.0 ** (1.0 / 16.0)
#: the near grid is cut at ``xi_near / 2^k``, k = 1 .. N_SPLITS; the lowest part (which
#: sums every level) keeps its panel, the others follow the region
N_SPLITS = 3
#: a part is re-gridded coarser once it has this many times the panels it needs
COARSEN = 1.25
#: panel times the oscillation extent ``max(r + s)``, as for the uniform grid
#: (``fast.make_stepper``: ``12 / (a0 + r_max)``, two periods per 10-point panel)
PANEL_EXTENT = 12.0
#: room for the outer edge to grow in the step before the next check (it moves by far less
#: than 1% per step; a new contact outside it is re-gridded for at the next step)
EDGE_ROOM = 1.05
#: gap checks reach 1.5 times the outer edge (``fast_checks.RHO_GAP``)
CHECK_REACH = 1.5


def current_weights(xi, w, dt):
    """Quadrature factors ``(right hat, left hat)`` of the current interval's thermal
    displacement on a grid ``(xi, w)``: ``w xi (E0 - E1/dt)`` and ``w xi E1/dt``, times
    :data:`THERM` (``hk.erfc_moments``)."""
    E0, E1 = hk.erfc_moments(xi, dt)
    return w * xi * (E0 - E1 / dt) * THERM, w * xi * (E1 / dt) * THERM


class _Part:
    """One xi range ``[lo, hi]`` of the near grid: nodes, weights, lag tables and the
    stored transforms."""

    def __init__(self, lo, hi, xi, wq, dt, nsteps, want_T):
        self.lo, self.hi, self.xi, self.wq = lo, hi, xi, wq
        self.npan = xi.size // hk.XI_ORDER
        self.panel = (hi - lo) / self.npan
        self.C, self.B = hk.lag_weights(xi, dt, nsteps, "erfc")
        self.cut = hk.cutoffs(self.C)
        if want_T:
            self.Ce, self.Be = hk.lag_weights(xi, dt, nsteps, "erf")
            self.cute = hk.cutoffs(self.Ce)
        lags = np.flatnonzero(self.cut)
        #: largest lag with a nonzero weight: the part reads levels n - window - 1 .. n
        self.window = int(lags[-1]) if lags.size else 0
        self.P = np.zeros((nsteps + 1, xi.size))


class History:
    """The xi grids, the lag-weight tables and the stored level transforms.

    The far part of the implicit operator is evaluated once per step at the predicted
    contact region (its change over the few trial radii is below 1e-8 relative), so the
    trials cost only the near grid.  ``r_resolve`` is the largest radius, besides the
    contact region's own (and its gap checks), at which the displacement or the temperature
    is read (the temperature radii, the field writer's grid); ``adapt = False`` keeps the
    uniform near grid.
    """

    def __init__(
        self,
        a0,
        dt,
        nsteps,
        xi_near,
        xi_far,
        panel,
        want_temperature,
        far_panel=5.0,
        far_xa=None,
        r_resolve=0.0,
        adapt=True,
    ):
        self.far_panel = far_panel
        self.dt, self.nsteps, self.xi_near, self.xi_far = dt, nsteps, xi_near, xi_far
        self.far_xa = far_xa
        self.want_T = want_temperature
        self.r_resolve, self.adaptive = float(r_resolve), bool(adapt)
        self.parts = self._initial_parts(xi_near, panel)
        #: changes whenever the near grid does (a level's ``Phi`` is valid for one id)
        self.grid_id = 0
        self.uniform_panel = self.parts[0].panel  # the panel xi_grid made of ``panel``
        self._concat()
        self.parts_initial_nodes = self.xi.size
        self.outer = np.zeros(nsteps + 1)  # outer edge of every stored level
        self._levels: dict = {}  # the stored levels a re-grid may need, by index
        self._keep = max(p.window for p in self.parts[1:]) + 1 if len(self.parts) > 1 else 0
        self.regrids = 0
        self._hist_n, self._hist_sum = -1, None
        self._far_key = None
        self._far_of = (None, None, None)  # (grid key, level, its far transform)
        self.set_far(a0)

    # ----------------------------------------------------------------------- far grid
    def set_far(self, a, prev=None, xi_far=None):
        """Far grid for the current outer radius: only the current interval lives there
        (its right hat ``A0 ~ 1/(2 xi^2)`` on the new level, its left hat on ``prev``, the
        level before; older intervals are below 1e-18), so the panel follows ``a``; with
        ``far_xa`` the grid also ends at ``max(XI_FAR_MIN, far_xa / a)`` (the grid is empty
        below ``xi_near``) (oscillation ``cos(xi (r + s))``, ``r + s <= 2.5 a``: a panel of
        ``5/a`` holds two periods, well inside what 10 Gauss points integrate).

        ``a`` is read off the geometric ladder :data:`FAR_LADDER`: the panel is that of the
        rung above ``a`` (a little finer) and the end that of the rung below (a little
        later), so that consecutive steps share one grid and the previous level's far
        transform, computed when it was stored, is not computed again."""
        k = math.ceil(math.log(a) / math.log(FAR_LADDER) - 1e-9)
        a_hi = FAR_LADDER**k
        xi_far = self.xi_far if xi_far is None else min(xi_far, self.xi_far)
        if self.far_xa is not None:
            # the far part's truncation error in a(t) is a function of xi_far * a (a lone
            # disk's transforms are functions of a xi), so a large disk could take a shorter
            # grid; the topology decisions need XI_FAR_MIN (above)
            xi_far = min(xi_far, max(XI_FAR_MIN, self.far_xa * FAR_LADDER / a_hi))
        if (xi_far, a_hi) != self._far_key:
            self._far_key = (xi_far, a_hi)
            self._build_far(xi_far, self.far_panel / a_hi)
        self.Pf = np.zeros(self.xf.size)
        self.Pf_prev = self._far_transform(prev)

    def _build_far(self, xi_far, panel):
        if xi_far > self.xi_near:
            self.xf, self.wf = hk.xi_grid(xi_far, panel, start=self.xi_near)
        else:
            self.xf, self.wf = np.zeros(0), np.zeros(0)
        self.wxaf, self.wxbf = current_weights(self.xf, self.wf, self.dt)
        if self.want_T:
            G0, G1 = hk.erf_moments(self.xf, self.dt)
            self.Cef, self.Bef = G0 - G1 / self.dt, G1 / self.dt

    def _far_transform(self, level):
        """``level``'s transform on the far grid: the one :meth:`store` kept when the level
        was stored on this grid (bit for bit the same), else computed."""
        if level is None:
            return np.zeros(self.xf.size)
        key, stored, Pf = self._far_of
        if key == self._far_key and stored is level:
            return Pf
        return level.transform(self.xf)

    # ---------------------------------------------------------------------- near grid
    def _initial_parts(self, xi_near, panel) -> list[_Part]:
        """Slices of the uniform grid ``hk.xi_grid(xi_near, panel)`` at panel edges near
        ``xi_near / 2^k``, lowest first."""
        xi, wq = hk.xi_grid(xi_near, panel)
        npan = xi.size // hk.XI_ORDER
        cuts = sorted({int(round(npan / 2**k)) for k in range(1, N_SPLITS + 1)} - {0, npan})
        bounds = [0, *cuts, npan]
        edges = np.linspace(0.0, xi_near, npan + 1)  # the panel edges of hk.xi_grid
        o = hk.XI_ORDER
        return [
            self._part(edges[i], edges[j], xi[o * i : o * j], wq[o * i : o * j])
            for i, j in zip(bounds[:-1], bounds[1:])
        ]

    def _part(self, lo, hi, xi, wq) -> _Part:
        return _Part(lo, hi, xi, wq, self.dt, self.nsteps, self.want_T)

    def _concat(self) -> None:
        self.xi = np.concatenate([p.xi for p in self.parts])
        self.wq = np.concatenate([p.wq for p in self.parts])
        self.C0 = np.concatenate([p.C[0] for p in self.parts])
        self.wxa = self.wq * self.xi * self.C0 * THERM  # current-interval factor
        if self.want_T:
            self.Ce0 = np.concatenate([p.Ce[0] for p in self.parts])
        self._hist_n = -1
        self.grid_id += 1

    def adapt(self, n: int, a_last: float) -> int:
        """Before level ``n`` is solved: re-grid the parts whose panel no longer fits the
        levels they sum (``a_last``: the outer edge of level ``n - 1``).  Returns the
        number of parts re-gridded."""
        if not self.adaptive:
            return 0
        a_now = EDGE_ROOM * a_last
        reach = max(CHECK_REACH * a_now, self.r_resolve)
        done = 0
        for k in range(1, len(self.parts)):
            part = self.parts[k]
            s_max = max(float(np.max(self.outer[max(0, n - part.window - 1) : n])), a_now)
            panel = max(PANEL_EXTENT / (s_max + reach), self.uniform_panel)  # never finer
            need = math.ceil((part.hi - part.lo) / panel - 1e-6)  # panels the part needs
            if need > part.npan or part.npan >= COARSEN * need:
                self._regrid(k, need, n)
                done += 1
        if done:
            self._concat()
            self.regrids += done
        return done

    def _regrid(self, k: int, npan: int, n: int) -> None:
        """Part ``k`` on ``npan`` panels, with the transforms of the levels its new lag
        tables read from level ``n`` on."""
        old = self.parts[k]
        xi, wq = hk.xi_grid(old.hi, (old.hi - old.lo) / npan, start=old.lo, panels=npan)
        new = self._part(old.lo, old.hi, xi, wq)
        for m in range(max(0, n - new.window - 1), n):
            new.P[m] = self._levels[m].transform(xi)
        self.parts[k] = new

    def _row(self, n: int) -> np.ndarray:
        return np.concatenate([p.P[n] for p in self.parts])

    def _history(self, n):
        """``hk.history`` of level ``n`` (levels ``0 .. n-1``), kept for the level's
        checks: the trials of step ``n`` only write ``P[n]``, so the sum computed for the
        step's right-hand side is the one :meth:`displacement` needs (bit for bit)."""
        if self._hist_n != n:
            self._hist_sum = np.concatenate(
                [hk.history(p.C, p.B, p.cut, p.P, n) for p in self.parts]
            )
            self._hist_n = n
        return self._hist_sum

    def hist_disp_weights(self, n):
        """xi-quadrature factor of the part of u_T(t_n) known before level n is solved."""
        return THERM * self.wq * self.xi * self._history(n)

    def store(self, n, level):
        """Record level ``n`` (a trial or the accepted one) in the transforms."""
        fresh = level.Phi is not None and level.phi_grid == self.grid_id
        Phi = level.Phi if fresh else level.transform_matrix(self.xi)
        level.Phi, level.phi_grid = Phi, self.grid_id
        row = Phi @ level.coef
        start = 0
        for p in self.parts:
            p.P[n] = row[start : start + p.xi.size]
            start += p.xi.size
        self.outer[n] = level.a
        if self._keep:
            self._levels[n] = level
            # a re-grid reads the kept levels' transforms from their blocks, never their
            # near-grid matrices, which would hold ~58 levels' worth (0.5 GB at a0 = 50)
            for m in list(self._levels):
                if m < n - self._keep:
                    del self._levels[m]
                elif m < n:
                    self._levels[m].Phi = None
        if n < self._hist_n:  # an earlier level rewritten: the kept sum is stale
            self._hist_n = -1
        if self.xf.size:
            self.Pf = level.transform(self.xf)
            self._far_of = (self._far_key, level, self.Pf)

    def temperature(self, n, radii):
        J = np.concatenate([hk.history(p.Ce, p.Be, p.cute, p.P, n) for p in self.parts])
        J += self.Ce0 * self._row(n)
        near = hk.j0_outer(radii, self.xi) @ (self.wq * J)
        far = hk.j0_outer(radii, self.xf) @ (
            self.wf * (self.Cef * self.Pf + self.Bef * self.Pf_prev)
        )
        return (8.0 / 3.0) * (near + far)

    def displacement(self, r, n):
        """Thermal displacement u_T(r, t_n) from all stored levels (level n included)."""
        H = self._history(n) + self.C0 * self._row(n)
        near = hk.j0_outer(r, self.xi) @ (self.wq * self.xi * H)
        far = hk.j0_outer(r, self.xf) @ (self.wxaf * self.Pf + self.wxbf * self.Pf_prev)
        return THERM * near + far
