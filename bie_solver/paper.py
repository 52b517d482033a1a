"""The paper's integral-equation scheme (``method="paper"``), with the errata of docs/errata.md.

At every time level ``t_l`` the contact circle ``a(t_l)`` is split into ``n`` rings of width
``h = a(t_l) / n`` (plus a few candidate rings outside, so that interpenetration can be
detected); the pressure is constant on each ring and each time interval
``[t_{l-1}, t_l]``; eq. (2.1) is collocated at the ring midpoints and closed by the
equilibrium (2.2) with the approach ``Delta0(t_l)`` as extra unknown:

    sum_i p_il [u_el(r_k; ring i) - c_T c(r_k; ring i; 0, dt)] - (3/(8 a0)) Delta0
        = -(3/(8 a0)) r_k^2 / (2 a0^2) + c_T sum_{j<l} sum_i p_ij c(r_k; ring_i^(j); t_l-t_j, t_l-t_{j-1})

with ``c_T = 1/(4 beta)``, ``beta = 1.566`` (erratum 4; the paper's ``1.28 pi = 8 pi c_T``
is absorbed because ``c`` here is the plain defining integral, see
:mod:`bie_solver.thermal_kernels`).  Past pressures live on their own (past) ring grids:
the history is summed in Hankel space (:mod:`bie_solver.thermal_hankel`), which only
needs each past step's own ring radii.

The contact region is found per ring by the paper's rule (:mod:`bie_solver.contact_region`),
so it can be an annulus.  When the outermost active ring is not ring ``n`` the grid is
rebuilt with ``h = (outer edge) / n`` and the step is solved again ("the grid follows
a(t_l)"); ``a(t_l)`` is the outer edge of the outermost active ring (the paper's
quantisation to whole rings), ``b(t_l)`` the inner edge of the innermost active ring.

Defaults: ``rings = 40``, ``dt = 0.01`` (the step is adjusted down so that whole steps end
at ``t_end``).  The scheme is first order in time; a0 = 5 with 300 steps to t = 2 has
0.39% error in a(t = 2) against tests/data/bie_reference_a0_5.json (docs/methods.md).
"""
from __future__ import annotations

import math
import time
from collections import OrderedDict
from typing import Callable

import numpy as np

from .contact_region import solve_contact
from .elastic import ring_displacement
from .checks import CONDITION_BOUND  # noqa: F401  (documented bound; solve() warns above it)
from .errors import InputError, SolverError
from .regions import classify, from_flags
from .result import Result
from .thermal_hankel import HankelHistory
from .thermal_kernels import disp_ring_matrix, temp_ring_matrix

__all__ = ["solve_paper", "BETA", "C_T", "DEFAULT_DT", "DEFAULT_RINGS"]

BETA = 1.566                 #: the paper's rounded eigenvalue (docs/formulation.md: a_cr uses it)
C_T = 1.0 / (4.0 * BETA)     #: thermal coefficient of the contact equation (erratum 4)
DEFAULT_DT = 0.01
DEFAULT_RINGS = 40
MAX_STEPS = 20000            #: beyond this the O(steps^2) history is impractical
_T_FACTOR = 2.0 / (3.0 * np.pi ** 1.5)   # T = _T_FACTOR * sum p d


class _Grid:
    """One ring grid ``h * [0, 1, ..., N]`` with its cached influence data."""

    def __init__(self, h, n_total, dt, alpha, a0, thermal, hist, t_radii):
        self.h = h
        self.edges = h * np.arange(n_total + 1)
        self.mids = self.edges[:-1] + 0.5 * h
        self.area = np.pi * (self.edges[1:] ** 2 - self.edges[:-1] ** 2)
        M = ring_displacement(self.mids[:, None], self.edges[None, :-1], self.edges[None, 1:])
        if thermal:
            M = M - C_T * disp_ring_matrix(self.mids, self.edges, 0.0, dt)
        self.M = M
        self.profile = -alpha * self.mids ** 2 / (2.0 * a0 * a0)
        self.temp_now = (_T_FACTOR * temp_ring_matrix(t_radii, self.edges, 0.0, dt)
                         if (thermal and len(t_radii)) else None)
        # Hankel-rule matrices of this grid: ring transforms and J0 at the midpoints
        self.edge_matrix = hist.edge_matrix(self.edges) if (thermal and hist is not None) else None
        self.field = hist.field_matrix(self.mids) if (thermal and hist is not None) else None


def _check_options(options):
    allowed = {"check", "extra_rings", "max_iter", "max_regrid", "thermal_snapshots",
               "intervals"}
    unknown = set(options) - allowed
    if unknown:
        raise InputError(f"unknown option(s) for method 'paper': {sorted(unknown)}; "
                         f"allowed: {sorted(allowed)}")


def solve_paper(a0: float, t_end: float, dt: float | None = None, rings: int | None = None,
                pressure_times=(), temperature_radii=(), thermal: bool = True,
                progress: Callable | None = None, **options) -> Result:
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
        ``method="paper"``; ``stats`` holds ``wall_s, cpu_s, steps, rings, unknowns, solves,
        radius_iterations, radius_iterations_max, regrids, matrix_builds, fallbacks, dt,
        condition_max`` (2-norm condition of the accepted step systems),
        ``equilibrium_residual_max, pressure_min, gap_min`` (and ``checks`` when asked).
    """
    _check_options(options)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    n = DEFAULT_RINGS if rings is None else int(rings)
    steps = max(1, math.ceil(t_end / (DEFAULT_DT if dt is None else float(dt)) - 1e-9))
    if steps > MAX_STEPS:
        raise InputError(f"dt too small for method 'paper': t_end/dt = {steps} steps > "
                         f"{MAX_STEPS} (the history sum costs O(steps^2))")
    dt_used = t_end / steps
    extra = int(options.get("extra_rings", max(3, n // 10)))
    max_iter = int(options.get("max_iter", 60))
    max_regrid = int(options.get("max_regrid", 8))
    check = bool(options.get("check", False))
    intervals = options.get("intervals", "end")
    if intervals not in ("end", "centred"):
        raise InputError(f"intervals must be 'end' or 'centred', got {intervals!r}")
    # "end": p_l acts on [t_{l-1}, t_l] (the paper's text); "centred": on
    # [t_l - dt/2, t_l + dt/2] (the paper's t_jl^± = (l - j ± 1/2) dt), the first half step
    # heated by the t = 0 (Hertz) pressure
    dt_now = dt_used if intervals == "end" else 0.5 * dt_used
    keep_thermal = bool(options.get("thermal_snapshots", False)) and thermal
    alpha = 3.0 / (8.0 * a0)
    t_radii = np.asarray(temperature_radii, dtype=float)
    n_total = n + extra

    a_max = max(1.3 * a0 * n_total / n, float(t_radii.max()) if t_radii.size else 0.0)
    hist = (HankelHistory(dt_used, steps, a_max, temperature=bool(t_radii.size),
                          offset=dt_used - dt_now) if thermal else None)
    t_field = hist.field_matrix(t_radii) if (hist is not None and t_radii.size) else None
    grids: OrderedDict = OrderedDict()
    counters = dict(solves=0, radius_iterations=0, radius_iterations_max=0, regrids=0,
                    matrix_builds=0, fallbacks=0, regrid_cycles=0, regrid_unsettled=0,
                    condition_max=0.0)

    def grid_for(h):
        key = float(h)
        if hist is not None and h * n_total > hist.a_max:
            raise SolverError(f"contact radius {h * n:.4g} grew beyond the range prepared for "
                              f"the Hankel history (a_max = {hist.a_max:.4g})")
        if key not in grids:
            grids[key] = _Grid(h, n_total, dt_now, alpha, a0, thermal, hist, t_radii)
            counters["matrix_builds"] += 1
            if len(grids) > 4:
                grids.popitem(last=False)
        return grids[key]

    t = np.linspace(0.0, t_end, steps + 1)
    a_out, b_out, d_out = np.empty(steps + 1), np.empty(steps + 1), np.empty(steps + 1)
    a_out[0], b_out[0], d_out[0] = a0, 0.0, 1.0
    regions: list = [((0.0, float(a0)),)]
    events: list = []
    temps = {float(r): np.zeros(steps + 1) for r in t_radii}
    want_p = sorted(set(float(x) for x in pressure_times))
    snap_index = {tp: int(np.argmin(np.abs(t - tp))) for tp in want_p}
    pressure = {}
    thermal_term = {}
    checks = {"equilibrium": [], "p_min": [], "gap_min": [], "iterations": []}
    eq_max, p_min_all, gap_min_all = 0.0, np.inf, np.inf

    # t = 0: the isothermal (Hertz) problem on the initial grid (t = 0 snapshot, and the
    # heat of the first half step for centred intervals)
    if any(i == 0 for i in snap_index.values()) or (thermal and intervals == "centred"):
        g0 = _Grid(a0 / n, n_total, dt_now, alpha, a0, False, None, ())
        res0 = solve_contact(g0.M, g0.profile, g0.area, alpha, np.arange(n_total) < n,
                             step=0, max_iter=max_iter)
        for tp, i in snap_index.items():
            if i == 0:
                pressure[tp] = (g0.mids[:n].copy(), res0.p[:n].copy())
        if thermal and intervals == "centred":
            hist.set_initial(g0.edges, res0.p, dt_used - dt_now)

    a_prev, b_prev = a0, 0.0
    for step in range(1, steps + 1):
        a_try, visited, iters_step = a_prev, set(), 0
        region = (b_prev, a_prev)
        for regrid in range(max_regrid + 1):
            g = grid_for(a_try / n)
            f = g.profile.copy()
            if thermal:
                hist_now = hist.displacement(g.mids, g.field)
                f += C_T * hist_now
            active0 = (g.mids > region[0]) & (g.mids < region[1])
            if not active0.any():
                active0[:n] = True
            res = solve_contact(g.M, f, g.area, alpha, active0, step=step, max_iter=max_iter)
            iters_step += res.iterations
            counters["fallbacks"] += int(res.fallback)
            idx = np.flatnonzero(res.active)
            outer = int(idx.max()) + 1
            if outer == n_total:
                raise SolverError(f"contact reached the last candidate ring at step {step} "
                                  f"(t = {t[step]:.4g}); increase extra_rings")
            a_new = outer * g.h
            region = (g.edges[int(idx.min())], a_new)
            if outer == n:
                break
            key = round(a_new, 12)
            if key in visited:
                counters["regrid_cycles"] += 1
                break
            visited.add(key)
            counters["regrids"] += 1
            a_try = a_new
        else:
            counters["regrid_unsettled"] += 1    # accepted with outer ring != n (rare)
        counters["condition_max"] = max(counters["condition_max"], res.condition)
        counters["solves"] += iters_step
        counters["radius_iterations"] += iters_step
        counters["radius_iterations_max"] = max(counters["radius_iterations_max"], iters_step)

        p = res.p
        if not np.isfinite(res.delta0) or not np.all(np.isfinite(p)):
            raise SolverError(f"non-finite solution at step {step} (t = {t[step]:.4g})")
        a_prev, b_prev = a_new, float(region[0])
        a_out[step], b_out[step], d_out[step] = a_new, b_prev, res.delta0
        regions.append(from_flags(g.edges, res.active))
        # ring-quantised: an event is known only to the level at which it shows
        events.extend((float(t[step]), kind, r) for kind, r in classify(regions[-2], regions[-1]))
        if t_radii.size:
            cur = g.temp_now @ p if thermal else np.zeros(t_radii.size)
            past = hist.temperature(t_radii, t_field) if thermal else 0.0
            for r, v in zip(t_radii, cur + past):
                temps[float(r)][step] = v
        if thermal:
            hist.push(g.edges, p, g.edge_matrix)

        eq = abs(float(g.area @ p) - 1.0)
        pmin = float(p[res.active].min())
        inactive = ~res.active
        gmin = float(res.gap[inactive].min()) if inactive.any() else np.inf
        eq_max, p_min_all, gap_min_all = max(eq_max, eq), min(p_min_all, pmin), min(gap_min_all, gmin)
        if check:
            checks["equilibrium"].append(eq)
            checks["p_min"].append(pmin)
            checks["gap_min"].append(gmin)
            checks["iterations"].append(iters_step)
        for tp, i in snap_index.items():
            if i == step:
                m = max(n, int(np.flatnonzero(res.active).max()) + 1)
                pressure[tp] = (g.mids[:m].copy(), p[:m].copy())
                if keep_thermal:
                    # total minus elastic part of M p, plus the history, times c_T
                    u_now = ring_displacement(g.mids[:m, None], g.edges[None, :-1],
                                              g.edges[None, 1:]) @ p - g.M[:m] @ p
                    thermal_term[tp] = (g.mids[:m].tolist(), (u_now + C_T * hist_now[:m]).tolist())
        if progress is not None:
            progress(step, float(t[step]), float(a_new))

    stats = dict(wall_s=time.perf_counter() - wall0, cpu_s=time.process_time() - cpu0,
                 steps=steps, rings=n, unknowns=n + 1,
                 dt=dt_used, extra_rings=extra, c_T=C_T, intervals=intervals,
                 xi_nodes=int(hist.xi.size) if hist is not None else 0,
                 equilibrium_residual_max=eq_max, pressure_min=p_min_all, gap_min=gap_min_all,
                 events=events, **counters)
    if check:
        stats["checks"] = checks
    if keep_thermal:
        stats["thermal_term"] = thermal_term
    return Result(method="paper", a0=a0, t=t, a=a_out, b=b_out, delta0=d_out,
                  temperature=temps, pressure=pressure, stats=stats, regions=regions)
