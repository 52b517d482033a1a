"""The paper's integral-equation scheme (``method="paper"``), with the errata of docs/errata.md.

At every time level ``t_l`` the contact circle ``a(t_l)`` is split into ``n`` rings of width
``h = a(t_l) / n`` (plus a few candidate rings outside, so that interpenetration can be
detected); the pressure is constant on each ring and each time interval
``[t_{l-1}, t_l]``; eq. (2.1) is collocated at the ring midpoints and closed by the
equilibrium (2.2) with the approach ``Delta0(t_l)`` as extra unknown:

    sum_i p_il [u_el(r_k; ring i) - c_T c(r_k; ring i; 0, dt)] - (3/(8 a0)) Delta0
        = -(3/(8 a0)) r_k^2 / (2 a0^2)
          + c_T sum_{j<l} sum_i p_ij c(r_k; ring_i^(j); t_l-t_j, t_l-t_{j-1})

with ``c_T = 1/(4 beta)``, ``beta = 1.566`` (:mod:`bie_solver.constants`; erratum 4: the
paper's ``1.28 pi = 8 pi c_T`` is absorbed because ``c`` here is the plain defining
integral, see :mod:`bie_solver.thermal_kernels`).  Past pressures live on their own (past)
ring grids: the history is summed in Hankel space (:mod:`bie_solver.thermal_hankel`),
which only needs each past step's own ring radii.

The contact region is found per ring by the paper's rule (:mod:`bie_solver.contact_region`),
so it can be an annulus.  When the outermost active ring is not ring ``n`` the grid is
rebuilt with ``h = (outer edge) / n`` and the step is solved again ("the grid follows
a(t_l)"); ``a(t_l)`` is the outer edge of the outermost active ring (the paper's
quantisation to whole rings), ``b(t_l)`` the inner edge of the innermost active ring.

The scheme is a stepper (:class:`PaperStepper`) driven by the package's one time loop,
:func:`bie_solver.stepping.run`; :func:`solve_paper` validates the inputs and calls it.

Defaults: ``rings = 40``, ``dt = 0.01`` (the step is adjusted down so that whole steps end
at ``t_end``).  The scheme is first order in time; a0 = 5 with 300 steps to t = 2 has
0.39% error in a(t = 2) against tests/data/bie_reference_a0_5.json (docs/methods.md).
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from . import stepping
from .checks import CONDITION_BOUND  # noqa: F401  (documented bound; solve() warns above it)
from .constants import BETA, C_T
from .contact_region import ActiveSetResult, solve_contact
from .elastic import ring_displacement
from .errors import InputError, SolverError
from .paper_grid import PaperLevel, RingGrid
from .paper_options import DEFAULT_RINGS, PaperOptions, check_options, paper_options
from .regions import classify, from_flags
from .result import Result
from .thermal_hankel import HankelHistory

__all__ = [
    "BETA",
    "C_T",
    "DEFAULT_DT",
    "DEFAULT_RINGS",
    "MAX_STEPS",
    "PaperLevel",
    "PaperOptions",
    "PaperStepper",
    "paper_options",
    "solve_paper",
]

DEFAULT_DT = 0.01
MAX_STEPS = 20000  #: beyond this the O(steps^2) history is impractical
_MAX_GRIDS = 4  # grids kept (a regrid revisits the last few widths)


class PaperStepper:
    """Stepper of the paper scheme (the contract is in :mod:`bie_solver.stepping`).

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr``.
    t_end : float
        Final time [a_cr^2 / k].
    steps : int
        Number of steps (``dt = t_end / steps``).
    opts : PaperOptions
        Validated settings.
    thermal : bool
        False drops the thermal term.
    temperature_radii : sequence of float
        Radii [a_cr] of :meth:`temperature` (the Hankel kernels are built for them).

    State a test can inspect: ``n``, ``t``, ``level`` (:class:`PaperLevel`), ``events``
    (of the last step), ``counters``, ``hist`` (:class:`HankelHistory` or None).
    """

    def __init__(
        self,
        a0: float,
        t_end: float,
        steps: int,
        opts: PaperOptions,
        thermal: bool,
        temperature_radii=(),
    ):
        self.a0, self.opts, self.thermal, self.steps = a0, opts, thermal, steps
        self.dt = t_end / steps
        self.times = np.linspace(0.0, t_end, steps + 1)
        # "end": p_l acts on [t_{l-1}, t_l] (the paper's text); "centred": on
        # [t_l - dt/2, t_l + dt/2] (the paper's t_jl^± = (l - j ± 1/2) dt), the first half
        # step heated by the t = 0 (Hertz) pressure
        self.dt_now = self.dt if opts.intervals == "end" else 0.5 * self.dt
        self.alpha = 3.0 / (8.0 * a0)
        self.t_radii = np.asarray(temperature_radii, dtype=float)
        n, radii = opts.rings, self.t_radii
        a_max = max(1.3 * a0 * opts.n_total / n, float(radii.max()) if radii.size else 0.0)
        self.hist = (
            HankelHistory(
                self.dt, steps, a_max, temperature=bool(radii.size), offset=self.dt - self.dt_now
            )
            if thermal
            else None
        )
        self._t_field = (
            self.hist.field_matrix(radii) if (self.hist is not None and radii.size) else None
        )
        self._grids: OrderedDict = OrderedDict()
        self.counters = {
            "solves": 0,
            "radius_iterations": 0,
            "radius_iterations_max": 0,
            "regrids": 0,
            "matrix_builds": 0,
            "fallbacks": 0,
            "regrid_cycles": 0,
            "regrid_unsettled": 0,
            "condition_max": 0.0,
        }
        self.checks: dict = {"equilibrium": [], "p_min": [], "gap_min": [], "iterations": []}
        self._extremes = [0.0, np.inf, np.inf]  # equilibrium max, p min, gap min
        self.thermal_term: dict = {}
        self._hertz = None
        self._hist_now = None
        self._temp = np.zeros(radii.size)
        self.n, self.t, self.events = 0, 0.0, []
        self.level = PaperLevel(((0.0, float(a0)),), a0, 0.0, 1.0, self._hertz_rings)
        if thermal and opts.intervals == "centred":
            g0, p0, _ = self._hertz_rings()
            self.hist.set_initial(g0.edges, p0, self.dt - self.dt_now)

    # ----------------------------------------------------------------- pieces of a step
    def _hertz_rings(self) -> tuple:
        """The isothermal (Hertz) problem on the initial grid, solved once: the t = 0
        snapshot and the heat of the first half step of centred intervals."""
        if self._hertz is None:
            o = self.opts
            g0 = RingGrid(
                self.a0 / o.rings, o.n_total, self.dt_now, self.alpha, self.a0, False, None, ()
            )
            res0 = solve_contact(
                g0.M,
                g0.profile,
                g0.area,
                self.alpha,
                np.arange(o.n_total) < o.rings,
                step=0,
                max_iter=o.max_iter,
            )
            self._hertz = (g0, res0.p, o.rings)
        return self._hertz

    def _grid_for(self, h: float) -> RingGrid:
        key = float(h)
        o, hist = self.opts, self.hist
        if hist is not None and h * o.n_total > hist.a_max:
            raise SolverError(
                f"contact radius {h * o.rings:.4g} grew beyond the range prepared "
                f"for the Hankel history (a_max = {hist.a_max:.4g})"
            )
        if key not in self._grids:
            self._grids[key] = RingGrid(
                h, o.n_total, self.dt_now, self.alpha, self.a0, self.thermal, hist, self.t_radii
            )
            self.counters["matrix_builds"] += 1
            if len(self._grids) > _MAX_GRIDS:
                self._grids.popitem(last=False)
        return self._grids[key]

    def _solve_on(self, g: RingGrid, region: tuple, step: int):
        """The contact rule on grid ``g`` started from the rings inside ``region``."""
        f = g.profile.copy()
        hist_now = None
        if self.thermal:
            hist_now = self.hist.displacement(g.mids, g.field)
            f += C_T * hist_now
        active0 = (g.mids > region[0]) & (g.mids < region[1])
        if not active0.any():
            active0[: self.opts.rings] = True
        res = solve_contact(
            g.M, f, g.area, self.alpha, active0, step=step, max_iter=self.opts.max_iter
        )
        self.counters["fallbacks"] += int(res.fallback)
        return res, hist_now

    def _settle(self, step: int):
        """Solve step ``step``, rebuilding the grid until the outermost active ring is ring
        ``n`` ("the grid follows a(t_l)"), a width repeats, or ``max_regrid`` is spent.

        Returns ``(grid, result, b, a, hist_now, solves)``.
        """
        o, c = self.opts, self.counters
        a_try, visited, iters = self.level.a, set(), 0
        region = (self.level.b, self.level.a)
        for _ in range(o.max_regrid + 1):
            g = self._grid_for(a_try / o.rings)
            res, hist_now = self._solve_on(g, region, step)
            iters += res.iterations
            idx = np.flatnonzero(res.active)
            outer = int(idx.max()) + 1
            if outer == o.n_total:
                raise SolverError(
                    f"contact reached the last candidate ring at step {step} "
                    f"(t = {self.times[step]:.4g}); increase extra_rings"
                )
            a_new = outer * g.h
            region = (g.edges[int(idx.min())], a_new)
            if outer == o.rings:
                break
            key = round(a_new, 12)
            if key in visited:  # the widths cycle: accept the last solve
                c["regrid_cycles"] += 1
                break
            visited.add(key)
            c["regrids"] += 1
            a_try = a_new
        else:
            c["regrid_unsettled"] += 1  # accepted with outer ring != n (rare)
        return g, res, float(region[0]), a_new, hist_now, iters

    def _record(self, g: RingGrid, res: ActiveSetResult, iters: int) -> None:
        """Cost counters and the discrete constraints of the accepted solve."""
        c = self.counters
        c["condition_max"] = max(c["condition_max"], res.condition)
        c["solves"] += iters
        c["radius_iterations"] += iters
        c["radius_iterations_max"] = max(c["radius_iterations_max"], iters)
        p = res.p
        eq = abs(float(g.area @ p) - 1.0)
        pmin = float(p[res.active].min())
        inactive = ~res.active
        gmin = float(res.gap[inactive].min()) if inactive.any() else np.inf
        ex = self._extremes
        ex[0], ex[1], ex[2] = max(ex[0], eq), min(ex[1], pmin), min(ex[2], gmin)
        if self.opts.check:
            for key, val in (
                ("equilibrium", eq),
                ("p_min", pmin),
                ("gap_min", gmin),
                ("iterations", iters),
            ):
                self.checks[key].append(val)

    # ---------------------------------------------------------------------- the step
    def step(self) -> None:
        """Advance one time level: solve, record, then store its pressure in the history."""
        step = self.n + 1
        g, res, b_new, a_new, hist_now, iters = self._settle(step)
        self._record(g, res, iters)
        p = res.p
        if not np.isfinite(res.delta0) or not np.all(np.isfinite(p)):
            raise SolverError(f"non-finite solution at step {step} (t = {self.times[step]:.4g})")
        m = max(self.opts.rings, int(np.flatnonzero(res.active).max()) + 1)
        new = PaperLevel(from_flags(g.edges, res.active), a_new, b_new, res.delta0, (g, p, m))
        # ring-quantised: an event is known only to the level at which it shows
        t_step = float(self.times[step])
        self.events = [(t_step, kind, r) for kind, r in classify(self.level.region, new.region)]
        if self.t_radii.size:  # before the push: the history excludes this step
            cur = g.temp_now @ p if self.thermal else np.zeros(self.t_radii.size)
            past = self.hist.temperature(self.t_radii, self._t_field) if self.thermal else 0.0
            self._temp = cur + past
        if self.thermal:
            self.hist.push(g.edges, p, g.edge_matrix)
        self._hist_now = hist_now
        self.level, self.n, self.t = new, step, t_step

    def snapshot(self, tp: float) -> tuple[np.ndarray, np.ndarray]:
        """``(r_mid, p)`` of the current level, stored for the pressure time ``tp``; with
        ``thermal_snapshots`` also ``thermal_term[tp]`` (levels after t = 0)."""
        r, p = self.level.snapshot()
        if self.opts.thermal_snapshots and self.n > 0:
            g, p_all, m = self.level.rings()
            # total minus elastic part of M p, plus the history, times c_T
            u_now = (
                ring_displacement(g.mids[:m, None], g.edges[None, :-1], g.edges[None, 1:]) @ p_all
                - g.M[:m] @ p_all
            )
            self.thermal_term[tp] = (
                g.mids[:m].tolist(),
                (u_now + C_T * self._hist_now[:m]).tolist(),
            )
        return r, p

    def temperature(self, radii) -> np.ndarray:
        """``T(r, t) / T0`` at the current level, for the radii given at construction."""
        radii = np.asarray(radii, dtype=float)
        if radii.shape != self.t_radii.shape or np.any(radii != self.t_radii):
            raise ValueError(
                f"the paper stepper was built for temperature radii "
                f"{self.t_radii.tolist()}, asked for {radii.tolist()}"
            )
        return self._temp

    def stats(self) -> dict:
        """Cost counters and checks (see :func:`solve_paper`)."""
        o = self.opts
        out = dict(
            steps=self.steps,
            rings=o.rings,
            unknowns=o.rings + 1,
            dt=self.dt,
            extra_rings=o.extra_rings,
            c_T=C_T,
            intervals=o.intervals,
            xi_nodes=int(self.hist.xi.size) if self.hist is not None else 0,
            equilibrium_residual_max=self._extremes[0],
            pressure_min=self._extremes[1],
            gap_min=self._extremes[2],
            **self.counters,
        )
        if o.check:
            out["checks"] = self.checks
        if o.thermal_snapshots:
            out["thermal_term"] = self.thermal_term
        return out


def solve_paper(
    a0: float,
    t_end: float,
    dt: float | None = None,
    rings: int | None = None,
    pressure_times=(),
    temperature_radii=(),
    thermal: bool = True,
    progress: Callable | None = None,
    **options,
) -> Result:
    """Solve the contact problem by the paper's piecewise-constant scheme.

    Parameters
    ----------
    a0 : float
        Dimensionless Hertz radius ``a(0) / a_cr``.
    t_end : float
        Final time (units ``a_cr^2 / k``).
    dt : float or None
        Requested step (default 0.01); the step used is ``t_end / ceil(t_end / dt)``.
    rings : int or None
        Rings inside the contact circle (default 40).
    pressure_times : tuple of float
        Times at which ``(r_mid, p)`` is kept (nearest time level).
    temperature_radii : tuple of float
        Radii where ``T / T0`` is computed; empty skips the temperature entirely.
    thermal : bool
        False drops the thermal term (isothermal Hertz problem).
    progress : callable or None
        ``progress(step, t, a)`` after every step.
    **options
        ``check`` (bool, keep per-step equilibrium/pressure/gap records in
        ``stats["checks"]``), ``extra_rings`` (candidate rings outside ``a``, default
        ``max(3, rings // 10)``), ``max_iter`` (active-set solves per rule variant, 60),
        ``max_regrid`` (grid rebuilds per step, 8), ``intervals`` (``"end"``: ``p_l``
        heats ``[t_{l-1}, t_l]`` as the paper's text says, default; ``"centred"``:
        ``[t_l - dt/2, t_l + dt/2]`` as its ``t_jl^± = (l - j ± 1/2) dt`` say, the first
        half step heated by the t = 0 Hertz pressure), ``thermal_snapshots`` (bool: also keep
        the thermal displacement term ``c_T sum_j sum_i p_ij c_ij`` at the midpoints at
        every pressure time, in ``stats["thermal_term"][t] = (r, u)``).

    Returns
    -------
    Result
        ``method="paper"``; ``stats`` holds ``wall_s, cpu_s`` (both including the setup),
        ``steps, rings, unknowns, solves, radius_iterations, radius_iterations_max,
        regrids, matrix_builds, fallbacks, dt, condition_max`` (2-norm condition of the
        accepted step systems), ``equilibrium_residual_max, pressure_min, gap_min`` (and
        ``checks`` when asked).
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    check_options(options)
    steps = max(1, math.ceil(t_end / (DEFAULT_DT if dt is None else float(dt)) - 1e-9))
    if steps > MAX_STEPS:
        raise InputError(
            f"dt too small for method 'paper': t_end/dt = {steps} steps > "
            f"{MAX_STEPS} (the history sum costs O(steps^2))"
        )
    stepper = PaperStepper(
        a0, t_end, steps, paper_options(rings, thermal, options), thermal, temperature_radii
    )
    res = stepping.run(
        stepper,
        "paper",
        a0,
        steps,
        stepper.dt,
        pressure_times,
        temperature_radii,
        progress,
        t_end=t_end,
    )
    res.stats["wall_s"] = time.perf_counter() - wall0
    res.stats["cpu_s"] = time.process_time() - cpu0
    return res
