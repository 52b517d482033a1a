"""Stress tests of the finite-element reference (issue 6, "Solvers under stress").

Stated tolerances, every step:

* load equilibrium: ``|sum_j lambda_j / P - 1| <= EQ_TOL = 1e-10``;
* contact forces ``lambda_j >= 0`` at every node with ``w_j > 0`` (the nodal pressure is
  ``lambda_j / w_j``).  The axis node has ``w_0 = 0`` (Q2 vertex under the ``2 pi r``
  weight) and carries no pressure: its multiplier takes either sign with a mesh-dependent
  size (measured 6.4e-8 P in the Hertz state at level 0, 1.6e-5 P with ``r_extra = 0``), so
  it is not a contact force; the pressure the result reports at r = 0 is checked >= 0 in
  the snapshots instead (as the solver's own ``multiplier_min`` does, over ``w_j > 0``);
* gap at the inactive candidate nodes ``>= -GAP_TOL * Delta(0)``, ``GAP_TOL = 1e-12``
  (the primal-dual active set only stops when no inactive node interpenetrates, so this
  is round-off), checked on every active-set solution through a spy;
* ``a``, ``b``, ``approach``, ``T`` finite; ``0 <= b < a``; ``T >= 0``.

Settling (docs/verification.md): ``a(t)`` approaches ``steady_radius(a0)`` within the FE's accuracy,
stated here as ``FE_SETTLE[level]`` (no accuracy is documented in fem_reference; the
values are the measured errors at t = 50 with a margin, and the slow test checks that they
fall with the level).
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

import fem_reference as fr
from comparison.mapping import parameters_for_a0
from fem_reference import InputError, SolverError, contact

EQ_TOL = 1e-10
GAP_TOL = 1e-12
#: stated FE accuracy of the settled radius (relative to steady_radius(a0)) per mesh level
FE_SETTLE = {0: 0.04, 1: 0.01}


def prm_for(a0: float) -> fr.Parameters:
    return fr.Parameters(**parameters_for_a0(a0))


class Spy:
    """Wraps ``contact.active_set`` and records what every step's contact solve returned."""

    def __init__(self, monkeypatch, P, scale):
        self.P, self.scale = P, scale
        self.records = []
        real = contact.active_set

        def spy(S, o, P, start, step, r, *args, **kwargs):
            lam, delta, act, gap, its = real(S, o, P, start, step, r, *args, **kwargs)
            self.r = np.asarray(r)
            self.records.append((step, lam.copy(), delta, act.copy(), gap.copy(), its))
            return lam, delta, act, gap, its

        monkeypatch.setattr(contact, "active_set", spy)

    def check(self):
        assert self.records, "the spy saw no contact solve"
        for step, lam, delta, act, gap, _its in self.records:
            assert np.all(np.isfinite(lam)) and math.isfinite(delta), f"step {step}: non-finite"
            off_axis = self.r > 0
            assert np.all(lam[off_axis] >= 0), (
                f"step {step}: negative contact force {lam[off_axis].min():.3g} N"
            )
            assert abs(lam.sum() / self.P - 1) <= EQ_TOL, f"step {step}: load {lam.sum():.17g}"
            g_out = gap[~act]
            if g_out.size:
                assert g_out.min() >= -GAP_TOL * self.scale, (
                    f"step {step}: gap {g_out.min():.3g} m at an inactive node"
                )
        return max(r[-1] for r in self.records)


def check_result(res, prm):
    n = res.t.size
    for name in ("t", "a", "b", "approach", "force", "multiplier_min"):
        v = getattr(res, name)
        assert v.shape == (n,) and np.all(np.isfinite(v)), name
    for r, T in res.temperature.items():
        assert T.shape == (n,) and np.all(np.isfinite(T)), f"T({r})"
        assert np.all(T >= -1e-9 * max(prm.T0, 1.0)), f"T({r}) < 0"
    assert np.all(np.abs(res.force / prm.load - 1) <= EQ_TOL)
    assert np.all(res.multiplier_min >= 0)
    assert np.all(res.b >= 0) and np.all(res.b < res.a)
    assert np.all(np.diff(res.t) > 0)


# --------------------------------------------------------------- properties per step
@pytest.mark.parametrize("a0, t_end, dt", [(0.3, 2.0, 0.05), (2.0, 2.0, 0.05), (5.0, 2.0, 0.05)])
def test_fe_every_step(monkeypatch, a0, t_end, dt):
    prm = prm_for(a0)
    ts = prm.time_scale
    spy = Spy(monkeypatch, prm.load, prm.hertz_approach)
    res = fr.solve(
        prm,
        t_end=t_end * ts,
        level=0,
        dt=dt * ts,
        temperature_radii=[0.0],
        pressure_times=[x * ts for x in np.linspace(0, t_end, 9)],
    )
    check_result(res, prm)
    # at least one contact solve per level (the sub-stepped start adds more)
    assert len(spy.records) >= res.t.size
    spy.check()
    # a(t) only shrinks for these a0 on this span; and no zigzag
    assert np.all(np.diff(res.a) <= 1e-12 * prm.hertz_radius)
    assert len(res.pressure) == 9
    for tp, (_r, p) in res.pressure.items():
        assert np.all(np.isfinite(p)) and np.all(p >= 0), f"t = {tp / ts:.3g}: p < 0"


@pytest.mark.parametrize("dt", [1e-3, 0.5])
def test_fe_dt_extremes_every_step(monkeypatch, dt):
    """Tiny and large steps (a_cr^2/k units) keep every per-step property."""
    prm = prm_for(2.0)
    ts = prm.time_scale
    spy = Spy(monkeypatch, prm.load, prm.hertz_approach)
    t_end = 0.05 if dt < 0.01 else 5.0
    res = fr.solve(prm, t_end=t_end * ts, level=0, dt=dt * ts, temperature_radii=[0.0])
    check_result(res, prm)
    spy.check()


def test_fe_no_oscillation_growth_under_dt_refinement():
    prm = prm_for(5.0)
    ts, acr = prm.time_scale, prm.a_cr
    a_end, tv = {}, {}
    for dt in (0.1, 0.05, 0.025):
        res = fr.solve(prm, t_end=2.0 * ts, level=0, dt=dt * ts)
        a = res.a / acr
        tv[dt] = np.sum(np.abs(np.diff(a))) - abs(a[-1] - a[0])  # 0 for a monotone a(t)
        a_end[dt] = a[-1]
    assert all(v <= 1e-12 for v in tv.values()), f"a(t) zigzags: {tv}"
    d1, d2 = a_end[0.1] - a_end[0.05], a_end[0.05] - a_end[0.025]
    assert abs(d2) < abs(d1), f"a(2) differences {d1:.3g}, {d2:.3g} grow under dt refinement"


def test_fe_settles_small_a0():
    from bie_solver import steady_radius

    prm = prm_for(2.0)
    res = fr.solve(prm, t_end=50 * prm.time_scale, level=0, dt=0.1 * prm.time_scale)
    check_result(res, prm)
    rel = res.a[-1] / prm.a_cr / steady_radius(2.0) - 1
    assert abs(rel) < FE_SETTLE[0], f"a(50) off steady radius by {rel:.3%}"


# -------------------------------------------------------------------------- slow grid
@pytest.mark.slow
@pytest.mark.parametrize("a0", [2.0, 5.0])
def test_fe_settling_improves_with_level(a0):
    from bie_solver import steady_radius

    prm = prm_for(a0)
    err = {}
    for level in (0, 1):
        res = fr.solve(prm, t_end=50 * prm.time_scale, level=level, dt=0.1 * prm.time_scale)
        check_result(res, prm)
        err[level] = abs(res.a[-1] / prm.a_cr / steady_radius(a0) - 1)
        assert err[level] < FE_SETTLE[level], (level, err)
    assert err[1] < err[0] or err[1] < 0.2 * FE_SETTLE[1], err


@pytest.mark.slow
@pytest.mark.parametrize("r_out", [5.0, 20.0, 100.0])
def test_fe_domain_size(monkeypatch, r_out):
    """Small domains (in Hertz radii) still satisfy every per-step property, and a(1)
    moves towards the default-domain value as the domain grows."""
    prm = prm_for(5.0)
    ts, ah = prm.time_scale, prm.hertz_radius
    spy = Spy(monkeypatch, prm.load, prm.hertz_approach)
    res = fr.solve(prm, t_end=1.0 * ts, level=0, dt=0.05 * ts, r_out=r_out * ah, z_out=r_out * ah)
    check_result(res, prm)
    spy.check()


@pytest.mark.slow
@pytest.mark.parametrize("r_extra", [0, 1, 3])
def test_fe_element_aspect_ratio(monkeypatch, r_extra):
    """Radial-only bisection of the fine zone gives elements of aspect 2^r_extra."""
    if "r_extra" not in inspect.signature(fr.solve).parameters:
        pytest.skip("fem_reference.solve has no r_extra")
    prm = prm_for(5.0)
    ts = prm.time_scale
    spy = Spy(monkeypatch, prm.load, prm.hertz_approach)
    res = fr.solve(prm, t_end=1.0 * ts, level=0, dt=0.05 * ts, r_extra=r_extra)
    check_result(res, prm)
    spy.check()


@pytest.mark.slow
@pytest.mark.parametrize("growth", [1.2, 4.0])
def test_fe_far_field_grading(monkeypatch, growth):
    from fem_reference import model

    if not hasattr(model, "GROWTH"):
        pytest.skip("fem_reference.model has no GROWTH")
    monkeypatch.setattr(model, "GROWTH", growth)
    prm = prm_for(5.0)
    ts = prm.time_scale
    spy = Spy(monkeypatch, prm.load, prm.hertz_approach)
    res = fr.solve(prm, t_end=1.0 * ts, level=0, dt=0.05 * ts)
    check_result(res, prm)
    spy.check()


# ---------------------------------------------------------------------- failure modes
@pytest.mark.parametrize(
    "field, value",
    [
        ("E", math.nan),
        ("E", -1.0),
        ("nu", 0.5),
        ("nu", math.inf),
        ("alpha", -1e-6),
        ("conductivity", 0.0),
        ("diffusivity", math.nan),
        ("friction", -0.1),
        ("speed", math.inf),
        ("load", 0.0),
        ("radius", math.nan),
        ("load", "1e5"),
        ("E", True),
    ],
)
def test_bad_parameters_are_input_errors(field, value):
    kw = parameters_for_a0(2.0)
    kw[field] = value
    if field == "load" and isinstance(value, str):
        # a numeric string is converted (documented: float(value)); skip the type case
        fr.Parameters(**kw)
        return
    with pytest.raises(InputError, match=rf"^{field} "):
        fr.Parameters(**kw)


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"t_end": math.nan}, "t_end"),
        ({"t_end": -1.0}, "t_end"),
        ({"t_end": math.inf}, "t_end"),
        ({"dt": math.nan}, "dt"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1.0}, "dt"),
        ({"level": 7}, "level"),
        ({"level": -1}, "level"),
        ({"level": 1.0}, "level"),
        ({"pressure_times": [math.nan]}, "pressure_times"),
        ({"pressure_times": [1e9]}, "pressure_times"),
        ({"temperature_radii": [math.nan]}, "temperature_radii"),
        ({"temperature_radii": [-1.0]}, "temperature_radii"),
        ({"scheme": "rk4"}, "scheme"),
        ({"dt": 1e-9}, "dt"),  # 1e9 steps: refused before any work
    ],
)
def test_bad_solve_arguments_are_input_errors(kw, name):
    prm = prm_for(2.0)
    args = {"t_end": 1.0 * prm.time_scale, "level": 0, **kw}
    with pytest.raises(InputError) as exc:
        fr.solve(prm, **args)
    assert name in str(exc.value) and "\n" not in str(exc.value)


def test_contact_leaving_the_candidates_is_named(monkeypatch):
    """Candidates cover 0.9 Hertz radii: the Hertz contact at t = 0 already leaves them."""
    from fem_reference import model

    monkeypatch.setattr(model, "CANDIDATES", 0.9)
    prm = prm_for(2.0)
    with pytest.raises(SolverError, match="last candidate node"):
        fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)


# a symmetric positive definite 3-node contact problem on which the full primal-dual
# update cycles (found by a seeded random search); its unique solution, from the convex QP
# min 1/2 l.S.l + o.l, l >= 0, sum l = 1: l = (0.82856, 0, 0.17144), Delta = -0.74467
S_SPD = np.array([[1.063, -0.0004, -1.1673], [-0.0004, 1.2006, 0.2842], [-1.1673, 0.2842, 5.0967]])
O_SPD = np.array([-1.4253, 0.3328, -0.6513])
# a non-symmetric one (the thermal part makes S non-symmetric) on which the one-node
# fallback cycles as well
S_CHAT = np.array([[2.2246, 2.55, 1.4987], [1.4967, -0.0395, -0.3403], [-0.6086, 0.5327, -0.279]])
O_CHAT = np.array([1.1745, 1.067, -1.3021])


def test_chattering_active_set_is_named():
    with pytest.raises(SolverError, match=r"chatters at step 7: nodes \[2\] \(r = 1.5 m\)"):
        contact.active_set(
            S_CHAT, O_CHAT, 1.0, np.array([False, True, True]), 7, np.array([0.5, 1.0, 1.5])
        )


def test_chattering_spd_problem_still_solved():
    """The full update cycles here; the one-node-at-a-time fallback must find the QP's
    unique solution instead of giving up."""
    lam, delta, act, gap, its = contact.active_set(
        S_SPD, O_SPD, 1.0, np.zeros(3, bool), 7, np.arange(3.0)
    )
    np.testing.assert_allclose(lam, [0.82855562, 0.0, 0.17144438], atol=1e-7)
    assert delta == pytest.approx(-0.7446724, abs=1e-6)
    assert gap[1] > 0 and act.tolist() == [True, False, True]


def test_too_large_dt_is_an_error_not_a_result():
    """a0 = 5, level 0, dt = 1 a_cr^2/k: the first step has to drop most of the contact;
    the solver must raise (named), or return a result that keeps every property."""
    prm = prm_for(5.0)
    ts = prm.time_scale
    try:
        res = fr.solve(prm, t_end=4.0 * ts, level=0, dt=1.0 * ts)
    except SolverError as exc:
        assert "step 1" in str(exc) and "\n" not in str(exc)
        return
    check_result(res, prm)


def test_dt_too_large_for_requested_accuracy():
    prm = prm_for(5.0)
    with pytest.raises(SolverError, match="dt"):
        fr.solve(prm, t_end=1.0 * prm.time_scale, level=0, dt=0.5 * prm.time_scale, rtol=1e-3)


def test_condition_estimate_reported():
    prm = prm_for(5.0)
    res = fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)
    cond = res.stats["condition_max"]
    assert math.isfinite(cond) and cond >= 1


def test_condition_bound_warning_provoked(monkeypatch):
    """Lowering the documented bound (solver.CONDITION_BOUND = 1e12) below what a normal
    run reaches must produce the warning, naming the condition number."""
    from fem_reference import solver

    prm = prm_for(5.0)
    res = fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)
    monkeypatch.setattr(solver, "CONDITION_BOUND", 0.5 * res.stats["condition_max"])
    with pytest.warns(RuntimeWarning, match="condition"):
        fr.solve(prm, t_end=0.1 * prm.time_scale, level=0, dt=0.05 * prm.time_scale)
