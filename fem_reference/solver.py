"""Coupled transient solution: frictional heating, thermoelastic distortion and contact.

:func:`solve` is one short loop around a :class:`~.stepper.CoupledStepper` (the coupled
step and the reduction of every step to back-substitutions are described in
``fem_reference.stepper``): it checks the arguments (``inputs``), builds the time-step
independent :class:`~.setup.Setup`, advances the stepper one output level at a time and
keeps what was asked for (``record``); it owns the progress report, the stats, the
condition warnings and the ``rtol`` check (``dterror``, companion steppers on the same
setup).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Iterable

import numpy as np

from . import dterror, inputs
from . import threads as blas_threads
from .errors import SolverError
from .heat import DEFAULT_SCHEME
from .model import default_geometry
from .parameters import Parameters
from .record import Recorder
from .result import Result, Stats
from .setup import Setup
from .stepper import CoupledStepper

#: documented bound of the condition estimates in ``stats["condition_max"]`` (1-norm
#: estimates, of the scaled dense contact system per active set and of every Jacobi-scaled
#: sparse factorisation): above it a RuntimeWarning is emitted, since the relative forward
#: error of a backward-stable solve, bounded by ~1e-16 * kappa_1 in the 1-norm, is then no
#: longer small against the 1e-10 load equilibrium and the 0.1% accuracies the model is
#: checked to.  The bound is the same as for the former 2-norm of the contact system: the
#: error bound holds in the norm of the condition number, and for the m x m system
#: kappa_2 / m <= kappa_1 <= m kappa_2 (the estimate itself is a lower bound of kappa_1,
#: in practice within a factor 3)
CONDITION_BOUND = 1e12


def solve(
    prm: Parameters,
    t_end: float,
    level: int = 2,
    dt: float | None = None,
    pressure_times: Iterable[float] = (),
    temperature_radii: Iterable[float] = (),
    fields_at: Iterable[float] = (),
    scheme: str = DEFAULT_SCHEME,
    progress: Callable[[int, float, float], None] | bool | None = None,
    h_contact: float | None = None,
    r_out: float | None = None,
    z_out: float | None = None,
    r_extra: int | None = None,
    max_active_set_iterations: int = 50,
    rtol: float | None = None,
    threads: int | None = None,
) -> Result:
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
        Time step [s]; default ``inputs.SCHEME_DT_LEVEL2[scheme] a_cr^2/k`` at level 2 (0.02
        for BDF3, 0.01 for BDF2), halved per further level; rounded down so that ``t_end``
        is a whole number of steps, at most ``inputs.MAX_STEPS`` of them.
    pressure_times, fields_at : iterable of float
        Times [s] in [0, t_end] at which the nodal pressures / the full fields are kept
        (linear interpolation between the bracketing steps).
    temperature_radii : iterable of float
        Surface radii [m] at which T(r, 0, t) is recorded.
    scheme : str
        Key of :data:`fem_reference.heat.TIME_SCHEMES`: "bdf3" (the default,
        ``heat.DEFAULT_SCHEME``), "bdf2" or "backward_euler".
    progress : callable, True or None
        ``progress(step, t, a)`` after every output step (t [s], a [m]); True: a tqdm bar.
    h_contact, r_out, z_out, r_extra : optional
        Overrides of the element size near the contact and of the far boundaries [m], and
        of the extra radial bisections of the fine zone (default ``model.R_EXTRA``).
    max_active_set_iterations : int
        Bound of the primal-dual active-set loop per contact problem.
    rtol : float, optional
        Requested max relative error of a(t) due to the time step, in (0, 1): companion
        runs at 2 dt and 4 dt (same mesh) estimate it by Richardson at the observed order
        (``dterror``; ``stats["dt_error_estimate"]``, ``stats["dt_error_order"]``).
    threads : int, optional
        BLAS threads of the run (``fem_reference.threads``): 1 .. the usable cores, or 0 to
        leave the BLAS libraries' own setting; None: the environment variable
        ``CROSSCHECK_THREADS``, else the policy default (1 thread; docs/threads.md). The
        previous setting is restored on return; the count used is ``stats["blas_threads"]``.

    Returns
    -------
    Result
        SI series; ``stats`` as documented in :class:`Result`.

    Raises
    ------
    InputError
        Bad argument (names it and its range).
    SolverError
        The active set chatters, the contact reaches the last candidate node, a solve
        fails; with ``rtol``: fewer than 4 steps, or an estimate above ``rtol`` (names dt).

    Warns
    -----
    RuntimeWarning
        A condition estimate exceeds :data:`CONDITION_BOUND` (once per run).
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    inp = inputs.validate(
        prm, t_end, level, dt, scheme, rtol, pressure_times, fields_at, temperature_radii, progress
    )
    n_threads = blas_threads.resolve(threads)  # a bad value fails here, before any work
    dt, n_steps = inputs.time_step(prm, inp.t_end, inp.level, inp.dt, inp.scheme)
    if inp.rtol is not None:
        dterror.check_steps(n_steps, dt)
    warned = {"done": False}  # warn at once (a later failure may follow), and once only
    with blas_threads.limited(n_threads):
        setup = _setup(
            prm, inp, warned, h_contact=h_contact, r_out=r_out, z_out=z_out, r_extra=r_extra
        )
        t_steps = time.perf_counter()
        stepper = CoupledStepper(setup, inp.scheme, n_steps, dt, max_active_set_iterations)
        rec = Recorder(setup, dt, inp.pressure_times, inp.fields_at, inp.temperature_radii)
        per_step = _march(stepper, rec, progress)
        wall_steps = time.perf_counter() - t_steps - rec.wall_fields_s
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        res = rec.result(_stats(stepper, rec, per_step, wall_steps, wall, cpu))
        _warn_condition(res.stats["condition_factorised_max"], "sparse factorisation", warned)
        _warn_condition(res.stats["condition_contact_max"], "dense contact system", warned)
        if inp.rtol is not None:
            _check_dt(res, stepper, inp.rtol, warned)
    res.stats["blas_threads"] = n_threads
    return res


def _setup(prm: Parameters, inp: inputs.Inputs, warned: dict, **overrides) -> Setup:
    """Geometry (``overrides``: h_contact, r_out, z_out, r_extra), its checks, the setup."""
    geo = default_geometry(prm, inp.t_end, inp.level, **overrides)
    inputs.check_radii_inside(inp.temperature_radii, geo["r_out"])
    setup = Setup.build(prm, geo)
    _warn_condition(setup.counters["condition_factorised_max"], "elasticity factorisation", warned)
    return setup


def _march(stepper: CoupledStepper, rec: Recorder, progress) -> list[int]:
    """The time loop: step, record, report; returns the iterations of every step."""
    rec.add(stepper.state)
    per_step: list[int] = []
    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=stepper.n_steps, desc="fem", leave=False)
    try:
        while stepper.status == "running":
            found = stepper.step()
            rec.add(found.state, found.events)
            per_step.append(found.iterations)
            if bar is not None:
                bar.update()
            elif callable(progress):
                progress(found.state.step, found.state.t, found.state.a)
    finally:
        if bar is not None:
            bar.close()
    return per_step


def _stats(
    stepper: CoupledStepper,
    rec: Recorder,
    per_step: list[int],
    wall_steps: float,
    wall: float,
    cpu: float,
) -> Stats:
    """The stats of a finished run (names: :class:`~fem_reference.result.Result`)."""
    su = stepper.setup
    cnt, disc, geo = su.counters, su.model.disc, su.geometry
    cond_f = cnt.get("condition_factorised_max", 1.0)
    plan = stepper.plan
    return Stats(
        {
            "wall_s": wall,
            "steps": stepper.n_steps,
            "unknowns": disc.n_displacement + disc.n_temperature,
            "solves": cnt["back_substitutions"],
            "iterations": stepper.iterations,
            "per_step_iterations": per_step,
            "condition_max": max(stepper.condition_contact_max, cond_f),
            "events": rec.events,
            "dt_s": stepper.dt,
            "wall_setup_s": su.wall_setup_s,
            "wall_factorise_s": cnt.get("wall_factorise_s", 0.0),
            "wall_precompute_s": su.wall_precompute_s,
            "wall_steps_s": wall_steps,
            "wall_fields_s": rec.wall_fields_s,
            "cpu_s": cpu,
            "cpu_back_substitution_s": cnt.get("cpu_back_substitution_s", 0.0),
            **{f"cpu_{part}_s": v for part, v in stepper.cpu.items()},
            "displacement_dofs": disc.n_displacement,
            "temperature_dofs": disc.n_temperature,
            "temperature_dofs_free": disc.n_temperature - disc.t_dirichlet.size,
            "contact_nodes": su.r.size,
            "factorisations": cnt["factorisations"],
            "contact_problems": stepper.contact_problems,
            "start_substeps": sum(ps.output is None for ps in plan),
            "step_coefficients": len({ps.rule.c for ps in plan}) if su.heated else 0,
            "responses_computed": stepper.responses_computed,
            "proxy_iterations": stepper.proxy_iterations,
            "history_columns_kept": (
                float(np.mean(stepper.history_kept)) if stepper.history_kept else 1.0
            ),
            "history_rows_kept": (
                float(np.mean(stepper.history_rows)) if stepper.history_rows else 1.0
            ),
            "condition_contact_max": stepper.condition_contact_max,
            "condition_factorised_max": cond_f,
            "condition_bound": CONDITION_BOUND,
            "level": geo["level"],
            "scheme": stepper.scheme,
            "h_contact_m": geo["h_contact"],
            "r_out_m": disc.r_out,
            "z_out_m": disc.z_out,
            "r_extra": geo["r_extra"],
        }
    )


def _warn_condition(value: float, what: str, warned: dict) -> None:
    # CONDITION_BOUND is read here at call time: tests lower it to provoke the warning
    if value > CONDITION_BOUND and not warned["done"]:
        warned["done"] = True
        warnings.warn(
            f"fem_reference: condition estimate {value:.3g} of the {what} exceeds "
            f"CONDITION_BOUND = {CONDITION_BOUND:.0e}; the results may have lost "
            f"accuracy (mesh sizes or scales too disparate)",
            RuntimeWarning,
            stacklevel=3,
        )


def _check_dt(res: Result, stepper: CoupledStepper, rtol: float, warned: dict) -> None:
    """Companion runs at 2 dt and 4 dt and the Richardson estimate (``solve``, ``rtol``)."""
    t0 = time.perf_counter()
    su, n, dt = stepper.setup, stepper.n_steps, stepper.dt
    a2, st2 = dterror.companion(su, stepper.scheme, n, dt, 2, stepper.max_iterations)
    a4, st4 = dterror.companion(su, stepper.scheme, n, dt, 4, stepper.max_iterations)
    for st in (st2, st4):
        _warn_condition(st.condition_contact_max, "dense contact system", warned)
    _warn_condition(su.counters["condition_factorised_max"], "sparse factorisation", warned)
    est, p = dterror.estimate(res.a, a2, a4, dterror.DT_ERROR_ORDER[stepper.scheme])
    res.stats["dt_error_estimate"] = est
    res.stats["dt_error_order"] = p
    res.stats["wall_s_error_estimate"] = time.perf_counter() - t0
    if est > rtol:
        raise SolverError(
            f"dt = {dt:.4g} s is too large for rtol = {rtol:g}: the time-step "
            f"error estimate of a(t) is {est:.3g} (companion runs at 2 dt and "
            f"4 dt, observed order {p:.2f}); try dt <= "
            f"{dt * (rtol / est) ** (1.0 / p):.3g} s"
        )
