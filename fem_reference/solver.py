"""Coupled transient solution: frictional heating, thermoelastic distortion and contact.

Every step is reduced to back-substitutions plus a small dense problem on the contact
candidates (physics.md): with ``X = K^-1 E_z`` (elastic response to unit nodal forces on
the candidates' u_z), ``C = E_z^T X``, ``R = (Th^T X)^T`` (candidates' u_z per nodal
temperature) and, per step-matrix coefficient c, ``G_c = (c M + K)^-1 H`` (temperature per
unit nodal force, ``H`` puts ``f V`` at the candidates' temperature dofs), a step costs one
heat solve for the history ``T_hist``, one dense product ``R T_hist`` and the active-set
loop on ``S = C + R G_c``; then ``T^n = T_hist + G_c lambda``.
"""
from __future__ import annotations

import inspect
import math
import time
import warnings
from collections.abc import Callable, Iterable

import numpy as np

from . import contact
from .errors import InputError, SolverError
from .heat import TIME_SCHEMES, History, history_vector, step_plan
from .model import Model, default_geometry
from .parameters import Parameters
from .regions import EventLog, margin
from .result import Result

#: columns per block of the multi-right-hand-side precomputation (bounds the memory)
CHUNK = 64
#: default step at level 2 in units of a_cr^2/k; halves with every further level
DT_LEVEL2 = 0.02
#: documented bound of the condition estimates in ``stats["condition_max"]`` (2-norm of the
#: scaled dense contact system per step, 1-norm estimate of every sparse factorisation):
#: above it a RuntimeWarning is emitted, since ~1e-16 * condition is then no longer small
#: against the 1e-10 load equilibrium and the 0.1% accuracies the model is checked to
CONDITION_BOUND = 1e12
#: order p assumed by the step-doubling estimate of the a(t) time error (``rtol``): 1 for
#: both schemes.  The heat field is second order with BDF2, but a(t) follows the active set,
#: which changes inside steps; measured (a0 = 5, level 0, t = 1 against dt = 0.005): true
#: errors 1.9e-3 / 2.0e-3 at dt = 0.5 / 0.1 against estimates 2.4e-3 / 2.4e-3 with p = 1
#: (0.8e-3 with p = 2, which would under-estimate by 2.5 x)
DT_ERROR_ORDER = {"bdf2": 1, "backward_euler": 1}


def _times(name: str, values: Iterable, t_end: float) -> list[float]:
    out = []
    for v in values or ():
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise InputError(f"{name} must hold numbers in [0, {t_end:g}] s, got {v!r}") from None
        if not (math.isfinite(x) and -1e-12 * max(t_end, 1) <= x <= t_end * (1 + 1e-12)):
            raise InputError(f"{name} must hold times in [0, {t_end:g}] s, got {v!r}")
        out.append(min(max(x, 0.0), t_end))
    return out


def _validate(prm, t_end, level, dt, scheme):
    if not isinstance(prm, Parameters):
        raise InputError(f"prm must be a fem_reference.Parameters, got {type(prm).__name__}")
    try:
        t_end = float(t_end)
    except (TypeError, ValueError):
        raise InputError(f"t_end must be a number >= 0 [s], got {t_end!r}") from None
    if not (math.isfinite(t_end) and t_end >= 0):
        raise InputError(f"t_end must be a finite number >= 0 [s], got {t_end!r}")
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not 0 <= level <= 6:
        raise InputError(f"level must be an integer in [0, 6], got {level!r}")
    if dt is not None:
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise InputError(f"dt must be a positive number [s], got {dt!r}") from None
        if not (math.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be a positive finite number [s], got {dt!r}")
    if scheme not in TIME_SCHEMES:
        raise InputError(f"scheme must be one of {sorted(TIME_SCHEMES)}, got {scheme!r}")
    return t_end, int(level), dt


def solve(prm: Parameters, t_end: float, level: int = 2, dt: float | None = None,
          pressure_times: Iterable[float] = (), temperature_radii: Iterable[float] = (),
          fields_at: Iterable[float] = (), scheme: str = "bdf2",
          progress: Callable[[int, int], None] | bool | None = None,
          h_contact: float | None = None, r_out: float | None = None,
          z_out: float | None = None, r_extra: int | None = None,
          max_active_set_iterations: int = 50, rtol: float | None = None,
          _geometry: dict | None = None) -> Result:
    """Solve the coupled problem from the Hertz state at t = 0 to ``t_end``.

    Parameters
    ----------
    prm : Parameters
        SI inputs.
    t_end : float
        End time [s], >= 0.
    level : int
        Mesh level 0..6; each level halves every element (level 2: 0.2 a_cr near the
        contact for a0 >= 5).
    dt : float, optional
        Time step [s]; default ``0.02 a_cr^2/k`` at level 2, halved per further level.
        Rounded down so that ``t_end`` is a whole number of steps.
    pressure_times, fields_at : iterable of float
        Times [s] in [0, t_end] at which the nodal pressures / the full fields are kept
        (linear interpolation between the bracketing steps).
    temperature_radii : iterable of float
        Surface radii [m] at which T(r, 0, t) is recorded.
    scheme : str
        Key of :data:`fem_reference.heat.TIME_SCHEMES` ("bdf2" or "backward_euler").
    progress : callable (step, n_steps), True (tqdm) or None
        Called after every output step; a callable that accepts the keywords ``t`` [s] and
        ``a`` [m] (or ``**kwargs``) also gets the time and the contact radius.
    h_contact, r_out, z_out : float, optional
        Overrides of the element size near the contact and of the far boundaries [m].
    r_extra : int, optional
        Extra radial bisections of the fine zone (default ``model.R_EXTRA``).
    max_active_set_iterations : int
        Bound of the primal-dual active-set loop per step.
    rtol : float, optional
        Requested relative accuracy of a(t) in time (needs an explicit ``dt``): a companion
        run at ``2 dt`` on the same mesh gives the estimate
        ``max |a_dt - a_2dt| / ((2^p - 1) max a)`` (p from :data:`DT_ERROR_ORDER`),
        stored as ``stats["dt_error_estimate"]``; above ``rtol`` a SolverError names dt.

    Returns
    -------
    Result

    Raises
    ------
    InputError
        Bad argument (names it and its range).
    SolverError
        The active set chatters, the contact reaches the last candidate node, a solve
        fails, or (with ``rtol``) the time-step error estimate exceeds ``rtol``.

    Warns
    -----
    RuntimeWarning
        A condition estimate exceeds :data:`CONDITION_BOUND`.
    """
    wall0 = time.perf_counter()
    dt_given = dt
    t_end, level, dt = _validate(prm, t_end, level, dt, scheme)
    if rtol is not None:
        try:
            rtol = float(rtol)
        except (TypeError, ValueError):
            raise InputError(f"rtol must be a number in (0, 1), got {rtol!r}") from None
        if not (math.isfinite(rtol) and 0 < rtol < 1):
            raise InputError(f"rtol must be a number in (0, 1), got {rtol!r}")
        if dt_given is None:
            raise InputError("rtol needs an explicit dt [s] (the estimate compares dt with 2 dt)")
    p_times = _times("pressure_times", pressure_times, t_end)
    f_times = _times("fields_at", fields_at, t_end)
    radii = []
    for r in temperature_radii or ():
        try:
            x = float(r)
        except (TypeError, ValueError):
            raise InputError(f"temperature_radii must hold radii >= 0 [m], got {r!r}") from None
        if not (math.isfinite(x) and x >= 0):
            raise InputError(f"temperature_radii must hold finite radii >= 0 [m], got {r!r}")
        radii.append(x)
    heated = prm.heating > 0 and prm.alpha > 0
    if dt is None:
        dt = DT_LEVEL2 * prm.time_scale / 2 ** (level - 2) if heated else max(t_end, 1.0)
    n_steps = 0 if t_end == 0 else max(1, math.ceil(t_end / dt - 1e-9))
    if n_steps > 200000:
        raise InputError(f"dt gives {n_steps} steps; choose dt >= {t_end / 200000:g} s")
    dt = t_end / n_steps if n_steps else dt

    # (_geometry: the companion run of the rtol estimate reuses the main run's mesh)
    geo = dict(_geometry) if _geometry is not None else default_geometry(
        prm, t_end, level, h_contact=h_contact, r_out=r_out, z_out=z_out, r_extra=r_extra)
    for name, x in (("temperature_radii", max(radii, default=0.0)),):
        if x > geo["r_out"]:
            raise InputError(f"{name} must lie in [0, {geo['r_out']:g}] m, got {x:g}")
    counters: dict = {"factorisations": 0, "back_substitutions": 0}
    model = Model(prm, geo, counters)
    disc = model.disc
    warned = {"done": False}   # warn at once (a later failure may follow), and once only
    _warn_condition(counters["condition_factorised_max"], "elasticity factorisation", warned)
    wall_setup = time.perf_counter() - wall0

    # --- precomputation on the contact candidates ------------------------------------
    t1 = time.perf_counter()
    cand, rc, wj = disc.surface, disc.surface_r, disc.weights
    n = cand.size
    uz = 2 * cand + 1
    shape = rc ** 2 / (2.0 * prm.radius)
    # responses to unit nodal forces, in column blocks (the full X = K^-1 E_z is never
    # stored): C = E_z^T X (n x n), RT = Th^T X (N_T x n)
    C = np.empty((n, n))
    RT = np.empty((disc.n_temperature, n)) if heated else None
    for j0 in range(0, n, CHUNK):
        cols = np.arange(j0, min(j0 + CHUNK, n))
        B = np.zeros((disc.n_displacement, cols.size))
        B[uz[cols], np.arange(cols.size)] = 1.0
        Xc = model.elastic.solve(B)
        C[:, cols] = Xc[uz]
        if heated:
            RT[:, cols] = model.Th.T @ Xc
    C = 0.5 * (C + C.T)  # symmetric up to round-off
    if heated:
        plan = step_plan(scheme, n_steps, dt)
        last_use = {ps.rule.c: i for i, ps in enumerate(plan)}
        G: dict[float, np.ndarray] = {}
        S_of: dict[float, np.ndarray] = {}

        def heat_response(hs) -> np.ndarray:
            """G_c = (c M + K)^-1 H, H = f V at the candidates' temperature dofs."""
            out = np.empty((disc.n_temperature, n))
            for j0 in range(0, n, CHUNK):
                cols = np.arange(j0, min(j0 + CHUNK, n))
                Hc = np.zeros((disc.n_temperature, cols.size))
                Hc[cand[cols], np.arange(cols.size)] = prm.heating
                out[:, cols] = hs.solve(Hc)
            return out
    else:
        plan = step_plan(scheme, n_steps, dt, start_steps=0)
    probe = model.surface_probe(radii) if radii else None
    wall_pre = time.perf_counter() - t1

    # --- time loop --------------------------------------------------------------------
    t2 = time.perf_counter()
    stiff = prm.plane_modulus
    NT = disc.n_temperature
    T_now = np.zeros(NT)
    act = np.zeros(n, bool)
    lam, delta, act, gap, its = contact.active_set(C, shape, prm.load, act, 0, rc,
                                                   max_active_set_iterations)
    ts, A, B, D, F, Lmin = [0.0], [], [], [delta], [lam.sum()], [lam[wj > 0].min()]
    log = EventLog(rc)

    def record(t_q, lam_q, gap_q, act_q, S_q) -> float:
        """Keep the region, a and b of a level and log its events; returns a [m]."""
        reg = contact.region(rc, lam_q, gap_q, wj, act_q, stiff)
        log.add(t_q, reg, act_q, margin(lam_q, gap_q, act_q, np.diag(S_q), wj))
        A.append(reg[-1][1])
        B.append(reg[0][0])
        return reg[-1][1]

    record(0.0, lam, gap, act, C)
    temps = {r: [float(v)] for r, v in zip(radii, probe @ T_now)} if radii else {}
    pressure: dict[float, tuple] = {}
    fields: dict[float, dict] = {}
    wall_fields = 0.0

    def keep(tq, lam_q, T_q):
        nonlocal wall_fields
        if tq in p_times_left:
            pressure[tq] = (rc.copy(), contact.nodal_pressure(rc, lam_q, wj))
        if tq in f_times_left:
            tf = time.perf_counter()
            f = np.zeros(disc.n_displacement)
            f[uz] = lam_q
            u = model.elastic.solve(f + (model.Th @ T_q if heated else 0.0))
            fields[tq] = model.fields(u, T_q)
            wall_fields += time.perf_counter() - tf

    p_times_left = set(p_times)
    f_times_left = set(f_times)
    for tq in [x for x in p_times_left | f_times_left if x <= 0.0]:
        keep(tq, lam, T_now)
    iterations = its
    solves = 1
    bar = None
    with_ta = callable(progress) and progress is not True and _takes_t_a(progress)
    if progress is True:
        from tqdm import tqdm
        bar = tqdm(total=n_steps, desc="fem", leave=False)
    history = History(plan, T_now)
    cond_contact = contact.condition(C, act)
    cond_seen: set = set()
    lam_out, T_out = lam, T_now          # state at the last output level
    for idx, ps in enumerate(plan):
        step = ps.step
        if heated:
            hs = model.heat_solver(ps.rule.c)
            if ps.rule.c not in G:
                G[ps.rule.c] = heat_response(hs)
                S_of[ps.rule.c] = C + RT.T @ G[ps.rule.c]
            T_hist = hs.solve(history_vector(model.M, ps.rule, history.past(ps)))
            o = shape + RT.T @ T_hist
            S = S_of[ps.rule.c]
        else:
            T_hist, o, S = T_now, shape, C
        lam, delta, act, gap, its = contact.active_set(S, o, prm.load, act, step, rc,
                                                       max_active_set_iterations)
        iterations += its
        solves += 1
        key = (ps.rule.c if heated else 0.0, act.tobytes())
        if key not in cond_seen:   # the active set changes every few steps only
            cond_seen.add(key)
            cond_contact = max(cond_contact, contact.condition(S, act))
        if heated:
            T_now = T_hist + G[ps.rule.c] @ lam
            history.add(idx, ps, T_now)
            if last_use[ps.rule.c] == idx:   # a start coefficient is not needed again
                del G[ps.rule.c], S_of[ps.rule.c]
                model.drop_heat_solver(ps.rule.c)
        if ps.output is None:
            continue
        t_prev, t_new = (step - 1) * dt, step * dt
        lam_prev, T_prev = lam_out, T_out
        lam_out, T_out = lam, T_now
        ts.append(t_new)
        a = record(t_new, lam, gap, act, S)
        D.append(delta)
        F.append(lam.sum())
        Lmin.append(lam[wj > 0].min())
        if radii:
            for r, v in zip(radii, probe @ T_now):
                temps[r].append(float(v))
        due = [x for x in p_times_left | f_times_left if t_prev < x <= t_new + 1e-12 * dt]
        for tq in due:
            s = (tq - t_prev) / dt
            keep(tq, (1 - s) * lam_prev + s * lam, (1 - s) * T_prev + s * T_now)
        if bar is not None:
            bar.update()
        elif callable(progress):
            if with_ta:
                progress(step, n_steps, t=t_new, a=a)
            else:
                progress(step, n_steps)
    if bar is not None:
        bar.close()
    wall_steps = time.perf_counter() - t2 - wall_fields

    stats = {
        "wall_s": time.perf_counter() - wall0,
        "wall_setup_s": wall_setup,
        "wall_factorise_s": counters.get("wall_factorise_s", 0.0),
        "wall_precompute_s": wall_pre,
        "wall_steps_s": wall_steps,
        "wall_fields_s": wall_fields,
        "steps": n_steps,
        "dofs": disc.n_displacement + disc.n_temperature,
        "displacement_dofs": disc.n_displacement,
        "temperature_dofs": disc.n_temperature,
        "contact_nodes": n,
        "factorisations": counters["factorisations"],
        "back_substitutions": counters["back_substitutions"],
        "active_set_iterations": iterations,
        "contact_solves": solves,
        "start_substeps": sum(ps.output is None for ps in plan),
        "step_coefficients": len({ps.rule.c for ps in plan}) if heated else 0,
        "condition_contact_max": cond_contact,
        "condition_factorised_max": counters.get("condition_factorised_max", 1.0),
        "condition_max": max(cond_contact, counters.get("condition_factorised_max", 1.0)),
        "condition_bound": CONDITION_BOUND,
        "level": level,
        "dt_s": dt,
        "scheme": scheme,
        "h_contact_m": geo["h_contact"],
        "r_out_m": disc.r_out,
        "z_out_m": disc.z_out,
        "r_extra": geo["r_extra"],
        "events": log.events,
    }
    res = Result(t=np.asarray(ts), a=np.asarray(A), b=np.asarray(B), approach=np.asarray(D),
                 temperature={r: np.asarray(v) for r, v in temps.items()},
                 pressure={tq: pressure[tq] for tq in sorted(pressure)},
                 force=np.asarray(F), multiplier_min=np.asarray(Lmin), stats=stats,
                 params=prm, fields={tq: fields[tq] for tq in sorted(fields)},
                 regions=log.regions)
    if fields:
        res.mesh_points = disc.mesh.p.T.copy()
        res.mesh_cells = disc.mesh.t.T.copy()
    if not warned["done"]:
        _warn_condition(stats["condition_factorised_max"], "sparse factorisation", warned)
        _warn_condition(cond_contact, "dense contact system", warned)
    if rtol is not None:
        _check_dt(res, prm, level, dt, scheme, rtol, geo, max_active_set_iterations)
    return res


def _takes_t_a(fn) -> bool:
    """Whether a progress callback accepts the keywords ``t`` and ``a``."""
    try:
        par = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    names = {q.name for q in par if q.kind in (q.POSITIONAL_OR_KEYWORD, q.KEYWORD_ONLY)}
    return any(q.kind is q.VAR_KEYWORD for q in par) or {"t", "a"} <= names


def _warn_condition(value: float, what: str, warned: dict) -> None:
    if value > CONDITION_BOUND and not warned["done"]:
        warned["done"] = True
        warnings.warn(f"fem_reference: condition estimate {value:.3g} of the {what} exceeds "
                      f"CONDITION_BOUND = {CONDITION_BOUND:.0e}; the results may have lost "
                      f"accuracy (mesh sizes or scales too disparate)", RuntimeWarning,
                      stacklevel=3)


def _check_dt(res: Result, prm: Parameters, level: int, dt: float, scheme: str,
              rtol: float, geometry: dict, max_active_set_iterations: int) -> None:
    """Step-doubling estimate of the time-step error of a(t) (see ``solve``, ``rtol``)."""
    t0 = time.perf_counter()
    n2 = res.stats["steps"] // 2
    if n2 < 1:
        raise SolverError(f"rtol needs at least 2 steps for its dt / 2 dt estimate; dt = "
                          f"{dt:.4g} s gives {res.stats['steps']} step(s)")
    # same mesh (the default geometry depends on t_end, which may differ by one step)
    comp = solve(prm, 2 * dt * n2, level=level, dt=2 * dt, scheme=scheme, _geometry=geometry,
                 max_active_set_iterations=max_active_set_iterations)
    a_main = res.a[0:2 * n2 + 1:2]
    p = DT_ERROR_ORDER[scheme]
    est = float(np.max(np.abs(a_main - comp.a)) / ((2 ** p - 1) * np.max(np.abs(res.a))))
    res.stats["dt_error_estimate"] = est
    res.stats["wall_dt_estimate_s"] = time.perf_counter() - t0
    if est > rtol:
        raise SolverError(f"dt = {dt:.4g} s is too large for rtol = {rtol:g}: the time-step "
                          f"error estimate of a(t) is {est:.3g} (dt / 2 dt comparison)")
