"""The fast scheme's stepper: one level per :meth:`FastStepper.step`, the topology search
inside the step and the constants of that search (design: :mod:`bie_solver.fast` and
(docs/methods.md, "Events inside a step"))."""

from __future__ import annotations

import math

import numpy as np

from . import fast_disk as fd
from . import fast_events as ev
from . import fast_steps as fs
from . import fast_tracks as tr
from .errors import SolverError
from .fast_blocks import AnnulusBlock, DiskBlock
from .fast_checks import check_level
from .fast_log import StepLog
from .fast_region import RegionLevel, RegionSystem, find_edges
from .regions import classify, make_region, topology

#: basis sizes the fast scheme accepts (``rings``)
MIN_M, MAX_M = 2, 80
#: functions added to the basis when a step of a ``rings=None`` run cannot resolve its
#: contact region (the region cycles, or no topology is admissible): the step is solved
#: again with ``M + RING_INCREMENT`` and the run keeps the larger basis (a closing hole at
#: a0 = 50, dt = 0.05, t = 13.55: each topology violated by 1.2e-3 of the pressure scale
#: with 40 functions; with 48 the step is admissible and the hole merges at the next step)
RING_INCREMENT = 8
#: topology changes tried within one step before giving up
MAX_ATTEMPTS = 8
#: accepted levels an interval born at an event counts as young: when a widened hole
#: converges back to the same root, a young interval beside it is taken to vanish
YOUNG_LEVELS = 3
#: Resolution limit of a separation.  Just after a ring separates next to a disk edge the
#: gap is narrower than the disk basis resolves near its edge (about ``a / (2 M^2)``): the
#: disk then pulls by a hair (measured: -1.5e-4 of the pressure scale, a0 = 30, dt =
#: 0.005) and the disk-plus-ring solution pulls by a hair next to the gap, each
#: topology sending the step to the other.  Such a step accepts the candidate that
#: violates least, if by at most this fraction of the scale (pressure 3/(2 pi a^2), gap
#: 3/(8 a0)), and records it in ``stats["unresolved_levels"]``; the gap then widens like
#: sqrt(t - t_e) and the following steps resolve it.
UNRESOLVED = 1e-3


class FastStepper:
    """Stepper of the fast scheme (see :mod:`bie_solver.stepping` for the contract).

    ``state`` a test can inspect: ``n``, ``t``, ``level`` (the accepted
    :class:`~bie_solver.fast_region.RegionLevel`), ``check`` (its
    :class:`~bie_solver.fast_checks.LevelCheck`), ``tracks`` (edge histories) and
    ``events`` (located in the last step).
    """

    def __init__(
        self,
        a0: float,
        t_end: float,
        dt: float,
        M: int,
        radii: tuple,
        thermal: bool,
        xi_near: float,
        xi_far: float,
        xi_panel: float,
        far_panel: float,
        tol: float,
        far_xa: float | None = None,
        grow_rings: bool = False,
        r_resolve: float = 0.0,
        adapt_grid: bool = True,
    ):
        self.a0, self.dt, self.thermal, self.tol = a0, dt, thermal, tol
        self.grow_rings = grow_rings
        self.ring_increases: list = []  # (t, M) of every basis enlargement (RING_INCREMENT)
        self.nsteps = max(1, int(round(t_end / dt)))
        self.a_max = 1.5 * a0
        self.hist = fs.History(
            a0,
            dt,
            self.nsteps,
            xi_near,
            max(xi_far, xi_near),
            xi_panel,
            bool(radii),
            far_panel,
            far_xa,
            r_resolve=max([r_resolve, *radii]),
            adapt=adapt_grid,
        )
        self.use_basis(M)
        self._systems: dict = {}
        Phi = a0 * a0 * fd.transform(M, a0 * self.hist.xi)
        self.level = RegionLevel(
            True,
            np.array([a0]),
            [fd.hertz_coefficients(a0, M)],
            1.0,
            Phi,
            [self.disk],
            self.hist.grid_id,
        )
        self.hist.store(0, self.level)
        self.check = check_level(self.level, a0, self.hist, 0, False)
        self.n, self.t = 0, 0.0
        self.tracks = [ev.Track([a0], [0.0])]
        self.older = None  # edges of level n-1 (same topology) or None
        self.carry = None  # secant slope / Jacobian of the topology
        self.events: list = []
        self.log = StepLog(self.check)

    # ------------------------------------------------------------------ pieces of a step
    def system(self, central: bool, K: int) -> RegionSystem:
        key = (central, K, self.M)  # systems of a smaller basis keep their solve counts
        if key not in self._systems:
            self._systems[key] = RegionSystem(
                self.a0, self.M, self.hist, self.thermal, central, K, self.disk, self.annulus
            )
        return self._systems[key]

    def _predicted_trial(self, t_n: float) -> ev.Trial:
        lev = self.level
        x = np.array(
            [
                tr.predict_edge(track, t_n, k == len(self.tracks) - 1)
                for k, track in enumerate(self.tracks)
            ]
        )
        a_last = lev.edges[-1]
        # kept within [0.5, 1.2] x the last radius (large dt)
        x[-1] = min(max(x[-1], 0.5 * a_last), 1.2 * a_last, self.a_max)
        if not (np.all(np.diff(x) > 0) and x[0] > 0):
            x = lev.edges.copy()
        return ev.Trial(lev.central, x, list(self.tracks), fresh=False)

    def _solve(self, trial: ev.Trial, hist_w, edges: list | None = None):
        """Converged level on the trial's topology, or (None, reason); ``edges``: start
        edges to use instead of the trial's own (``fast_events.wider_starts``)."""
        sysm = self.system(trial.central, trial.K)
        starts = [(trial.x, None if trial.fresh else self.carry)]
        if not trial.fresh:  # a stale carried model: restart from level n-1
            starts.append((self.level.edges.copy(), None))
        if edges is not None:
            starts = [(x, None) for x in edges]
        why = ""
        for x0, carry in starts:
            if not (x0[0] > 0 and np.all(np.diff(x0) > 0) and x0[-1] <= self.a_max):
                why = f"start {tuple(np.round(x0, 6))} is not ordered in (0, a_max]"
                continue
            sysm.begin_step(x0, self.level)
            try:
                lev, _, carry = find_edges(sysm, hist_w, x0, carry, self.a_max, self.tol)
                return lev, carry, sysm
            except SolverError as exc:
                why = str(exc)
        return None, why, sysm

    def _fallback(self, trial: ev.Trial, t_prev: float, t_n: float):
        """After a failed solve: the trial without the feature that most likely vanished in
        the step (a shrinking one, else an interval born in the step, else a young one) and
        that event ``(t_e, kind, r)``, or None."""
        shrink = (
            self._shrinking(trial, t_prev)
            or tr.newborn_interval(trial, t_n)
            or tr.newborn_interval(trial, t_n, young=YOUNG_LEVELS, t_prev=t_prev)
        )
        if shrink is None:
            return None
        kind, i, j, t_e = shrink
        trial, name, r = ev.remove_feature(trial, kind, i, j)
        return trial, (t_e, name, r)

    def _shrinking(self, trial: ev.Trial, t_prev: float):
        """The feature of the trial closest to collapse (square width linear in t), with
        the located time, or None when nothing shrinks."""
        best = None
        for kind, i, j in ev.removable(trial):
            tr = [trial.tracks[k] for k in (i, j) if k >= 0]
            if any(len(t.values) < 2 for t in tr):
                continue
            w1 = trial.tracks[j].values[-1] - (trial.tracks[i].values[-1] if i >= 0 else 0.0)
            w0 = trial.tracks[j].values[-2] - (trial.tracks[i].values[-2] if i >= 0 else 0.0)
            if w1 >= w0:
                continue
            y1, y0 = w1 * w1, w0 * w0
            steps_left = y1 / (y0 - y1)  # levels until the square width reaches zero
            if best is None or steps_left < best[0]:
                best = (steps_left, kind, i, j)
        if best is None:
            return None
        steps_left, kind, i, j = best
        return kind, i, j, t_prev + self.dt * min(1.0, steps_left)

    def _locate_open(self, v: ev.Violation, t_prev: float, t_n: float) -> float:
        """Event time of a separation or a new contact: the violated margin, positive on
        level n-1 and negative on the trial, interpolated linearly in time."""
        if v.what == "pressure":
            m0 = float(self.level.pressure(np.array([v.r]))[0])
        else:
            order = np.argsort(self.check.gap_r)
            gr, gg = self.check.gap_r[order], self.check.gap[order]
            inside = gr.size and gr[0] <= v.r <= gr[-1]
            m0 = float(np.interp(v.r, gr, gg)) if inside else 0.0
        return ev.crossing(t_prev, m0, t_n, v.value)

    # ---------------------------------------------------------------------- the step
    def step(self) -> None:
        """Advance one level; a ``grow_rings`` stepper retries a step whose region it
        cannot resolve with a larger basis (:data:`RING_INCREMENT`) before giving up.  A
        failed attempt changes nothing that the retry reads: the tracks, the level and the
        history of the previous levels are only written when a level is accepted."""
        while True:
            try:
                self._step()
                return
            except _Unresolved:
                if not (self.grow_rings and self.M + RING_INCREMENT <= MAX_M):
                    raise
                self.use_basis(self.M + RING_INCREMENT)
                self.ring_increases.append(((self.n + 1) * self.dt, self.M))

    def use_basis(self, M: int) -> None:
        """Solve the following levels with ``M`` disk functions (``2 M`` per annulus); the
        accepted levels keep the blocks they were solved with."""
        self.M = M
        self.disk, self.annulus = DiskBlock(M), AnnulusBlock(2 * M)

    def _step(self) -> None:
        self.log.start_step()
        n = self.n + 1
        t_n, t_prev = n * self.dt, self.n * self.dt
        if self.thermal:
            self.hist.adapt(n, self.level.a)
        hist_w = self.hist.hist_disp_weights(n) if self.thermal else None
        trial = self._predicted_trial(t_n)
        found: list = []
        tried: list[str] = []
        solves0 = sum(s.solves for s in self._systems.values())
        for key in ev.collapsing(trial, self.level.edges, self.older, trial.x)[:1]:
            frac, kind, i, j = key
            trial, name, r = ev.remove_feature(trial, kind, i, j)
            found.append((t_prev + frac * self.dt, name, r))
        seen: dict = {}
        widened: set = set()  # topologies whose hole was widened in this step
        reopen, wider = None, None  # the first failed trial with a new hole (once)
        best = None  # least violating solved candidate (see UNRESOLVED)
        for attempt in range(MAX_ATTEMPTS):
            key = trial.key()
            seen[key] = seen.get(key, 0) + 1
            if seen[key] > 3:
                if best is not None and best[0] <= UNRESOLVED:
                    self._accept_unresolved(n, best, found, solves0, attempt)
                    return
                raise _Unresolved(
                    f"fast: the contact region cycles at t = {t_n:.4g} ({'; '.join(tried)}): "
                    f"each topology violates the contact conditions of the other, which means "
                    f"the basis does not resolve the pressure there (rings = {self.M}; "
                    f"try more)"
                )
            lev, carry, sysm = self._solve(trial, hist_w, wider)
            wider = None
            if lev is None:
                tried.append(f"{topology(_region_of(trial))}: {carry}")
                if reopen is None and (starts := ev.wider_starts(trial)):
                    reopen = (trial, list(found), starts)  # a hole opened in this step
                nxt = self._fallback(trial, t_prev, t_n)
                if nxt is not None:
                    trial = nxt[0]
                    found.append(nxt[1])
                    continue
                if not reopen:
                    break
                # nothing vanished either: the hole opened wider than its asymptotic start
                (trial, found, wider), reopen = reopen, False
                continue
            self.hist.store(n, lev)
            chk = check_level(lev, self.a0, self.hist, n, self.thermal)
            p_tol = 1e-6 * 3.0 / (2 * math.pi * lev.a**2)
            g_tol = max(1e-6 * 3.0 / (8.0 * self.a0), 10.0 * chk.max_residual)
            v = ev.find_violation(chk, p_tol, g_tol)
            if v is None:
                self._accept(n, lev, chk, carry, sysm, trial, found, solves0, attempt + 1)
                return
            tried.append(f"{topology(lev.region)}: {v.what} {v.value:.3g} at r = {v.r:.4g}")
            rel = -v.value / (p_tol if v.what == "pressure" else g_tol) * 1e-6
            if best is None or rel < best[0]:
                best = (rel, lev, chk, carry, sysm, trial)
            t_e = self._locate_open(v, t_prev, t_n)
            base = ev.Trial(lev.central, lev.edges.copy(), trial.tracks)
            opener = ev.open_separation if v.what == "pressure" else ev.open_contact
            trial, name, r = opener(base, v, t_e)
            if name == "widen" and key in widened:
                # the widened start fell back to the same root: a young interval next to
                # the hole is vanishing in this step (a0 = 12, dt = 0.02, t = 4.48)
                young = tr.newborn_interval(base, t_n, young=YOUNG_LEVELS, t_prev=t_prev)
                if young is not None:
                    kind, i, j, t_e = young
                    trial, name, r = ev.remove_feature(base, kind, i, j)
            if name == "widen":
                widened.add(key)
            found.append((t_e, name, r))
        if best is not None and best[0] <= UNRESOLVED:
            self._accept_unresolved(n, best, found, solves0, MAX_ATTEMPTS)
            return
        raise _Unresolved(
            f"fast: no admissible contact region at t = {t_n:.4g} (tried {'; '.join(tried)})"
        )

    def _accept_unresolved(self, n, best, found, solves0, attempts) -> None:
        """Accept the least violating candidate of a cycling step (see UNRESOLVED)."""
        rel, lev, chk, carry, sysm, trial = best
        self.hist.store(n, lev)
        self.log.unresolved.append((n * self.dt, float(rel)))
        self._accept(n, lev, chk, carry, sysm, trial, found, solves0, attempts)

    def _accept(self, n, lev, chk, carry, sysm, trial, found, solves0, attempts) -> None:
        if not (np.all(np.isfinite(lev.coef)) and np.isfinite(lev.d0)):
            raise SolverError(f"fast: non-finite solution at t = {n * self.dt:.4g}")
        if chk.min_gap < -1e-3 * 3.0 / (8.0 * self.a0):
            raise SolverError(
                f"fast: interpenetration (gap {chk.min_gap:.3g}) at t = {n * self.dt:.4g}"
            )
        same = (lev.central, lev.edges.size) == (self.level.central, self.level.edges.size)
        self.events = tr.match_events(classify(self.level.region, lev.region), found)
        self.older = self.level.edges.copy() if same and not self.events else None
        self.carry = carry
        self.n, self.t = n, n * self.dt
        for track, x in zip(trial.tracks, lev.edges):
            track.values.append(float(x))
            track.times.append(self.t)
        self.tracks = list(trial.tracks)
        self.level, self.check = lev, chk
        solves = sum(s.solves for s in self._systems.values()) - solves0
        self.log.accepted(topology(lev.region), chk, sysm.last_matrix, attempts, sysm.N + 1, solves)

    def temperature(self, radii: np.ndarray) -> np.ndarray:
        return self.hist.temperature(self.n, radii)

    def stats(self) -> dict:
        return {
            "rings": self.M,
            "ring_increases": [list(x) for x in self.ring_increases],
            **self.log.stats(self.M),
            "solves": sum(s.solves for s in self._systems.values()),
            "far_updates": sum(s.far_updates for s in self._systems.values()),
            "xi_nodes": int(self.hist.parts_initial_nodes),
            "xi_nodes_last": int(self.hist.xi.size),
            "xi_regrids": int(self.hist.regrids),
            "xi_near": float(self.hist.xi_near),
            "xi_far": float(self.hist.xi_far),
        }


class _Unresolved(SolverError):
    """No admissible contact region in a step (the basis may not resolve it)."""


def _region_of(trial: ev.Trial):
    return make_region(trial.x, trial.central)
